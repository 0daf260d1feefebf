"""Own-rig tools on small synthetic rigs built here (never the measured data): calibration
against a reference in another unit and sign, sensor quirks, plateaus, V(w) from residuals,
the variance-model order chosen by the data."""
import numpy as np
import pytest
from mdtable import has_cells
from scipy.signal import lfilter

from gyroakf.common.units import RPS_PER_DPS
from gyroakf.io import calibration as C
from gyroakf.io import quality as Q
from gyroakf.io import segments as S
from gyroakf.noise import variance as V

FS = 100.0


def trapezoid(peak_dps, ramp_s=5.0, hold_s=4.0, rest_s=2.0, fs=FS):
    up = np.linspace(0, peak_dps, int(ramp_s * fs))
    return np.r_[np.zeros(int(rest_s * fs)), up, np.full(int(hold_s * fs), peak_dps), up[::-1],
                 np.zeros(int(rest_s * fs))]


def gyro_noise(n, rng, sd=0.3, ar=0.5):
    """Coloured (AR(1)) noise, as a MEMS gyro's: white-noise OLS errors would be too small."""
    return lfilter([1.0], [1.0, -ar], rng.normal(0, sd, n))


SCALE, BIAS = 1.015, 0.4


@pytest.fixture(scope="module")
def rpm_rig():
    """Three changing-rate logs; the encoder is logged in rpm with the opposite sign."""
    rng = np.random.default_rng(12)
    logs = []
    for peak in (60.0, -90.0, 150.0):
        w = trapezoid(peak)
        gyro = BIAS + SCALE * w + gyro_noise(w.size, rng)
        logs.append({"gyro_dps": gyro, "encoder_rpm": -w / 6.0, "true_dps": w})
    return logs


def test_reference_units():
    assert C.reference_to_dps(np.array([1.0]), "rpm")[0] == pytest.approx(6.0)
    assert C.reference_to_dps(np.array([1.0]), "rps", -1)[0] == pytest.approx(-1 / RPS_PER_DPS)
    assert C.reference_to_dps(np.array([2.0]), 0.5)[0] == pytest.approx(1.0)


def test_calibration_recovered_within_se_on_every_log(rpm_rig):
    for log in rpm_rig:
        ref = C.reference_to_dps(log["encoder_rpm"], "rpm", -1)
        np.testing.assert_allclose(ref, log["true_dps"])
        cal = C.fit_calibration(log["gyro_dps"], ref)
        assert cal["sign"] == 1
        assert abs(cal["scale"] - SCALE) < 3 * cal["scale_se"]
        assert abs(cal["bias_dps"] - BIAS) < 3 * cal["bias_se_dps"]
        assert C.calibration_warnings(cal, "x", 0.1) == []
        back = C.apply_calibration(log["gyro_dps"], cal)
        assert np.std(back - log["true_dps"]) < 0.6


def test_calibration_se_covers_truth_over_replicates():
    """The HAC standard error is honest for coloured noise: |error| < 2 SE in ~95 % of runs."""
    rng = np.random.default_rng(3)
    w = trapezoid(100.0)
    hits = 0
    for _ in range(60):
        cal = C.fit_calibration(BIAS + SCALE * w + gyro_noise(w.size, rng, ar=0.8), w)
        hits += abs(cal["scale"] - SCALE) < 2 * cal["scale_se"]
    assert hits >= 50


def test_undeclared_rpm_and_sign_are_flagged(rpm_rig):
    log = rpm_rig[0]
    cal = C.fit_calibration(log["gyro_dps"], log["encoder_rpm"])  # taken as deg/s
    assert cal["sign"] == -1
    assert cal["scale"] == pytest.approx(6 * SCALE, rel=0.01)
    msgs = C.calibration_warnings(cal, "enc.csv", 0.1)
    assert any("opposite" in m for m in msgs)
    assert any("looks like rpm (declared deg/s)" in m for m in msgs)


def test_constant_reference_cannot_calibrate():
    with pytest.raises(ValueError, match="constant"):
        C.fit_calibration(np.ones(10), np.zeros(10))


def test_sample_and_hold_and_quantisation_detected():
    """A gyro updating every 3rd logged sample, quantised at 0.01 rad/s (the issue's rig)."""
    rng = np.random.default_rng(5)
    n = 3000
    sensor = 40.0 + rng.normal(0, 1.5, n // 3)
    step_dps = 0.01 / RPS_PER_DPS
    held = np.repeat(np.round(sensor / step_dps) * step_dps, 3)
    row = Q.quality_row(np.arange(n) / FS, held, FS)
    assert row["hold_samples"] == 3
    assert row["effective_rate_hz"] == pytest.approx(FS / 3)
    assert row["quantisation_step_dps"] == pytest.approx(step_dps, rel=1e-6)
    msgs = Q.quality_warnings(row, "g.csv")
    assert any("every 3 logged samples" in m and "multiples of 3" in m for m in msgs)


def test_no_quirk_no_warning():
    rng = np.random.default_rng(6)
    y = rng.normal(0, 1, 5000)
    row = Q.quality_row(np.arange(y.size) / FS, y, FS)
    assert row["hold_samples"] == 1 and np.isnan(row["quantisation_step_dps"])
    assert Q.quality_warnings(row, "g.csv") == []


def test_coarse_quantisation_without_hold_is_not_a_hold():
    """Coarse steps repeat values too, but the changes fall anywhere, not on a grid."""
    rng = np.random.default_rng(7)
    y = np.round(rng.normal(0, 0.4, 6000))
    assert Q.hold_period(y) == 1
    assert Q.quantisation_step(y) == pytest.approx(1.0)


def test_time_gaps():
    t = np.r_[np.arange(100), np.arange(105, 200)] / FS
    assert Q.time_gaps(t, FS) == (1, 5)  # samples 100..104


def test_window_mask():
    t = np.arange(10) / 2.0
    assert S.window_mask(t, 1.0, 3.0).sum() == 4
    assert S.window_mask(t).all()


def test_plateaus_cut_where_the_table_holds():
    """One log holding several plateaus with ramps between them."""
    levels = [0.0, 20.0, -50.0, 100.0]
    hold_s, ramp_s = 8.0, 2.0
    parts, starts, t0 = [], [], 0.0
    for i, r in enumerate(levels):
        if i:
            parts.append(np.linspace(levels[i - 1], r, int(ramp_s * FS), endpoint=False))
            t0 += ramp_s
        starts.append(t0)
        parts.append(np.full(int(hold_s * FS), r))
        t0 += hold_s
    ref = np.concatenate(parts) + np.random.default_rng(8).normal(0, 0.02, sum(map(len, parts)))
    t = np.arange(ref.size) / FS
    found = S.find_plateaus(t, ref, min_duration_s=3.0, tolerance_dps=0.2, window_s=1.0)
    assert [round(p["rate_dps"]) for p in found] == levels
    for p, s in zip(found, starts):
        # Inside the hold, trimmed by at most the half window at each end.
        assert s <= p["t_start_s"] <= s + 0.6
        assert s + hold_s - 0.6 <= p["t_end_s"] <= s + hold_s + 1e-9


def test_binned_residual_variance_matches_simulated_truth():
    """V(w) = c0 + c2 w^2 simulated on a ramp; the binned residual variance recovers it."""
    rng = np.random.default_rng(9)
    w = np.tile(np.r_[np.linspace(-150, 150, 30000), np.linspace(150, -150, 30000)], 2)
    truth = V.evaluate(np.array([0.03, 0.0, 0.02]), w)
    resid = rng.normal(0, np.sqrt(truth))
    rows = V.binned_residual_variance(resid, w, bin_width_dps=25.0, min_samples=100)
    assert [r["rate_dps"] for r in rows] == list(np.arange(-150, 151, 25.0))
    for r in rows:
        sel = np.abs(w - r["rate_dps"]) < 12.5
        expected = truth[sel].mean()
        assert abs(r["var_dps2"] / expected - 1) < 4 * np.sqrt(2 / r["n"])


def test_binned_variance_drops_thin_bins():
    rows = V.binned_residual_variance(np.ones(150), np.r_[np.zeros(120), np.full(30, 50.0)], 10.0, 100)
    assert [r["rate_dps"] for r in rows] == [0.0]


def test_order_auto_picks_the_true_form():
    """8 rates of a quadratic V(w), each variance with the sampling noise of 5000 samples
    (relative sd sqrt(2/n)): over 40 rigs leave-one-out chooses order 2 most often, and the
    paper's order 4 far less often."""
    rates = np.array([-200, -100, -50, -25, 25, 50, 100, 200], float)
    truth = V.evaluate(np.array([0.02, 0.0, 0.01]), rates)
    chosen = []
    for seed in range(40):
        rng = np.random.default_rng(seed)
        var = truth * rng.chisquare(4999, rates.size) / 4999
        chosen.append(V.choose_order(V.order_selection(rates, var, 5)))
    counts = np.bincount(chosen, minlength=6)
    assert counts.argmax() == 2
    assert counts[4] < counts[2] / 2


def test_order_auto_one_rate_is_a_constant():
    rows = V.order_selection(np.array([0.0, 0.0]), np.array([0.1, 0.12]), 4)
    assert V.choose_order(rows) == 0


# ---------------------------------------------------------------- reading and selecting
READER = {"delimiter": ",", "header": True, "gyro_column": "gyro_dps", "time_column": "t_s",
          "skip_rows": 1}


def platform_file(path, n=300, bad_cell_at=None):
    """The issue's platform layout: a row of zeros before the header and the real stamps."""
    rows = [f"{1000 + k / FS:.2f},{40 + 0.01 * (k % 7):.3f},{-40 / 6:.4f}" for k in range(n)]
    if bad_cell_at is not None:
        rows[bad_cell_at] = rows[bad_cell_at].split(",")[0] + ",oops,0"
    path.write_text("0,0,0\nt_s,gyro_dps,enc_rpm\n" + "\n".join(rows) + "\n")
    return path


def test_skip_rows_reads_a_file_with_a_bad_first_row(tmp_path):
    from gyroakf.common.errors import DataError
    from gyroakf.io.readers import read_log
    f = platform_file(tmp_path / "p.csv")
    log = read_log(f, READER, FS, "dps", 100, {"column": "enc_rpm"})
    assert log["rate_dps"].size == 300 and log["t_s"][0] == 0.0
    assert C.reference_to_dps(log["ref_dps"], "rpm", -1)[0] == pytest.approx(40.0, abs=1e-3)
    with pytest.raises(DataError, match="no gyro column 'gyro_dps'"):
        read_log(f, {**READER, "skip_rows": 0}, FS, "dps", 100)
    # Line numbers still count from the top of the file.
    g = platform_file(tmp_path / "q.csv", bad_cell_at=10)
    with pytest.raises(DataError, match=r"q.csv: line 13: non-numeric value 'oops'"):
        read_log(g, READER, FS, "dps", 100)


def test_segments_of_one_file_are_separate_logs():
    from gyroakf.common.errors import DataError
    from gyroakf.io.manifest import check_manifest, log_table
    m = {"reader": {"gyro_column": "g"}, "constant_rate_logs": [
        {"rate_dps": 20, "files": [{"file": "steps.csv", "t_start_s": 11, "t_end_s": 19}]},
        {"rate_dps": -50, "files": [{"file": "steps.csv", "t_start_s": 21, "t_end_s": 29}, "x.csv"]}],
        "changing_rate_logs": [{"file": "c.csv", "reference_column": "r", "t_end_s": 30}]}
    check_manifest(m, "m.yaml")
    logs = {x["id"]: x for x in log_table(m)}
    assert logs["const_p20_0"] == {"id": "const_p20_0", "kind": "constant", "file": "steps.csv",
                                   "rate_dps": 20.0, "t_start_s": 11, "t_end_s": 19}
    assert logs["const_m50_0"]["t_start_s"] == 21 and logs["const_m50_1"]["t_start_s"] is None
    assert logs["changing_0"]["t_end_s"] == 30
    m["constant_rate_logs"][0]["files"][0]["t_end_s"] = 5
    with pytest.raises(DataError, match="m.yaml: steps.csv: t_end_s = 5 is not after t_start_s = 11"):
        check_manifest(m, "m.yaml")


# ---------------------------------------------------------------- report text from the data
def test_data_section_states_the_quirks_and_the_calibration():
    from gyroakf.report import sections
    q = Q.quality_row(np.arange(3000) / FS, np.repeat(np.random.default_rng(1).normal(0, 1, 1000), 3), FS)
    quality = [{"log": "long_0", "kind": "long", **q, "spikes": 3, "spikes_removed": 2,
                "dropped_by_window": 100}]
    cal = [{"log": "changing_0", "bias_dps": 0.4, "bias_se_dps": 0.01, "scale": 6.09, "scale_se": 0.002,
            "sign": -1, "delay_ms": 12.3, "delay_se_ms": 0.4, "hold_delay_ms": 0.0, "applied": False}]
    text = "\n".join(sections.data_section(quality, cal, [], 0.1))
    assert "no reference-rate bin holds enough samples" in text
    assert "from the residual" not in "\n".join(sections.data_section(quality, cal, None, 0.1))
    assert has_cells(text, "long_0", "long", "3000", "30 s", "100", "33.33", "continuous", "3", "2", "0",
                     "100")
    assert "Sample-and-hold in 1 log(s) (long_0): the sensor updates every 3 logged samples" in text
    assert "lags 3, 6, 9" in text
    assert has_cells(text, "changing_0", "0.4 +- 0.01", "6.09 +- 0.002", "-1", "12.3 +- 0.4", "no")
    assert "The gyro lags the reference by 12.3 +- 0.4 ms (one run)." in text
    assert "Check the reference unit and sign of changing_0" in text


def test_one_rate_dataset_report():
    """A one-rate dataset (a single 0 deg/s): Table 1 shows it, the order is a constant."""
    from gyroakf.common import paper as P
    from gyroakf.report import reproduction as rep
    paper = P.numbers()
    r = {"table1": {0.0: 0.03}, "variance": {"var_coef_rps": [0.03], "v0": 0.03, "v40": 0.03,
                                             "order": 0, "order_reason": "x"}}
    rows = [x for x in rep.comparison(paper, r) if x["section"] == "Table 1"]
    zero = next(x for x in rows if x["quantity"] == "variance at 0 deg/s")
    assert zero["ours"] == 0.03 and zero["paper"] == "(not in the paper)"
    assert sum(x["ours"] is not None for x in rows) == 1
    assert V.resolve_order(np.array([0.0]), np.array([0.03]), 4, 6)["order"] == 0
    assert V.resolve_order(np.array([0.0]), np.array([0.03]), "auto", 6)["order"] == 0


def test_white_noise_level_from_first_differences():
    rng = np.random.default_rng(11)
    sigma = 0.2
    y = rng.normal(0, sigma, 50_000) + np.linspace(0, 150, 50_000)  # a ramp barely moves diff y
    y[::1000] += 50.0  # nor do spikes move the MAD
    assert Q.white_noise_sd(y) == pytest.approx(sigma, rel=0.03)
    assert Q.robust_sd(rng.normal(3.0, 2.0, 50_000)) == pytest.approx(2.0, rel=0.03)
    held = np.r_[np.zeros(60), np.ones(40)]  # one step: the MAD of the differences is 0
    assert Q.white_noise_sd(held) == pytest.approx(np.std(np.diff(held)) / np.sqrt(2))
