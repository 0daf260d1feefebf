"""Eq. 1 and Table 1: published numbers and the unit question."""
import numpy as np
import pytest

from gyroakf.common import chisquare, paper
from gyroakf.noise import variance as V


def table1():
    t = paper.numbers()["table1_variance"]
    return np.array([r["rate_dps"] for r in t], float), np.array([r["variance"] for r in t])


def test_paper_eq1_needs_rad_per_s():
    # Published check values, w converted from deg/s to rad/s inside evaluate().
    assert V.evaluate(paper.EQ1_RPS, 40.0) == pytest.approx(0.02681, abs=5e-6)
    assert V.evaluate(paper.EQ1_RPS, 150.0) == pytest.approx(0.04343, abs=5e-6)
    # Read in deg/s the same coefficients are absurd (1.5e5 at 150 deg/s).
    assert np.polynomial.polynomial.polyval(150.0, paper.EQ1_RPS) > 1e5


def test_fit_to_table1_recovers_eq1():
    rate, var = table1()
    assert rate.size == 18
    var_coef_rps = V.fit_variance_model(rate, var, 4)
    np.testing.assert_allclose(var_coef_rps, paper.EQ1_RPS, atol=1e-4)
    # The fitted curve reproduces Table 1 to within its scatter.
    assert np.sqrt(np.mean((V.evaluate(var_coef_rps, rate) - var) ** 2)) < 1e-3


def test_deg_per_s_coefficients_are_the_same_polynomial():
    var_coef_rps = np.array([0.02, -0.001, 0.003, 0.0002, 0.0004])
    w_dps = np.linspace(-200, 200, 11)
    np.testing.assert_allclose(np.polynomial.polynomial.polyval(w_dps, V.coefficients_per_dps(var_coef_rps)),
                               V.evaluate(var_coef_rps, w_dps), rtol=1e-12)


def test_floor_and_negative_ranges_warn():
    var_coef_rps = np.array([0.01, 0.0, -0.02])  # 0.01 - 0.02 w^2: negative beyond |w| = 0.707 rad/s
    assert V.evaluate(var_coef_rps, 60.0, floor_dps2=1e-4) == pytest.approx(1e-4)
    with pytest.warns(UserWarning, match=r"below the floor .* for rates"):
        ranges = V.warn_if_floored(var_coef_rps, -90, 90, 1e-4, "model.json")
    assert len(ranges) == 2 and ranges[0][0] == -90 and ranges[1][1] == 90
    assert abs(ranges[1][0] - np.rad2deg(np.sqrt((0.01 - 1e-4) / 0.02))) < 0.2


def test_pooled_stats_within_file_variance():
    rng = np.random.default_rng(1)
    a, b = rng.normal(0, 1, 5000), rng.normal(10, 1, 5000)  # bias jump between files
    n, mean, var = V.pooled_stats([V.log_stats(a), V.log_stats(b)])
    assert n == 10000 and mean == pytest.approx(np.r_[a, b].mean())
    assert var == pytest.approx(1.0, abs=0.05)  # not inflated by the 10 deg/s jump


def test_order_selection_prefers_true_order():
    rng = np.random.default_rng(2)
    rate = np.linspace(-150, 150, 31)
    truth = np.array([0.02, 0.0, 0.004])
    var = V.evaluate(truth, rate) + rng.normal(0, 2e-5, rate.size)
    rows = V.order_selection(rate, var, 5)
    assert min(rows, key=lambda r: r["aicc"])["order"] == 2
    assert min(rows, key=lambda r: r["loo_rmse"])["order"] == 2


def test_variance_interval_by_hand():
    from scipy.stats import chi2

    from gyroakf.noise.variance import variance_interval

    lo, hi = variance_interval(2.0, 10, ci=0.9)
    assert lo == pytest.approx(20 / chi2.ppf(0.95, 10)) and lo == pytest.approx(20 / 18.307, rel=1e-4)
    assert hi == pytest.approx(20 / 3.9403, rel=1e-4)
    dof = np.array([1.0, 2.5, 10.0, 57.3, 5999.0])  # effective dofs are not whole numbers
    lo, hi = variance_interval(np.ones(dof.size), dof, ci=0.95)
    np.testing.assert_array_equal(lo, dof / chi2.ppf((1 + 0.95) / 2, dof))
    np.testing.assert_array_equal(hi, dof / chi2.ppf((1 - 0.95) / 2, dof))
    q = np.linspace(1e-6, 1 - 1e-6, 7)[:, None]
    np.testing.assert_array_equal(chisquare.quantile(q, dof), chi2.ppf(q, dof))


def test_variance_interval_covers_at_its_level():
    from gyroakf.noise.variance import effective_dof, variance_interval

    rng = np.random.default_rng(0)
    x = rng.standard_normal((2000, 50))
    lo, hi = variance_interval(x.var(axis=1, ddof=1), 49, ci=0.9)
    assert 0.87 < np.mean((lo <= 1) & (1 <= hi)) < 0.93
    # AR(1), phi = 0.8: far fewer degrees of freedom than samples, 0.9-interval holds again.
    from scipy.signal import lfilter

    e = rng.standard_normal((400, 3000))
    e[:, 0] /= np.sqrt(1 - 0.64)  # start in the stationary distribution
    ar = lfilter([1.0], [1.0, -0.8], e, axis=1)
    dof = np.array([effective_dof(r) for r in ar])
    assert np.median(dof) == pytest.approx(2999 * 0.36 / 1.64, rel=0.1)  # (1 - phi^2) / (1 + phi^2)
    lo, hi = variance_interval(ar.var(axis=1, ddof=1), dof, ci=0.9)
    true = 1 / (1 - 0.64)
    assert 0.85 < np.mean((lo <= true) & (true <= hi)) < 0.95
