"""KF throughput: the compiled structured core against filterpy and statsmodels, and the
GMWM state model's core (model source 'gmwm') against statsmodels.

720,000 samples (2 h at 100 Hz), time-varying R, the paper's ARIMA(3,1,0) model; then a
GMWM model of six states (rate, drift, two GMs, QN). The filters start from the same state,
are checked to agree, and are timed in one run.
Run: python benchmarks/kf_bench.py [n_samples]
"""
import sys
import time

import numpy as np
from filterpy.kalman import KalmanFilter as FilterpyKF
from statsmodels.tsa.statespace.kalman_filter import KalmanFilter as StatsmodelsKF

from gyroakf.common import paper
from gyroakf.filters import gmwm_kf, kalman, steps
from gyroakf.noise import timeseries as ts

GMWM = [("WN", "sigma2", 4e-3), ("QN", "q2", 2e-3), ("GM1", "sigma2", 1e-3), ("GM1", "tau_s", 0.5),
        ("GM2", "sigma2", 3e-4), ("GM2", "tau_s", 20.0), ("DR", "omega", 1e-6)]


def best_of(fn, repeat):
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def main(n=720_000):
    rng = np.random.default_rng(0)
    coeffs = ts.expand_arima(paper.AR, 1)
    phi, m, q, p0 = ts.companion(coeffs), coeffs.size, 0.0019, 0.0267
    z = 40.0 + rng.normal(0, 0.16, n)
    r = 0.0267 + 0.02 * rng.random(n)  # time-varying R
    x0, P0 = steps.initial_state(z[0], m, p0)

    kalman.run_filter(z[:100], coeffs, q, p0, r=r[:100])  # compile / load the cache
    # The R_k used is the given r: not asked for (a copy per run), as filterpy's loop keeps none.
    t_core, (est_core, _) = best_of(lambda: kalman.run_filter(z, coeffs, q, p0, r=r, store_r=False), 5)

    def filterpy_run():
        f = FilterpyKF(dim_x=m, dim_z=1)
        f.x, f.P, f.F = x0.copy(), P0.copy(), phi
        f.H = np.eye(1, m)
        f.Q = np.zeros((m, m))
        f.Q[0, 0] = q
        out = np.empty(n)
        for k in range(n):
            f.predict()
            f.update(z[k], R=r[k])
            out[k] = f.x[0]
        return out

    t_fp, est_fp = best_of(filterpy_run, 1)

    Q = np.zeros((m, m))
    Q[0, 0] = q
    t_sm, est_sm = best_of(lambda: statsmodels_filter(z, phi, Q, np.eye(1, m)[0], x0, P0, r), 3)

    for name, est in (("filterpy", est_fp), ("statsmodels", est_sm)):
        err = np.abs(est - est_core).max()
        if err > 1e-8:
            raise SystemExit(f"{name} disagrees with the compiled core by {err:.3g} deg/s")
    rate = {k: n / t for k, t in (("core", t_core), ("fp", t_fp), ("sm", t_sm))}
    print(f"{n:,} samples, ARIMA(3,1,0), time-varying R; max |difference| "
          f"{max(np.abs(est_fp - est_core).max(), np.abs(est_sm - est_core).max()):.2e} deg/s")
    print(f"compiled core: {rate['core'] / 1e6:.1f} M samples/s, "
          f"{rate['core'] / rate['fp']:.0f}x filterpy, {rate['core'] / rate['sm']:.0f}x statsmodels")
    print(f"filterpy KalmanFilter: {rate['fp'] / 1e3:.1f} k samples/s")
    print(f"statsmodels KalmanFilter: {rate['sm'] / 1e6:.2f} M samples/s")

    g = gmwm_kf.state_model(GMWM, 100.0, 1e-4)
    gx0, gP0 = np.r_[z[0], np.zeros(g["H"].size - 1)], np.diag(np.r_[p0, g["p0"][1:]])
    gmwm_kf.run_gmwm_filter(z[:100], g, p0, r=r[:100])  # compile / load the cache
    t_g, (est_g, _) = best_of(lambda: gmwm_kf.run_gmwm_filter(z, g, p0, r=r), 5)
    t_gsm, est_gsm = best_of(lambda: statsmodels_filter(z, g["Phi"], g["Q"], g["H"], gx0, gP0, r), 3)
    err = np.abs(est_gsm - est_g).max()
    if err > 1e-8:
        raise SystemExit(f"statsmodels disagrees with the GMWM core by {err:.3g} deg/s")
    print(f"GMWM state model ({', '.join(g['states'])}), time-varying R; max |difference| {err:.2e} deg/s")
    print(f"GMWM core: {n / t_g / 1e6:.1f} M samples/s, {t_gsm / t_g:.0f}x statsmodels "
          f"({n / t_gsm / 1e6:.2f} M samples/s)")


def statsmodels_filter(z, phi, Q, H, x0, P0, r):
    """statsmodels' filter of z for state model (phi, Q, H), R_k = r, from X_{-1}, P_{-1}:
    the filtered first state."""
    m, n = phi.shape[0], z.size
    f = StatsmodelsKF(k_endog=1, k_states=m)
    f.bind(z)
    f["design"], f["transition"], f["selection"], f["state_cov"] = H[None, :], phi, np.eye(m), Q
    f["obs_cov"] = r.reshape(1, 1, n)
    # statsmodels starts from the predicted state at t = 0: Phi X_{-1}, Phi P Phi' + Q.
    f.initialize_known(phi @ x0, phi @ P0 @ phi.T + Q)
    return f.filter().filtered_state[0]


if __name__ == "__main__":
    main(int(sys.argv[1]) if len(sys.argv) > 1 else 720_000)
