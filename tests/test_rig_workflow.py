"""One small measured-style rig end to end (never the data in shared/): a platform file with a
bad first row holding 8 plateaus cut into constant-rate segments, three changing-rate logs
with an encoder in rpm turning the other way, and a static long log from a gyro with
sample-and-hold at a third of the logging rate."""
import re

import numpy as np
import pandas as pd
import pytest
import yaml
from mdtable import has_cells
from scipy.signal import lfilter
from test_workflow import smk, workdir

from gyroakf.common.units import RPS_PER_DPS
from gyroakf.io import segments

# About 35 jobs: minutes on a loaded 2-core machine; the default suite covers the same wiring
# with test_workflow's tiny dataset and the unit tests in test_rig.py.
pytestmark = pytest.mark.slow

FS = 50.0
SCALE, BIAS, AR = 1.015, 0.4, 0.3
RATES = [-150.0, -100.0, -50.0, -20.0, 20.0, 50.0, 100.0, 150.0]
HOLD_S, RAMP_S, TRIM_S = 12.0, 2.0, 1.0
C0, C2 = 0.02, 0.01  # true innovation variance s^2(w) = C0 + C2 (w in rad/s)^2


def true_var_dps2(w_dps):
    """Output variance of the AR(1) noise with innovation variance s^2(w)."""
    return (C0 + C2 * (np.asarray(w_dps) * RPS_PER_DPS) ** 2) / (1 - AR**2)


def gyro(w, rng):
    e = rng.normal(0, 1, w.size) * np.sqrt(true_var_dps2(w) * (1 - AR**2))
    return BIAS + SCALE * w + lfilter([1.0], [1.0, -AR], e)


def write(path, t, y, enc_rpm):
    body = "\n".join(f"{a:.3f},{b:.5f},{c:.6f}" for a, b, c in zip(t, y, enc_rpm))
    # The platform writes a row of zeros before the header (skip_rows: 1).
    path.write_text("0,0,0\nt_s,gyro_dps,enc_rpm\n" + body + "\n")


def build(tmp_path):
    rng = np.random.default_rng(2024)
    data = tmp_path / "data"
    data.mkdir()
    parts, windows, t0 = [], [], 0.0
    for i, r in enumerate(RATES):
        if i:
            parts.append(np.linspace(RATES[i - 1], r, int(RAMP_S * FS), endpoint=False))
            t0 += RAMP_S
        windows.append((t0 + TRIM_S, t0 + HOLD_S - TRIM_S))
        parts.append(np.full(int(HOLD_S * FS), r))
        t0 += HOLD_S
    w = np.concatenate(parts)
    t = 100.0 + np.arange(w.size) / FS  # stamps that do not start at 0
    write(data / "steps.csv", t, gyro(w, rng), -w / 6)
    for k, peak in enumerate((60.0, -90.0, 150.0)):
        up = np.linspace(0, peak, int(5 * FS))
        w = np.r_[np.zeros(int(2 * FS)), up, np.full(int(4 * FS), peak), up[::-1], np.zeros(int(2 * FS))]
        write(data / f"ch{k}.csv", np.arange(w.size) / FS, gyro(w, rng), -w / 6)
    n = int(120 * FS)
    held = np.repeat(gyro(np.zeros(n // 3), rng), 3)
    write(data / "long.csv", np.arange(n) / FS, held, np.zeros(n))
    m = {"name": "rig", "sensor": "synthetic rig", "sample_rate_hz": FS, "gyro_unit": "dps",
         "data_dir": str(data), "min_samples": 50,
         # the held long log beside unheld ones: decimated it would be modelled at 16.7 Hz, the
         # others at 50, which the stages combining them refuse; kept, the report says so
         "reader": {"gyro_column": "gyro_dps", "time_column": "t_s", "skip_rows": 1, "decimate_hold": False},
         "constant_rate_logs": [
             {"rate_dps": r, "files": [{"file": "steps.csv", "t_start_s": a, "t_end_s": b}]}
             for r, (a, b) in zip(RATES, windows)],
         "changing_rate_logs": [{"file": f"ch{k}.csv", "reference_column": "enc_rpm",
                                 "reference_unit": "rpm", "reference_sign": -1} for k in range(3)],
         "long_logs": [{"rate_dps": 0, "file": "long.csv"}],
         "calibration": {"apply": True},
         "residual_variance": {"bin_width_dps": 50, "min_samples": 100},
         "experiments": {"constant_rate_dps": 50}}
    cfg = {"datasets": ["rig.yaml"], "variance_model": {"order": "auto"},
           "timeseries": {"max_ar_order": 3}, "filter": {"model_sources": ["fitted"]},
           "monte_carlo": {"replicates": 0}, "allan": {"bootstrap_replicas": 2},
           "experiments": {"changing_zoom_s": [2, 6], "sensitivity": {"points": 3}}}
    return data, m, cfg, windows


@pytest.fixture(scope="module")
def rig(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("rig")
    data, m, cfg, windows = build(tmp)
    d = workdir(tmp / "wf", {"rig": m}, cfg)
    smk(d, "results/rig/reproduction.md")
    return d / "results/rig", data, windows


def test_every_log_analysed(rig):
    r, _, _ = rig
    ch = pd.read_csv(r / "tables/changing_rate.csv")
    assert sorted(ch.log.unique()) == ["changing_0", "changing_1", "changing_2"]
    summary = pd.read_csv(r / "tables/changing_rate_summary.csv")
    assert (summary.logs == 3).all()
    assert set(pd.read_csv(r / "tables/long_term.csv").log) == {"long_0"}
    md = (r / "reproduction.md").read_text()
    assert "Analysed: 8 constant-rate logs, 3 changing-rate logs, 1 long log." in md


def test_calibration_recovers_scale_and_sign(rig):
    r, _, _ = rig
    cal = pd.read_csv(r / "tables/calibration.csv")
    assert list(cal.log) == ["changing_0", "changing_1", "changing_2"]
    assert (cal.sign == 1).all() and cal.applied.all()
    assert ((cal.scale - SCALE).abs() < 3 * cal.scale_se).all()
    assert ((cal.bias_dps - BIAS).abs() < 3 * cal.bias_se_dps).all()


def test_segments_cut_where_stated(rig):
    r, data, windows = rig
    t1 = pd.read_csv(r / "tables/table1_variance.csv")
    assert list(t1.rate_dps) == RATES
    assert (t1.n == [round((b - a) * FS) for a, b in windows]).all()
    q = pd.read_csv(r / "tables/data_quality.csv").set_index("log")
    n_file = len(data.joinpath("steps.csv").read_text().splitlines()) - 2
    assert (q.loc[q.kind == "constant", "dropped_by_window"] == n_file - t1.n.to_numpy()).all()
    # The same windows, found automatically from the encoder column (within the half window).
    f = pd.read_csv(data / "steps.csv", skiprows=1)
    found = segments.find_plateaus(f.t_s - f.t_s[0], -6 * f.enc_rpm, 5.0, 0.5)
    assert [round(p["rate_dps"]) for p in found] == RATES
    for p, (a, b) in zip(found, windows):
        assert a - TRIM_S <= p["t_start_s"] <= a and b <= p["t_end_s"] <= b + TRIM_S


def test_sample_and_hold_detected_and_reported(rig):
    r, _, _ = rig
    q = pd.read_csv(r / "tables/data_quality.csv").set_index("log")
    assert q.loc["long_0", "hold_samples"] == 3
    assert q.loc["long_0", "effective_rate_hz"] == pytest.approx(FS / 3, rel=1e-5)  # %.6g in the csv
    assert (q.drop("long_0").hold_samples == 1).all()
    md = (r / "reproduction.md").read_text()
    assert "Sample-and-hold in 1 log(s) (long_0)" in md and "lags 3, 6, 9" in md


def test_report_counts_and_rates(rig):
    r, _, _ = rig
    md = (r / "reproduction.md").read_text()
    for rate in RATES:
        assert has_cells(md, f"variance at {rate:g} deg/s")
    assert "by 8 noisy variances" in md and "this dataset has 8 rates." in md
    assert re.search(r"## Long term \(paper 2 h, here 2 min\)", md)
    vm = yaml.safe_load((r / "models/variance_model.json").read_text())
    assert vm["order_configured"] == "auto" and vm["order"] == vm["best_order_loo"]
    assert has_cells(md, "order of V(w)", "4", str(vm["order"]))


def test_binned_variance_against_truth(rig):
    r, _, _ = rig
    res = pd.read_csv(r / "tables/table1_residual.csv")
    assert res.source.iloc[0].startswith("calibrated and aligned residual of 3 changing-rate log(s)")
    for row in res.itertuples():
        # Each bin spans +-25 deg/s; its truth is the mean of V over the samples' rates,
        # bracketed here by V at the bin's edges; sampling error about 2 sqrt(2 / n) (AR(1)).
        lo, hi = sorted(true_var_dps2([abs(row.rate_dps) - 25 * (row.rate_dps != 0), abs(row.rate_dps) + 25]))
        tol = 4 * np.sqrt(2 * (1 + AR) / (1 - AR) / row.n)
        assert lo * (1 - tol) <= row.var_dps2 <= hi * (1 + tol), row
