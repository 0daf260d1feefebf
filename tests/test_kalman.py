"""Compiled core against the plain matrix filter, covariance properties, steady state."""
import numpy as np
import pytest
from reference import kf_reference
from scipy.linalg import solve_discrete_are

from gyroakf.common import paper
from gyroakf.filters import kalman
from gyroakf.noise import timeseries as ts


def random_stable_model(rng, n, d):
    """AR(n) with roots drawn inside the unit circle, expanded with d differences."""
    roots = rng.uniform(0.2, 0.9, n) * np.exp(1j * rng.uniform(0, np.pi, n))
    roots = np.r_[roots[: n // 2], np.conj(roots[: n // 2]), rng.uniform(-0.9, 0.9, n % 2)]
    ar = -np.real(np.poly(roots))[1:]
    return ts.expand_arima(ar, d)


@pytest.mark.parametrize("seed,n,d", [(0, 3, 1), (1, 1, 0), (2, 4, 1), (3, 10, 1), (4, 2, 2)])
def test_core_matches_reference_time_varying_r(seed, n, d):
    rng = np.random.default_rng(seed)
    coeffs = random_stable_model(rng, n, d)
    z = 40 + np.cumsum(rng.normal(0, 0.05, 3000)) + rng.normal(0, 0.16, 3000)
    r = 0.02 + 0.03 * rng.random(z.size)
    q = 10 ** rng.uniform(-4, -1)
    est, r_used, P = kalman.run_filter(z, coeffs, q, 0.03, r=r, store_cov=True)
    ref, r_ref, P_ref = kf_reference(z, ts.companion(coeffs), q, 0.03, r=r)
    np.testing.assert_allclose(est, ref, atol=1e-9, rtol=0)
    np.testing.assert_allclose(P, P_ref, atol=1e-9, rtol=0)
    np.testing.assert_array_equal(r_used, r)


def test_core_matches_reference_with_rate_dependent_r():
    rng = np.random.default_rng(10)
    coeffs = ts.expand_arima(paper.AR, 1)
    t = np.arange(8000) / 100
    z = 150 * np.sin(2 * np.pi * t / 40) + rng.normal(0, 0.2, t.size)
    poly = np.array([0.0267, -0.0003, 0.0005, 0.0, 0.0003])
    est, r_used = kalman.run_filter(z, coeffs, 0.0019, 0.0267, var_coef_rps=poly, floor_dps2=1e-4)
    ref, r_ref, _ = kf_reference(z, ts.companion(coeffs), 0.0019, 0.0267,
                                        var_coef_rps=poly, floor_dps2=1e-4)
    np.testing.assert_allclose(est, ref, atol=1e-9, rtol=0)
    np.testing.assert_allclose(r_used, r_ref, atol=1e-15)
    assert r_used.max() > 0.04  # R really follows the rate


def test_long_input_stays_finite_and_matches():
    rng = np.random.default_rng(11)
    coeffs = random_stable_model(rng, 3, 1)
    z = rng.normal(0, 0.16, 200_000) + 40
    r = np.full(z.size, 0.0267)
    est, _ = kalman.run_filter(z, coeffs, 0.0019, 0.0267, r=r)
    ref, _, _ = kf_reference(z[:20000], ts.companion(coeffs), 0.0019, 0.0267, r=r[:20000])
    np.testing.assert_allclose(est[:20000], ref, atol=1e-9, rtol=0)
    assert np.all(np.isfinite(est))


@pytest.mark.parametrize("seed,n,d", [(20, 3, 1), (21, 10, 1), (22, 2, 2)])
def test_fixed_r_holds_the_steady_state_gain_without_changing_the_filter(seed, n, d):
    """With R fixed the core holds the gain once P stops changing (steps.STEADY_RTOL):
    the estimate and the held P must stay the plain-matrix recursion's."""
    rng = np.random.default_rng(seed)
    coeffs = random_stable_model(rng, n, d)
    z = rng.normal(0, 0.16, 4000) + 40 + np.cumsum(rng.normal(0, 0.01, 4000))
    q, r = 10 ** rng.uniform(-3, -1.5), 0.0267
    est, _, P = kalman.run_filter(z, coeffs, q, r, r=r, store_cov=True)
    ref, _, P_ref = kf_reference(z, ts.companion(coeffs), q, r, r=np.full(z.size, r))
    np.testing.assert_allclose(est, ref, atol=1e-10, rtol=0)
    np.testing.assert_allclose(P[-1], P_ref[-1], rtol=1e-11, atol=1e-15)
    # held, not recomputed (the plain recursion at m = 11 still moves in the last ulp here)
    assert np.all(P[-2000:] == P[-1])


def test_covariance_symmetric_psd():
    rng = np.random.default_rng(12)
    coeffs = random_stable_model(rng, 4, 1)
    z = rng.normal(0, 0.16, 5000)
    _, _, P = kalman.run_filter(z, coeffs, 1e-3, 0.03, r=0.02 + 0.02 * rng.random(z.size),
                                store_cov=True)
    np.testing.assert_array_equal(P, np.swapaxes(P, 1, 2))  # the upper triangle, mirrored
    assert np.linalg.eigvalsh(P).min() > -1e-12


def test_steady_state_covariance_solves_the_riccati_equation():
    coeffs = ts.expand_arima([0.5, -0.2], 0)
    phi = ts.companion(coeffs)
    q, r = 0.01, 0.05
    z = np.random.default_rng(13).normal(size=4000)
    _, _, P = kalman.run_filter(z, coeffs, q, r, r=r, store_cov=True)
    Q = np.zeros((2, 2))
    Q[0, 0] = q
    H = np.array([[1.0, 0.0]])
    P_prior = solve_discrete_are(phi.T, H.T, Q, np.array([[r]]))
    P_post = P_prior - P_prior @ H.T @ H @ P_prior / (P_prior[0, 0] + r)
    np.testing.assert_allclose(P[-1], P_post, rtol=1e-8)


def test_kf_and_akf_agree_when_variance_model_is_flat():
    rng = np.random.default_rng(14)
    z = 40 + rng.normal(0, 0.16, 3000)
    coeffs = ts.expand_arima(paper.AR, 1)
    kf, akf, r = kalman.kf_and_akf(z, kalman.model_dict(coeffs, 0.0019, [0.0267], 1e-4, 0.0267))
    np.testing.assert_allclose(kf, akf, atol=1e-12)
    assert np.all(r == 0.0267)


@pytest.mark.parametrize("m", [1, 2, 3, 4])
@pytest.mark.parametrize("r_kind", ["fixed", "per_sample", "rate_dependent"])
def test_register_core_matches_reference_and_array_core(m, r_kind):
    """The state sizes whose filter keeps the state in registers and forms the next gain
    terms while dividing (kalman.REGISTER_MAX_M): the plain matrix form, and the array form
    of the same recursion that larger states use, agree to rounding for every R source."""
    assert m <= kalman.REGISTER_MAX_M
    rng = np.random.default_rng(30 + m)
    coeffs = random_stable_model(rng, m - 1, 1) if m > 1 else np.array([0.97])
    t = np.arange(5000) / 100
    z = 40 + 100 * np.sin(2 * np.pi * t / 30) + rng.normal(0, 0.16, t.size)
    q = 10 ** rng.uniform(-3, -1)
    kw = {"fixed": {"r": 0.0267}, "per_sample": {"r": 0.02 + 0.03 * rng.random(z.size)},
          "rate_dependent": {"var_coef_rps": np.array([0.0267, -0.0003, 0.0005, 0.0, 0.0003]),
                             "floor_dps2": 1e-4}}[r_kind]
    est, r_used, P = kalman.run_filter(z, coeffs, q, 0.03, store_cov=True, **kw)
    ref, r_ref, P_ref = kf_reference(z, ts.companion(coeffs), q, 0.03, **kw)
    np.testing.assert_allclose(est, ref, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(P, P_ref, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(r_used, r_ref, rtol=1e-13)
    if m == 4:  # the array form, compiled for the same m (the register form's fallback)
        from gyroakf.common.jit import numba
        from gyroakf.filters import steps

        array_core = numba.njit(nogil=True)(kalman._array_core(m))
        x0, P0 = steps.initial_state(z[0], m, 0.03)
        r_arr = steps.r_array(kw.get("r", 0.0), z.size)
        poly = np.asarray(kw.get("var_coef_rps", np.empty(0)), dtype=float)
        est_a = array_core(z, coeffs, q, r_arr, x0, P0, poly, kw.get("floor_dps2", 0.0),
                           np.empty((0, m, m)), np.empty(z.size if poly.size else 0))
        np.testing.assert_allclose(est, est_a, rtol=1e-13, atol=0)
