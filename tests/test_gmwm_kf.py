"""The KF whose state model is a GMWM noise model (model source 'gmwm'): the compiled core
against the plain matrix filter, the state model's matrices, the filter's consistency on
records drawn from its own model, and the filter_model / kf_and_akf plumbing."""
import numpy as np
import pytest
from reference import statespace_reference

from gyroakf.common.units import RPS_PER_DPS
from gyroakf.filters import gmwm_kf, kalman
from gyroakf.noise import gmwm

FS = 100.0
FULL = [("WN", "sigma2", 4e-3), ("QN", "q2", 2e-3), ("GM1", "sigma2", 1e-3), ("GM1", "tau_s", 0.5),
        ("GM2", "sigma2", 3e-4), ("GM2", "tau_s", 20.0), ("RW", "gamma2", 1e-8), ("DR", "omega", 1e-6)]


def test_state_model_matrices_of_every_process():
    m = gmwm_kf.state_model(FULL, FS, 1e-4)
    assert m["states"] == ["rate", "DR", "GM1", "GM2", "QN e_k", "QN e_k-1"]
    np.testing.assert_array_equal(m["H"], [1, 0, 1, 1, 1, -1])
    phi1, phi2 = np.exp(-1 / (FS * 0.5)), np.exp(-1 / (FS * 20.0))
    expect = np.diag([1.0, 1.0, phi1, phi2, 0.0, 0.0])
    expect[0, 1] = expect[5, 4] = 1.0
    np.testing.assert_allclose(m["Phi"], expect)
    # A GM's driving noise keeps its stationary variance; the RW bias adds to the rate's.
    np.testing.assert_allclose(np.diag(m["Q"]), [1e-4 + 1e-8, 0, 1e-3 * (1 - phi1**2), 3e-4 * (1 - phi2**2),
                                                 2e-3, 0])
    assert m["r_wn"] == 4e-3 and m["q"] == pytest.approx(1e-4 + 1e-8)
    np.testing.assert_allclose(m["p0"][1:], [1e-12, 1e-3, 3e-4, 2e-3, 2e-3])


@pytest.mark.parametrize("bad,message", [
    ([("WN", "sigma2", 1e-3), ("XX", "a", 1.0)], "XX a: not a parameter"),
    ([("WN", "sigma2", -1e-3)], "not a variance"),
    ([("GM1", "sigma2", 1e-3), ("GM1", "tau_s", 0.0)], "correlation time must be > 0"),
    ([("WN", "sigma2", np.nan)], "not a variance"),
    ([("WN", "gamma2", 1e-3)], "WN gamma2: not a parameter"),
    ([("GM1", "sigma2", 1e-3)], "GM1 has no tau_s"),
    ([("WN", "sigma2", 1e-3), ("WN", "sigma2", 2e-3)], "WN sigma2 is given twice"),
    ([("GMx", "sigma2", 1e-3)], "GMx sigma2: not a parameter"),
])
def test_state_model_refuses_bad_terms(bad, message):
    with pytest.raises(ValueError, match=message):
        gmwm_kf.state_model(bad, FS, 1e-4)


@pytest.mark.parametrize("terms", [FULL, FULL[:6], [FULL[0], FULL[2], FULL[3]], [FULL[0], FULL[1]]])
def test_core_matches_the_plain_matrix_filter(terms):
    rng = np.random.default_rng(3)
    z = 40 + np.cumsum(rng.normal(0, 0.01, 4000)) + rng.normal(0, 0.07, 4000)
    m = gmwm_kf.state_model(terms, FS, 1e-4)
    x0 = np.r_[z[0], np.zeros(m["H"].size - 1)]
    P0 = np.diag(np.r_[0.005, m["p0"][1:]])
    r = 0.003 + 0.004 * rng.random(z.size)
    poly = {"var_coef_rps": np.array([0.004, 0.0, 0.02]), "floor_dps2": 1e-3}
    for kwargs in ({"r": 0.005}, {"r": r}, poly):
        est, r_used = gmwm_kf.run_gmwm_filter(z, m, 0.005, **kwargs)
        ref, r_ref = statespace_reference(z, m["Phi"], m["Q"], m["H"], x0, P0, **kwargs)
        np.testing.assert_allclose(est, ref, atol=1e-9, rtol=0)
        np.testing.assert_allclose(r_used, r_ref, rtol=1e-12)


def test_white_noise_alone_is_the_random_walk_kf_of_the_companion_core():
    z = 40 + np.random.default_rng(1).normal(0, 0.1, 20_000)
    est, _ = gmwm_kf.run_gmwm_filter(z, gmwm_kf.state_model([("WN", "sigma2", 0.01)], FS, 1e-4), 0.01, r=0.01)
    ref, _ = kalman.run_filter(z, [1.0], 1e-4, 0.01, r=0.01)
    np.testing.assert_allclose(est, ref, atol=1e-12, rtol=0)


def test_the_held_gain_is_the_full_recursion():
    """Fixed R: the gain is held once P converges (with a drift state too: its variance falls
    as 1/k^3, below the test's tolerance within the record)."""
    rng = np.random.default_rng(8)
    z = 40 + rng.normal(0, 0.07, 40_000)
    for terms, atol in ((FULL[:6], 1e-11), (FULL, 1e-9)):
        m = gmwm_kf.state_model(terms, FS, 1e-4)
        held, _ = gmwm_kf.run_gmwm_filter(z, m, 0.004, r=0.004)
        full, _ = gmwm_kf.run_gmwm_filter(z, m, 0.004, r=np.full(z.size, 0.004))  # per sample: never held
        np.testing.assert_allclose(held, full, atol=atol, rtol=0)


def test_error_variance_on_records_of_its_own_model_is_the_riccati_value():
    """Drawn from the state model itself (a random-walk rate plus GM, QN and WN), the rate's
    estimation error has the variance the filter's converged P says: the filter is optimal
    for its model. The rate is drawn as a random walk, then the noise by gmwm.simulate."""
    rng = np.random.default_rng(21)
    n, q_rate = 400_000, 1e-5
    terms = [("WN", "sigma2", 4e-3), ("QN", "q2", 2e-3), ("GM1", "sigma2", 1e-3), ("GM1", "tau_s", 0.5)]
    rate = 40 + np.cumsum(rng.normal(0, np.sqrt(q_rate), n))
    x = np.log([4e-3, 2e-3, 1e-3]).tolist()
    phi = np.exp(-1 / (FS * 0.5))
    x.insert(3, np.log(phi / (1 - phi)))
    z = rate + gmwm.simulate(("WN", "QN", "GM"), np.array(x), n, FS, rng)
    m = gmwm_kf.state_model(terms, FS, q_rate)
    est, _ = gmwm_kf.run_gmwm_filter(z, m, 4e-3, r=4e-3)
    # The converged P_00, from the plain filter run long enough to converge.
    P = np.diag(np.r_[4e-3, m["p0"][1:]])
    H = m["H"][None, :]
    for _ in range(5000):
        Pm = m["Phi"] @ P @ m["Phi"].T + m["Q"]
        K = Pm @ H.T / ((H @ Pm @ H.T)[0, 0] + 4e-3)
        P = Pm - K @ H @ Pm
    err = (est - rate)[1000:]
    assert np.var(err) == pytest.approx(P[0, 0], rel=0.05)
    # and far below what the raw record has about the rate
    assert np.var(err) < 0.2 * np.var(z - rate)


def test_filter_model_gmwm_takes_the_variance_model_on_the_white_noise():
    arima = {"arima": [1.0], "q": 2e-4, "paper": {"arima": [1.0], "q": 1e-3}}
    variance = {"var_coef_rps": [0.02, 0.0, 0.05], "floor_dps2": 1e-4}
    spec = {"terms": FULL[:4], "fs_hz": FS, "rate_q_dps2": "fitted_q", "rate_dps": 0.0}
    m = kalman.filter_model(arima, variance, "gmwm", "model_at_zero", spec)
    assert m["kind"] == "gmwm" and m["r_static"] == pytest.approx(4e-3)  # R(0) = the WN
    assert m["Q"][0, 0] == pytest.approx(2e-4) and not m["r_floored"]  # the fitted ARIMA's q
    np.testing.assert_allclose(m["var_coef_rps"], [4e-3, 0.0, 0.05])  # R(w) = WN + V(w) - V(0)
    # Fitted on a log at 40 deg/s, the WN holds V(40) - V(0) already: R(40) is the WN.
    at40 = kalman.filter_model(arima, variance | {"var_coef_rps": [0.02, 0.0, 0.005]}, "gmwm",
                               "model_at_zero", spec | {"rate_dps": 40.0})
    w40 = 40.0 * RPS_PER_DPS
    assert at40["r_static"] == pytest.approx(4e-3 - 0.005 * w40**2)
    assert float(np.polynomial.polynomial.polyval(w40, at40["var_coef_rps"])) == pytest.approx(4e-3)
    tiny = kalman.filter_model(arima, variance, "gmwm", "model_at_zero",
                               spec | {"terms": [("WN", "sigma2", 1e-6)]})
    assert tiny["r_floored"] and tiny["r_static"] == 1e-4
    assert kalman.filter_model(arima, variance, "gmwm", 0.01, spec | {"rate_q_dps2": 3e-5})["q"] == 3e-5
    with pytest.raises(ValueError, match="needs the GMWM terms"):
        kalman.filter_model(arima, variance, "gmwm")
    # The A-KF's R_k follows R(w_k) at the previous estimate, floored.
    z = np.full(3000, 100.0) + np.random.default_rng(0).normal(0, 0.07, 3000)
    kf, akf, r_akf = kalman.kf_and_akf(z, m)
    w = np.r_[z[0], akf[:-1]] * RPS_PER_DPS
    np.testing.assert_allclose(r_akf, np.maximum(4e-3 + 0.05 * w**2, 1e-4), rtol=1e-12)
    assert np.var(kf[500:]) < np.var(z[500:])


def test_gmwm_spec_reads_one_axis_and_checks_units():
    table = {"axis": np.array(["x", "z", "z"]), "process": np.array(["WN", "WN", "GM1"]),
             "parameter": np.array(["sigma2", "sigma2", "sigma2"]), "value": np.array([1.0, 2.0, 3.0]),
             "unit": np.array(["(deg/s)^2"] * 3)}
    spec = gmwm_kf.gmwm_spec(table, "z", FS, "fitted_q", 0.0)
    assert spec["terms"] == [("WN", "sigma2", 2.0), ("GM1", "sigma2", 3.0)]
    with pytest.raises(ValueError, match="no GMWM terms for axis 'y'"):
        gmwm_kf.gmwm_spec(table, "y", FS, "fitted_q", 0.0)
    with pytest.raises(ValueError, match=r"axis z WN sigma2: unit '\(rad/s\)\^2', not '\(deg/s\)\^2'"):
        gmwm_kf.gmwm_spec(table | {"unit": np.array(["(deg/s)^2", "(rad/s)^2", "(deg/s)^2"])}, "z", FS,
                          "fitted_q", 0.0)
