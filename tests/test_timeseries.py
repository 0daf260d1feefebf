"""Eq. 2-4, 9-10: expansion, companion form, AR recovery, differencing diagnostics."""
import warnings

import numpy as np
import pytest
from scipy.signal import lfilter
from statsmodels.tsa.ar_model import AutoReg

from gyroakf.common import paper
from gyroakf.noise import timeseries as ts


def test_paper_expansion_eq10():
    arima = ts.expand_arima(paper.AR, 1)
    np.testing.assert_allclose(arima, [1.242, -0.022, -0.682, 0.462], atol=1e-12)
    # The paper prints -0.023: that is rounding, not another model.
    assert round(arima[1], 3) == -0.022


def test_companion_is_4x4_for_the_paper():
    phi = ts.companion(ts.expand_arima(paper.AR, 1))
    assert phi.shape == (4, 4)
    np.testing.assert_array_equal(phi[1:, :3], np.eye(3))
    np.testing.assert_array_equal(phi[1:, 3], 0)
    # The companion matrix has the ARIMA's roots: one unit root from the difference.
    eig = np.linalg.eigvals(phi)
    assert np.min(np.abs(eig - 1.0)) < 1e-9


def test_expansion_d2_and_d0():
    np.testing.assert_allclose(ts.expand_arima([0.5], 0), [0.5])
    # (1 - 0.5B)(1 - B)^2 = 1 - 2.5B + 2B^2 - 0.5B^3
    np.testing.assert_allclose(ts.expand_arima([0.5], 2), [2.5, -2.0, 0.5])


def simulate_ar(ar, n, seed, sigma=1.0):
    e = np.random.default_rng(seed).normal(0, sigma, n + 500)
    return lfilter([1.0], np.r_[1.0, -np.asarray(ar)], e)[500:]


def test_fit_ar_recovers_known_coefficients_within_se():
    ar = np.array([0.242, 0.220, -0.462])
    fits = [ts.fit_ar([simulate_ar(ar, 20000, s)], 3) for s in range(5)]
    for f in fits:
        assert np.all(np.abs(f["ar"] - ar) < 4 * f["se"])
        assert f["sigma2"] == pytest.approx(1.0, rel=0.05)
    z = np.mean([np.abs(f["ar"] - ar) / f["se"] for f in fits])
    assert z < 2.0  # standard errors are of the right size, not inflated


def test_fit_ar_matches_statsmodels_autoreg():
    z = simulate_ar([0.5, -0.3], 3000, 7)
    ours = ts.fit_ar([z], 2)
    ref = AutoReg(z, lags=2, trend="n").fit()
    np.testing.assert_allclose(ours["ar"], ref.params, rtol=1e-10)
    np.testing.assert_allclose(ours["se"], ref.bse, rtol=1e-2)


def test_nested_order_fits_match_statsmodels_ols():
    import statsmodels.api as sm

    z = simulate_ar([0.4, 0.2, -0.3], 5000, 3)
    for f in ts.select_order([z, simulate_ar([0.4, 0.2, -0.3], 3000, 4)], 6):
        y, X = ts.pooled_design([z, simulate_ar([0.4, 0.2, -0.3], 3000, 4)], 6, 6)
        ref = sm.OLS(y, X[:, :f["n"]]).fit()
        np.testing.assert_allclose(f["ar"], ref.params, rtol=1e-9)
        np.testing.assert_allclose(f["se"], ref.bse, rtol=1e-9)
        assert f["aic"] == pytest.approx(ref.aic, rel=1e-12) and f["bic"] == pytest.approx(ref.bic, rel=1e-12)
        assert f["sigma2"] == pytest.approx(ref.ssr / ref.nobs, rel=1e-12) and f["nobs"] == ref.nobs


def test_blocked_r_factor_is_lapacks_up_to_row_signs():
    # 3 full blocks and a remainder, and a matrix too short to block.
    for rows in (3 * 2048 + 37, 900):
        a = np.random.default_rng(rows).standard_normal((rows, 7)) @ np.triu(np.ones((7, 7)))
        ours, ref = ts._r_factor(a), np.linalg.qr(a, mode="r")
        signs = np.sign(np.diag(ours)) * np.sign(np.diag(ref))
        np.testing.assert_allclose(signs[:, None] * ours, ref, rtol=1e-10, atol=1e-10 * np.abs(ref).max())


def test_pooled_fit_does_not_cross_series():
    a = simulate_ar([0.6], 4000, 1)
    b = simulate_ar([0.6], 4000, 2) + 50.0  # a level jump between series must not matter
    f = ts.fit_ar([np.diff(a), np.diff(b)], 1)
    assert f["nobs"] == 2 * (4000 - 1 - 1)


def test_select_order_finds_ar3():
    z = simulate_ar([0.242, 0.220, -0.462], 20000, 3)
    fits = ts.select_order([z], 8)
    assert min(fits, key=lambda f: f["bic"])["n"] == 3
    assert len({f["nobs"] for f in fits}) == 1  # same sample for every order


def test_residuals_of_exact_arima_are_the_innovations():
    ar = np.array([0.242, 0.220, -0.462])
    z = simulate_ar(ar, 5000, 4)
    x = np.cumsum(z)
    a = ts.residuals(x, ts.expand_arima(ar, 1))
    e = z[4:] - np.column_stack([z[4 - i:z.size - i] for i in (1, 2, 3)]) @ ar
    np.testing.assert_allclose(a, e, atol=1e-9)


def test_differencing_diagnostics():
    rng = np.random.default_rng(5)
    walk = np.cumsum(rng.normal(size=4000))
    assert ts.choose_d(ts.stationarity_tests(walk)) == 1
    white = rng.normal(size=4000)
    assert ts.choose_d(ts.stationarity_tests(white)) == 0
    # Differenced white noise: MA(1) with a unit root, lag-1 autocorrelation -1/2.
    assert ts.lag1_autocorrelation(np.diff(white)) == pytest.approx(-0.5, abs=0.03)
    assert np.all(np.abs(ts.ar_roots(paper.AR)) > 1.0)


@pytest.mark.parametrize("kind", ["white", "walk", "ar2", "short"])
def test_adf_matches_statsmodels(kind):
    from statsmodels.tsa.stattools import adfuller

    rng = np.random.default_rng(11)
    x = {"white": rng.normal(size=3000), "walk": np.cumsum(rng.normal(size=3000)),
         "ar2": simulate_ar(np.array([0.5, -0.3]), 3000, 12), "short": rng.normal(size=40)}[kind]
    for d in range(3):
        y = np.diff(x, d)
        stat, p, lags = ts.adf_test(y)
        ref_stat, ref_p, ref_lags, *_ = adfuller(y, autolag="AIC", result_object=False)
        assert lags == ref_lags
        assert stat == pytest.approx(ref_stat, rel=1e-9)
        assert p == pytest.approx(ref_p, rel=1e-9, abs=1e-12)


@pytest.mark.parametrize("kind", ["white", "walk", "ma3", "short", "ar1"])
def test_kpss_matches_statsmodels(kind):
    from statsmodels.tsa.stattools import kpss

    rng = np.random.default_rng(12)
    x = {"white": rng.normal(size=3000), "walk": np.cumsum(rng.normal(size=3000)),
         "ma3": np.convolve(rng.normal(size=5000), [1.0, 0.9, 0.5, 0.2]), "short": rng.normal(size=40),
         "ar1": lfilter([1.0], [1.0, -0.995], rng.normal(size=3000))}[kind]
    for d in range(3):
        y = np.diff(x, d)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # statsmodels' warning that p is clipped to the table
            ref = kpss(y, regression="c", nlags="auto", result_object=False)
        assert ts.kpss_test(y) == (pytest.approx(ref[0], rel=1e-12), pytest.approx(ref[1], abs=1e-12), ref[2])
    if kind == "ar1":  # a statistic inside the table, so the interpolated p-value is compared too
        assert 0.01 < ts.kpss_test(x)[1] < 0.10


def test_stationarity_tests_record_a_constant_series_as_nan_with_a_warning():
    with pytest.warns(UserWarning) as caught:
        rows = ts.stationarity_tests(np.full(500, 3.0), max_d=1)
    expected = [f"stationarity tests failed for d = {d}: the series is constant" for d in (0, 1)]
    assert [str(w.message) for w in caught] == expected
    assert [r["d"] for r in rows] == [0, 1]
    assert all(np.isnan(r[k]) for r in rows for k in ("adf_stat", "adf_p", "kpss_stat", "kpss_p"))


def test_mackinnon_p_matches_statsmodels_across_both_surfaces_and_the_bounds():
    from statsmodels.tsa.adfvalues import mackinnonp

    stats = np.r_[np.linspace(-20.0, 3.0, 461), ts.TAU_MIN, ts.TAU_STAR, ts.TAU_MAX]
    ours = np.array([ts.mackinnon_p(t) for t in stats])
    ref = np.array([mackinnonp(t, regression="c", N=1) for t in stats])
    np.testing.assert_allclose(ours, ref, rtol=1e-12, atol=0)
    assert ours[0] == 0.0 and ours[460] == 1.0 and np.all(np.diff(ours[:461]) >= 0)


def test_adf_rejects_a_constant_series():
    with pytest.raises(ValueError, match="constant"):
        ts.adf_test(np.ones(100))


def test_autocorrelations_match_statsmodels_and_an_ar1():
    from statsmodels.tsa.stattools import acf, pacf

    rng = np.random.default_rng(11)
    x = lfilter([1.0], [1.0, -0.7], rng.standard_normal(20000))  # AR(1), phi = 0.7
    r, p = ts.autocorrelation(x, 12), ts.partial_autocorrelation(x, 12)
    np.testing.assert_allclose(r, acf(x, nlags=12, fft=True), atol=1e-12)
    np.testing.assert_allclose(p, pacf(x, nlags=12, method="ywm"), atol=1e-12)
    # Known answers: r(k) = 0.7^k, phi_11 = 0.7 and phi_kk = 0 beyond (within 4 / sqrt(n)).
    np.testing.assert_allclose(r[:4], 0.7 ** np.arange(4), atol=0.03)
    assert p[1] == pytest.approx(0.7, abs=0.03) and np.all(np.abs(p[2:]) < 4 / np.sqrt(x.size))
    assert ts.lag1_autocorrelation(x) == r[1]


def test_autocorrelation_needs_fewer_lags_than_samples():
    with pytest.raises(ValueError, match="5 lags of 5 samples"):
        ts.autocorrelation(np.arange(5.0), 5)
