"""The robust wavelet variance (Huber-type M-estimate per scale) and the robust GMWM: the
tuning constant gives the stated efficiency, clean logs give the classical WV within its
intervals, and 50-sample outlier bursts move the classical white noise but not the robust one."""
import numpy as np
import pytest

from gyroakf.experiments import characterize
from gyroakf.noise import robust_wv, wavelet

FS, N, SIGMA2 = 100.0, 360_000, 0.12**2  # 1 h at 100 Hz


def _bursts(y, rng, count=20, length=50, sd=1.0):
    out = y.copy()
    for s in rng.choice(y.size - length, count, replace=False):
        out[s:s + length] += sd * rng.standard_normal(length)
    return out


def test_tuning_constant_gives_the_efficiency():
    for eff in (0.3, 0.6, 0.9):
        assert robust_wv.efficiency_of(robust_wv.tuning_constant(eff)) == pytest.approx(eff, abs=1e-9)
    assert robust_wv.efficiency_of(30.0) == pytest.approx(1.0, abs=1e-9)  # c -> inf: the classical WV
    with pytest.raises(ValueError, match="efficiency"):
        robust_wv.tuning_constant(1.0)


def test_robust_wv_of_clean_white_noise_is_the_classical_within_intervals():
    y = np.sqrt(SIGMA2) * np.random.default_rng(0).standard_normal(2**17)
    r, c = robust_wv.robust_haar_wv(y, 12), wavelet.haar_wv(y, 12)
    assert np.all((r["lo"] <= c["wv"]) & (c["wv"] <= r["hi"]))
    assert np.all(r["hi"] - r["lo"] > c["hi"] - c["lo"])  # fewer effective degrees of freedom
    np.testing.assert_allclose(r["wv"][:4], SIGMA2 / r["tau"][:4], rtol=0.02)


def test_robust_gmwm_white_noise_survives_outlier_bursts():
    rng = np.random.default_rng(3)
    y = np.sqrt(SIGMA2) * rng.standard_normal(N)
    dirty = _bursts(y, rng)
    cfg = {"model": "WN", "bootstrap_replicas": 10}
    clean = characterize.series_gmwm(y, FS, cfg)
    clean_rows = characterize.robust_comparison(y, FS, clean, cfg)[0]
    assert clean_rows["within"]  # clean: the two fits agree within the interval
    # the header an axis-less table writes is the one rows give
    table = characterize.robust_table({"z": clean | {"comparison": [clean_rows]}})
    assert list(table.columns) == characterize.ROBUST_TABLE_COLUMNS
    g = characterize.series_gmwm(dirty, FS, cfg)
    g["comparison"] = characterize.robust_comparison(dirty, FS, g, cfg)
    row = g["comparison"][0]
    assert abs(row["other"] / clean["terms"][0]["value"] - 1) < 0.05  # robust within 5 % of clean
    assert abs(row["value"] / clean["terms"][0]["value"] - 1) > 0.05  # classical is not
    assert any("outlier bursts" in n for n in characterize.gmwm_notes(g))
    rob = characterize.series_gmwm(dirty, FS, {**cfg, "robust": True})
    assert abs(rob["terms"][0]["value"] / clean["terms"][0]["value"] - 1) < 0.05


def test_each_scale_solves_its_estimating_equation():
    """mean min((W_t / s)^2, c^2) = b_c at every scale, W_t the Haar coefficients computed here
    from the angle (Newton's solve in the module, to 1e-9), on a record with outlier bursts."""
    rng = np.random.default_rng(4)
    y = _bursts(np.sqrt(SIGMA2) * rng.standard_normal(2**16), rng)
    r = robust_wv.robust_haar_wv(y, 10, efficiency=0.6)
    b = robust_wv._moments(r["c"])[0]
    x = np.concatenate([[0.0], np.cumsum(y - y.mean())])
    for tau, s2 in zip(r["tau"], r["wv"]):
        m = int(tau) // 2
        w = (x[2 * m:] - 2 * x[m:-m] + x[:-2 * m]) / (2 * m)
        assert np.mean(np.minimum(w**2 / s2, r["c"] ** 2)) == pytest.approx(b, rel=1e-8)


def test_a_held_record_has_no_robust_wv_and_the_imu_stage_says_so():
    """Each value held for 4 samples: three quarters of the shortest scale's coefficients are
    exactly 0, more than the 57 % the estimate tolerates at efficiency 0.6, so h(u) = b has no
    root (the solve used to step up and down for 100 steps and return where it stopped). Held
    for 2 (half of them 0) it is defined. The IMU stage keeps the classical fit and says why
    it has no robust one beside it."""
    rng = np.random.default_rng(5)
    y = np.sqrt(SIGMA2) * rng.standard_normal(2**14)
    assert np.isfinite(robust_wv.robust_haar_wv(np.repeat(y[::2], 2), 8)["wv"]).all()
    held = np.repeat(y[::4], 4)
    with pytest.raises(robust_wv.UndefinedScale, match=r"scale of 2 samples: 7\d% of its Haar coefficients"):
        robust_wv.robust_haar_wv(held, 8)
    out = characterize.imu_noise({"x": held}, {}, FS, gmwm_cfg={"model": "WN", "bootstrap_replicas": 2})
    g = out["gyro_gmwm"]["x"]
    assert g["comparison"] == [] and g["terms"][0]["value"] > 0
    empty = characterize.robust_table({"x": g})
    assert empty.empty and list(empty.columns) == characterize.ROBUST_TABLE_COLUMNS
    assert any(n.startswith("no robust WV's fit beside this one: the robust WV has no solution")
               for n in characterize.gmwm_notes(g))
