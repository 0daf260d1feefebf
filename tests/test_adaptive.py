"""Adaptive filters, RTS smoother, low-pass baselines and the noise MLE (gyroakf.filters.sage_husa,
iae, vb, rts, lowpass, mle), against the plain references in tests/reference.py."""
import numpy as np
import pytest
import reference as ref_impl
from numpy.polynomial import polynomial as Pn
from scipy.signal import lfilter
from statsmodels.tsa.statespace.kalman_filter import KalmanFilter

from gyroakf.common import paper
from gyroakf.common.units import RPS_PER_DPS
from gyroakf.filters import iae, kalman, lowpass, mle, rts, sage_husa, steps, vb
from gyroakf.noise import timeseries as ts

ADAPTIVE = [
    (sage_husa.sage_husa, ref_impl.sage_husa_reference, {"b": 0.97}),
    (iae.innovation_adaptive, ref_impl.innovation_adaptive_reference, {"window": 7}),
    (iae.innovation_adaptive, ref_impl.innovation_adaptive_reference, {"window": 100}),
    (vb.vb_adaptive, ref_impl.vb_adaptive_reference, {"rho": 0.99, "iterations": 3}),
    (vb.vb_adaptive, ref_impl.vb_adaptive_reference, {"rho": 1 - 1e-3, "iterations": 1, "alpha0": 5.0}),
]


def random_stable_model(rng, n, d):
    """AR(n) with roots drawn inside the unit circle, expanded with d differences
    (as in tests/test_kalman.py)."""
    roots = rng.uniform(0.2, 0.9, n) * np.exp(1j * rng.uniform(0, np.pi, n))
    roots = np.r_[roots[: n // 2], np.conj(roots[: n // 2]), rng.uniform(-0.9, 0.9, n % 2)]
    ar = -np.real(np.poly(roots))[1:]
    return ts.expand_arima(ar, d)


def time_varying_data(rng, n, stationary=False):
    """Measurement noise whose std steps up and down (so R must move), on a drifting level
    at 40 deg/s, or on zero for a stationary (d = 0) model."""
    sd = np.where((np.arange(n) // 700) % 2 == 0, 0.1, 0.3)
    level = 0.0 if stationary else 40 + np.cumsum(rng.normal(0, 0.05, n))
    return level + rng.normal(0, 1, n) * sd


def simulate(rng, coeffs, q, r, n, level=0.0, warmup=500):
    """State x_k = sum Phi_i x_{k-i} + a_k, a ~ N(0, q), and z = x + v, v ~ N(0, r)."""
    a = rng.normal(0, np.sqrt(q), n + warmup)
    x = lfilter([1.0], np.r_[1.0, -np.asarray(coeffs)], a)[warmup:] + level
    return x, x + rng.normal(0, np.sqrt(r), n)


@pytest.mark.parametrize("fast,ref,kw", ADAPTIVE)
@pytest.mark.parametrize("seed,n,d", [(0, 3, 1), (1, 1, 0), (2, 5, 1), (4, 2, 2)])
def test_adaptive_core_matches_reference(fast, ref, kw, seed, n, d):
    rng = np.random.default_rng(seed)
    coeffs = random_stable_model(rng, n, d)
    z = time_varying_data(rng, 2500, stationary=d == 0)
    q = 10 ** rng.uniform(-4, -2)
    est, r, P = fast(z, coeffs, q, 0.02, 0.03, store_cov=True, **kw)
    est_ref, r_ref, P_ref = ref(z, coeffs, q, 0.02, 0.03, **kw)
    np.testing.assert_allclose(est, est_ref, atol=1e-9, rtol=0)
    np.testing.assert_allclose(r, r_ref, atol=1e-9, rtol=0)
    np.testing.assert_allclose(P, P_ref, atol=1e-9, rtol=0)
    assert r.max() > 1.5 * r.min()  # the data made R move


@pytest.mark.parametrize("seed,n,d", [(5, 3, 1), (6, 1, 0), (7, 4, 1)])
def test_loglik_and_rts_match_reference(seed, n, d):
    rng = np.random.default_rng(seed)
    coeffs = random_stable_model(rng, n, d)
    z = time_varying_data(rng, 1500, stationary=d == 0)
    r = 0.01 + 0.05 * rng.random(z.size)
    q = 10 ** rng.uniform(-4, -2)
    for rr in (r, 0.03):
        ll = mle.kf_loglik(z, coeffs, q, rr, p0=0.04, burn_in=20)
        ll_ref = ref_impl.kf_loglik_reference(z, coeffs, q, rr, 0.04, burn_in=20)
        assert ll == pytest.approx(ll_ref, rel=1e-10)
        est, var = rts.rts_smoother(z, coeffs, q, rr, 0.04, return_var=True)
        est_ref, var_ref = ref_impl.rts_reference(z, coeffs, q, rr, 0.04)
        np.testing.assert_allclose(est, est_ref, atol=1e-9, rtol=0)
        np.testing.assert_allclose(var, var_ref, atol=1e-12, rtol=0)
    # The last smoothed sample is the filtered one.
    kf, _ = kalman.run_filter(z, coeffs, q, 0.04, r=r)
    assert rts.rts_smoother(z, coeffs, q, r, 0.04)[-1] == pytest.approx(kf[-1], abs=1e-12)


@pytest.mark.parametrize("fast,kw", [(sage_husa.sage_husa, {}), (iae.innovation_adaptive, {}),
                                     (vb.vb_adaptive, {})])
def test_adaptive_r_settles_near_truth(fast, kw):
    rng = np.random.default_rng(20)
    coeffs = ts.expand_arima([0.6, -0.2], 0)
    q, r_true = 0.002, 0.03
    x, z = simulate(rng, coeffs, q, r_true, 20000)
    est, r, P = fast(z, coeffs, q, 0.3, 0.01, store_cov=True, **kw)
    assert r[z.size // 2:].mean() == pytest.approx(r_true, rel=0.15)
    assert np.var(est - x) < 0.2 * np.var(z - x)  # and it filters
    np.testing.assert_array_equal(P, np.swapaxes(P, 1, 2))  # the upper triangle, mirrored
    assert np.linalg.eigvalsh(P).min() > -1e-12


def test_sage_husa_ignores_r0_and_iae_uses_past_innovations():
    rng = np.random.default_rng(21)
    coeffs = ts.expand_arima(paper.AR, 1)
    z = time_varying_data(rng, 3000)
    # d_0 = 1: R_{-1} = r0 has no weight.
    np.testing.assert_array_equal(sage_husa.sage_husa(z, coeffs, 0.002, 0.01, 0.03)[1],
                                  sage_husa.sage_husa(z, coeffs, 0.002, 5.0, 0.03)[1])
    # IAE: R_k does not depend on z_k (only on innovations up to k-1).
    k = 1234
    z2 = z.copy()
    z2[k] += 10.0
    r1 = iae.innovation_adaptive(z, coeffs, 0.002, 0.02, 0.03)[1]
    r2 = iae.innovation_adaptive(z2, coeffs, 0.002, 0.02, 0.03)[1]
    assert r1[k] == r2[k] and r1[k + 1] != r2[k + 1]
    assert iae.innovation_adaptive(z, coeffs, 0.002, 0.0123, 0.03)[1][0] == 0.0123


def test_rts_smoother_beats_the_filter():
    rng = np.random.default_rng(22)
    coeffs = ts.expand_arima(paper.AR, 1)
    q, r = 0.0019, 0.0267
    x, z = simulate(rng, coeffs, q, r, 20000, level=40.0)
    kf, _ = kalman.run_filter(z, coeffs, q, r, r=r)
    sm, var = rts.rts_smoother(z, coeffs, q, r, r, return_var=True)
    err_kf, err_sm = np.var((kf - x)[100:]), np.var((sm - x)[100:])
    assert err_sm < 0.8 * err_kf
    # The smoother's own variance predicts its error.
    assert err_sm == pytest.approx(var[100:].mean(), rel=0.1)


@pytest.mark.parametrize("alpha,n", [(1.0, 1), (0.1, 37), (0.003, 250)])
def test_lowpass_and_moving_average_equal_their_loops(alpha, n):
    # The defining loops, and scipy.signal.lfilter, to 1e-12 on a 40 deg/s record
    rng = np.random.default_rng(23)
    z = rng.normal(40, 1, 3000) + np.cumsum(rng.normal(0, 0.01, 3000))
    y = lowpass.first_order_lowpass(z, alpha)
    np.testing.assert_allclose(y, ref_impl.lowpass_reference(z, alpha), rtol=0, atol=1e-12)
    np.testing.assert_allclose(y, lfilter([alpha], [1.0, alpha - 1.0], z, zi=[(1.0 - alpha) * z[0]])[0],
                               rtol=0, atol=1e-12)
    assert y[0] == z[0]
    ma = lowpass.moving_average(z, n)
    np.testing.assert_allclose(ma, ref_impl.moving_average_reference(z, n), rtol=0, atol=1e-12)
    np.testing.assert_allclose(ma[n - 1:], lfilter(np.full(n, 1.0 / n), [1.0], z)[n - 1:], rtol=0, atol=1e-12)
    np.testing.assert_array_equal(lowpass.moving_average(z, 1), z)
    np.testing.assert_array_equal(lowpass.first_order_lowpass(z, 1.0), z)
    assert lowpass.moving_average(z[:5], 10).size == 5 and lowpass.moving_average(z[:0], 3).size == 0


@pytest.mark.parametrize("lag", [0.0, 3.0, 7.5, 40.0])
def test_lowpass_delays_a_ramp_by_the_stated_lag(lag):
    slope = 0.37
    z = 12.0 + slope * np.arange(100_000)
    alpha = lowpass.lowpass_alpha_for_lag(lag)
    assert (1 - alpha) / alpha == pytest.approx(lag)
    measured = (z[-1] - lowpass.first_order_lowpass(z, alpha)[-1]) / slope
    assert measured == pytest.approx(lag, abs=1e-6)


@pytest.mark.parametrize("lag,n", [(0.0, 1), (3.0, 7), (12.0, 25), (12.3, 26), (12.25, 26)])
def test_moving_average_delays_a_ramp_by_the_stated_lag(lag, n):
    slope = 0.37
    z = 12.0 + slope * np.arange(100_000)
    assert lowpass.moving_average_for_lag(lag) == n
    y = lowpass.moving_average(z, n)
    measured = (z[n:] - y[n:]) / slope
    np.testing.assert_allclose(measured, (n - 1) / 2, atol=1e-6)


@pytest.mark.parametrize("burn_in", [0, 30])
def test_loglik_matches_statsmodels(burn_in):
    rng = np.random.default_rng(24)
    coeffs = ts.expand_arima(paper.AR, 1)
    m = coeffs.size
    z = time_varying_data(rng, 3000)
    q, r, p0 = 0.0019, 0.0267, 0.05
    phi = ts.companion(coeffs)
    H = np.zeros((1, m))
    H[0, 0] = 1.0
    kf = KalmanFilter(k_endog=1, k_states=m, k_posdef=1)
    kf.bind(z.reshape(-1, 1))
    kf.design, kf.transition, kf.selection = H, phi, H.T
    kf.state_cov, kf.obs_cov = np.array([[q]]), np.array([[r]])
    x0, P0 = steps.initial_state(z[0], m, p0)
    kf.initialize_known(phi @ x0, phi @ P0 @ phi.T + q * H.T @ H)
    kf.loglikelihood_burn = burn_in
    assert mle.kf_loglik(z, coeffs, q, r, p0=p0, burn_in=burn_in) == pytest.approx(kf.loglike(),
                                                                                rel=1e-6)


def _rate_logs(seed, coeffs, q, c_true, rates_dps, n):
    rng = np.random.default_rng(seed)
    out = []
    for w in rates_dps:
        r = Pn.polyval(w * RPS_PER_DPS, c_true)
        out.append(simulate(rng, coeffs, q, r, n, level=w)[1])
    return out


def test_mle_noise_recovers_q_and_rate_dependent_r():
    coeffs = ts.expand_arima(paper.AR, 1)
    q, c_true, rates = 0.0019, np.array([0.02, 0.002, 0.003]), [0.0, 100.0, 200.0]
    zs = _rate_logs(25, coeffs, q, c_true, rates, 20000)
    fit = mle.mle_noise(zs, rates, coeffs, order=2)
    assert fit["converged"], fit["message"]
    assert fit["nobs"] == 3 * (20000 - 100)
    assert abs(fit["q"] - q) < 3 * fit["q_se"]
    assert np.all(np.abs(fit["var_coef_rps"] - c_true) < 3 * fit["var_coef_se"])
    assert fit["q_se"] < 0.05 * q  # and the errors are small enough to mean something
    # Exactly order+1 rates: R at the rates is the per-rate ML variance.
    r_true = Pn.polyval(np.array(rates) * RPS_PER_DPS, c_true)
    np.testing.assert_allclose(fit["anchor_r_dps2"], r_true, rtol=0.05)
    # The optimum beats the truth in likelihood.
    ll_true = sum(mle.kf_loglik(z, coeffs, q, r, p0=r, burn_in=100) for z, r in zip(zs, r_true))
    assert fit["loglik"] >= ll_true


def test_mle_noise_with_more_rates_than_coefficients():
    coeffs = ts.expand_arima([0.5, -0.2], 1)
    q, c_true, rates = 0.002, np.array([0.02, 0.004]), [0.0, 60.0, 120.0, 180.0]
    zs = _rate_logs(26, coeffs, q, c_true, rates, 8000)
    fit = mle.mle_noise(zs, rates, coeffs, order=1)
    assert fit["converged"], fit["message"]
    assert abs(fit["q"] - q) < 3 * fit["q_se"]
    assert np.all(np.abs(fit["var_coef_rps"] - c_true) < 3 * fit["var_coef_se"])
    with pytest.raises(ValueError, match="distinct rates"):
        mle.mle_noise(zs[:2], rates[:2], coeffs, order=2)


def test_central_hessian_is_exact_on_a_quadratic_and_matches_statsmodels():
    from statsmodels.tools.numdiff import approx_hess3

    a = np.array([[4.0, 1.0, -0.5], [1.0, 3.0, 0.2], [-0.5, 0.2, 2.0]])
    quad = lambda x: 0.5 * x @ a @ x + x.sum()  # noqa: E731
    x0 = np.array([0.3, -2.0, 5.0])  # no truncation error: only rounding
    np.testing.assert_allclose(mle.central_hessian(quad, x0), a, rtol=1e-5, atol=1e-5)
    f = lambda x: np.exp(x[0]) * np.sin(x[1]) + x[0] ** 2 * x[2] ** 3  # noqa: E731
    x1 = np.array([-1.3, 0.7, 4.0])
    np.testing.assert_array_equal(mle.central_hessian(f, x1), approx_hess3(x1, f))
