"""The experiments' stage functions (gyroakf.experiments.paper_runs) on cases with known answers."""
import numpy as np
import pytest

from gyroakf.common.units import DPH_PER_DPS
from gyroakf.experiments import characterize, metrics, paper_runs
from gyroakf.filters import kalman

FS = 100.0


def random_walk_kf_ratio(q, r):
    """Steady-state KF/raw variance of the random-walk state model (ARIMA(0,1,0)) on white
    noise of variance r: P- = (q + sqrt(q^2 + 4 q r)) / 2, K = P- / (P- + r); the filter is
    then y_k = y_{k-1} + K (z_k - y_{k-1}), whose output variance is K / (2 - K) r."""
    p = (q + np.sqrt(q * q + 4 * q * r)) / 2
    k = p / (p + r)
    return k / (2 - k)


def test_constant_rate_gives_the_analytic_kf_ratio_on_white_noise():
    rng = np.random.default_rng(5)
    q, r = 0.002, 0.03
    z = 40.0 + rng.normal(0, np.sqrt(r), 200_000)
    # V(w) a constant: the A-KF is the KF
    kf, akf, r_akf = kalman.kf_and_akf(z, kalman.model_dict([1.0], q, [r], 1e-4, r))
    run = {"log": "c40", "model_source": "fitted", "rate_dps": 40.0, "raw": z, "kf": kf, "akf": akf,
           "r_static": r, "r_akf": r_akf, "rate_source": "estimate"}
    rows = paper_runs.constant_rate(run, FS, burn_in_s=10.0, movmean_window_s=10.0)
    assert [x["metric"] for x in rows] == ["var", "var_detrended", "var_movmean"]
    var = rows[0]
    assert var["n"] == z.size - 1000 and var["burn_in_s"] == 10.0 and var["log"] == "c40"
    assert var["kf_over_raw"] == pytest.approx(random_walk_kf_ratio(q, r), rel=0.02)
    # (the KF holds its steady-state gain, the A-KF runs the full recursion: equal to roundoff)
    assert var["akf_over_kf"] == pytest.approx(1.0, abs=1e-12) and var["r_akf_mean"] == pytest.approx(r)
    assert var["raw"] == pytest.approx(r, rel=0.02)


def test_constant_rate_drops_the_burn_in_and_scales_exactly():
    rng = np.random.default_rng(6)
    raw = rng.normal(0, 1, 5000) + np.linspace(0, 3, 5000)
    raw[:100] = 1e6  # the transient: must not reach any number
    run = {"log": "a", "model_source": "paper", "rate_dps": 0.0, "raw": raw, "kf": 0.5 * raw,
           "akf": 0.25 * raw, "r_static": 1.0, "r_akf": np.ones(5000), "rate_source": "estimate"}
    for row in paper_runs.constant_rate(run, FS, 1.0, 2.0):  # every definition is linear in y
        assert row["kf_over_raw"] == pytest.approx(0.25, rel=1e-12)
        assert row["akf_over_raw"] == pytest.approx(0.0625, rel=1e-12)
        assert row["akf_over_kf"] == pytest.approx(0.25, rel=1e-12)
        assert row["raw"] < 10


def test_changing_rate_separates_lag_bias_and_noise():
    t = np.arange(0, 60, 1 / FS)
    ref = np.interp(t, [0, 20, 25, 45, 60], [3, 150, 150, 0, 0])
    noise = np.random.default_rng(7).normal(0, 0.1, t.size)
    run = {"log": "ch", "model_source": "fitted", "ref": ref, "raw": ref + noise,
           "kf": metrics.shift(ref, 5.0), "akf": ref + 0.5}
    rows = {x["series"]: x for x in paper_runs.changing_rate(run, FS, 1.0, max_lag_s=0.3)}
    assert rows["raw"]["err_var"] == pytest.approx(0.01, rel=0.1) and rows["raw"]["err_var_over_raw"] == 1
    assert rows["kf"]["lag_samples"] == pytest.approx(5.0, abs=0.05)
    assert rows["kf"]["lag_ms"] == pytest.approx(50.0, abs=0.5)
    assert rows["kf"]["noise_var"] < 0.01 * rows["raw"]["noise_var"]  # a pure delay: all lag
    assert rows["akf"]["bias"] == pytest.approx(0.5) and rows["akf"]["err_var_over_raw"] < 1e-20
    assert {x["status"] for x in rows.values()} == {"ok"}
    # a delay beyond the 30-sample search window, on a noisier gyro (not 100x the raw error)
    slow = dict(run, raw=ref + 10 * noise, kf=metrics.shift(ref, 40.0))
    kf = next(x for x in paper_runs.changing_rate(slow, FS, 1.0, 0.3) if x["series"] == "kf")
    assert kf["status"] == "lag at search limit"


def test_summary_over_logs():
    rows = [{"model_source": "fitted", "metric": "var", "kf_over_raw": v, "akf_over_raw": v / 2,
             "akf_over_kf": 0.5} for v in (0.2, 0.4)]
    s = {x["ratio"]: x for x in paper_runs.summary(rows)}
    assert s["kf_over_raw"] == {"model_source": "fitted", "metric": "var", "ratio": "kf_over_raw",
                                "logs": 2, "mean": pytest.approx(0.3), "min": 0.2, "max": 0.4}
    changing = [{"model_source": "fitted", "series": s, "err_var_over_raw": v, "lag_ms": 10.0}
                for s, v in (("raw", 1.0), ("kf", 0.5), ("akf", 0.25))]
    assert [x["series"] for x in paper_runs.summary(changing)] == ["kf", "kf", "akf", "akf"]


def test_adev_ratios_over_each_range():
    tau = np.array([0.01, 0.1, 1.0, 10.0, 100.0])
    rows = paper_runs.adev_ratios(tau, np.ones(5), np.array([0.5, 0.5, 0.5, 2.0, 2.0]),
                                   [[0.01, 1.0], [10.0, 1000.0], [2000.0, 3000.0]])
    assert rows[0] == {"tau_lo_s": 0.01, "tau_hi_s": 1.0, "covered_lo_s": 0.01, "covered_hi_s": 1.0,
                       "akf_over_kf_adev": 0.5}
    assert rows[1]["akf_over_kf_adev"] == 2.0 and rows[1]["covered_hi_s"] == 100.0
    assert np.isnan(rows[2]["akf_over_kf_adev"])


def test_allan_analysis_of_white_noise():
    """White rate noise of sd sigma per sample: ADEV(tau) = sigma / sqrt(fs tau), so
    N = 60 sigma / sqrt(fs) deg/sqrt(h); an A-KF output half the KF's has ratio 1/2."""
    sigma = 0.05
    y = np.random.default_rng(8).normal(0, sigma, 100_000)
    kf = np.random.default_rng(9).normal(0, sigma, y.size)
    cfg = characterize.ALLAN_DEFAULTS | {"bootstrap_replicas": 20}
    a = paper_runs.allan_analysis({"raw": y, "fitted_kf": kf, "fitted_akf": 0.5 * kf}, FS, cfg)
    assert list(a["series"]) == ["raw", "fitted_kf", "fitted_akf"]
    n = a["series"]["raw"]["fit"]["N"]["value"]
    assert n == pytest.approx(60 * sigma / np.sqrt(FS), rel=0.05)
    first = a["ratios"][0]
    assert first["model_source"] == "fitted" and first["akf_over_kf_adev"] == pytest.approx(0.5, rel=1e-12)
    assert first["covered_lo_s"] == pytest.approx(0.01) and first["covered_hi_s"] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="Allan taus"):
        paper_runs.allan_analysis({"raw": y[:20]}, FS, cfg)
    # A result given for a series is used as it is, the others computed as before; one of
    # other samples (here the KF's) is refused.
    given = paper_runs.allan_analysis({"raw": y, "fitted_kf": kf, "fitted_akf": 0.5 * kf}, FS, cfg,
                                       {"raw": a["series"]["raw"]})
    assert given["series"]["raw"] is a["series"]["raw"]
    np.testing.assert_equal(given["ratios"], a["ratios"])
    for other in (a["series"]["fitted_kf"], a["series"]["raw"] | {"n": y.size - 1}):
        with pytest.raises(ValueError, match="raw result given is not of these 100000 samples"):
            paper_runs.allan_analysis({"raw": y, "fitted_kf": kf, "fitted_akf": 0.5 * kf}, FS, cfg,
                                       {"raw": other})


def test_allan_tables_carry_log_and_series():
    y = np.random.default_rng(10).normal(0, 0.05, 20_000)
    r = characterize.series_noise(y, FS, {"bootstrap_replicas": 5})
    results = {("long_a", "raw"): r, ("long_b", "raw"): r}
    adev = characterize.adev_table(results, by=("log", "series"))
    assert list(adev.columns[:3]) == ["log", "series", "tau_s"]
    assert (adev.log == "long_b").sum() == len(r["tau_s"])
    np.testing.assert_allclose(adev.adev_dph[:len(r["tau_s"])], r["adev_dps"] * DPH_PER_DPS)
    terms = characterize.terms_table(results, by=("log", "series"))
    assert list(terms.columns[:4]) == ["log", "series", "method", "term"]
    plain = characterize.terms_table({"z": r}).drop(columns="axis")
    one = terms[terms.log == "long_a"].drop(columns=["log", "series"]).reset_index(drop=True)
    assert one.equals(plain)
