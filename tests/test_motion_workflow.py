"""The workflow on rigs without a rate table, and on every mix of present and absent
experiments: the synthetic motion rig of motion_rig.py (three changing-rate logs, no
constant-rate log), and a matrix of manifests. Slow (make test-slow): the default suite runs
the motion stages end to end on test_workflow's tiny dataset, and test_motion.py checks the
delay, scale, sign and binned V(w) of the same rig at unit level."""
import numpy as np
import pandas as pd
import pytest
import yaml
from motion_rig import BIAS, DELAY_S, FS, SCALE, motion_log, profiles, true_var_dps2, write_log
from test_workflow import smk, workdir

CFG = {"timeseries": {"max_ar_order": 3}, "filter": {"model_sources": ["fitted"]},
       "monte_carlo": {"replicates": 0}, "allan": {"bootstrap_replicas": 2},
       "experiments": {"changing_zoom_s": [2, 6], "sensitivity": {"points": 3}}}
READER = {"gyro_column": "gyro_dps", "time_column": "t_s", "skip_rows": 1}
pytestmark = pytest.mark.slow


def write_rig(data, rng, duration_s=40.0):
    """Three motion logs (changing_*.csv) and the truth of their gyro rates; one static log
    and two constant-rate logs (const_*.csv) from the same gyro with its encoder still."""
    data.mkdir(parents=True, exist_ok=True)
    truth = []
    for k, prof in enumerate(profiles()):
        t, g, enc, w = motion_log(prof, rng, duration_s)
        write_log(data / f"changing_{k}.csv", t, g, enc)
        truth.append(w)
    for name, rate, dur in (("static", 0.0, 120.0), ("const_m60", -60.0, 20.0), ("const_p30", 30.0, 20.0)):
        t, g, enc, _ = motion_log(lambda t, r=rate: np.full(t.size, r), rng, dur)
        write_log(data / f"{name}.csv", t, g, enc)
    return truth


def manifest(data, constant=False, changing=False, long=False):
    m = {"name": "motion", "sensor": "synthetic motion rig", "sample_rate_hz": FS, "gyro_unit": "dps",
         "data_dir": str(data), "min_samples": 50, "reader": READER,
         "calibration": {"apply": True}, "residual_variance": {"bin_width_dps": 25, "min_samples": 200}}
    if constant:
        m["constant_rate_logs"] = [{"rate_dps": r, "files": [f]} for r, f in
                                   ((-60, "const_m60.csv"), (0, "static.csv"), (30, "const_p30.csv"))]
    if changing:
        m["changing_rate_logs"] = [{"file": f"changing_{k}.csv", "reference_column": "enc_rpm",
                                    "reference_unit": "rpm", "reference_sign": -1} for k in range(3)]
    if long:
        m["long_logs"] = [{"rate_dps": 0, "file": "static.csv"}]
    return m


def run(tmp, m):
    d = workdir(tmp, {"motion": m}, {"datasets": ["motion.yaml"], **CFG})
    smk(d)
    return d / "results/motion"


@pytest.fixture(scope="module")
def motion(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("motion")
    truth = write_rig(tmp / "data", np.random.default_rng(2026))
    return run(tmp / "wf", manifest(tmp / "data", changing=True)), truth


def test_calibration_recovers_delay_scale_sign_bias(motion):
    r, _ = motion
    cal = pd.read_csv(r / "tables/calibration.csv")
    assert len(cal) == 3 and cal.applied.all() and (cal.sign == 1).all()
    assert ((cal.delay_ms - 1e3 * DELAY_S).abs() < 1.0).all()
    assert ((cal.scale - SCALE).abs() < 3 * cal.scale_se).all()
    assert ((cal.bias_dps - BIAS).abs() < 3 * cal.bias_se_dps).all()
    md = (r / "reproduction.md").read_text()
    assert "One delay across the 3 runs: the gyro lags the reference by 23." in md


def test_motion_checks_run_on_the_residual(motion):
    r, _ = motion
    log = (r.parents[1] / "logs/motion/ingest.log").read_text()
    assert "white noise" not in log  # the noise-level check measured the residual, not the motion
    q = pd.read_csv(r / "tables/data_quality.csv")
    assert (q.hold_samples == 1).all() and q.quantisation_step_dps.isna().all()


def test_binned_variance_from_motion_matches_truth(motion):
    r, truth = motion
    res = pd.read_csv(r / "tables/table1_residual.csv")
    assert res.source.iloc[0].startswith("calibrated and aligned residual of 3 changing-rate log(s)")
    # The truth of a bin: the mean true V over the samples whose true rate falls in it.
    w = np.concatenate(truth)
    j = np.round(w / 25.0)
    want = np.array([true_var_dps2(w[j == b]).mean() for b in np.round(res.rate_dps / 25.0)])
    assert len(res) >= 11
    assert (np.abs(res.var_dps2 - want) < 2 * res.var_se_dps2).mean() >= 0.75
    assert (res.var_unaligned_dps2 > 1.5 * want).mean() >= 0.75  # without alignment: far off


def test_no_rate_table_uses_the_residual(motion):
    r, _ = motion
    vm = yaml.safe_load((r / "models/variance_model.json").read_text())
    assert vm["source"] == "residual"
    t1 = pd.read_csv(r / "tables/table1_variance.csv")
    res = pd.read_csv(r / "tables/table1_residual.csv")
    np.testing.assert_allclose(t1.var_dps2, res.var_dps2, rtol=1e-6)
    assert (t1.source == "aligned residual").all()
    md = (r / "reproduction.md").read_text()
    assert "Table 1 from the aligned residual of the changing-rate logs" in md
    assert "variance_model.source: auto" in md
    assert "no rate table: the aligned residual of the changing-rate logs in the bin" in md
    for absent in ("Table 2 (40 deg/s)", "Long term"):
        section = md.split(f"## {absent}")[1].split("\n## ")[0]
        assert "not available for this dataset" in section
    assert (r / "tables/baselines.csv").exists() and (r / "tables/changing_rate.csv").exists()


MATRIX = {"constant only": {"constant": True}, "constant + changing": {"constant": True, "changing": True},
          "changing + long": {"changing": True, "long": True}, "static long only": {"long": True}}


@pytest.mark.slow
@pytest.mark.parametrize("case", MATRIX)
def test_manifest_matrix_end_to_end(tmp_path, case):
    """Every mix of experiments runs; each experiment is computed or marked not available."""
    write_rig(tmp_path / "data", np.random.default_rng(1), duration_s=30.0)
    kinds = MATRIX[case]
    r = run(tmp_path / "wf", manifest(tmp_path / "data", **kinds))
    md = (r / "reproduction.md").read_text()
    sections = {s.split("\n")[0]: s for s in md.split("\n## ")[1:]}
    t2 = next(v for k, v in sections.items() if k.startswith("Table 2"))
    assert ("not available for this dataset" in t2) != kinds.get("constant", False)
    if kinds.get("constant"):  # no 40 deg/s log: the nearest rate, 30 deg/s, stands in
        assert "here 30 deg/s" in md and "the nearest rate, 30 deg/s, stands in" in md
    ch = sections["Changing rate"]
    assert ("not available for this dataset" in ch) != kinds.get("changing", False)
    lt = next(v for k, v in sections.items() if k.startswith("Long term"))
    assert ("not available for this dataset" in lt) != kinds.get("long", False)
    vm = yaml.safe_load((r / "models/variance_model.json").read_text())
    residual = kinds.get("changing") and not kinds.get("constant")
    assert vm["source"] == ("residual" if residual else "rate_table")


def test_gmwm_source_is_skipped_with_a_note_on_a_motion_only_rig(tmp_path):
    """The default model sources on a rig with motion runs only: no log to fit GMWM on, so
    the start-up says gmwm is not run and the others are."""
    write_rig(tmp_path / "data", np.random.default_rng(3), duration_s=30.0)
    cfg = {"datasets": ["motion.yaml"], **CFG, "filter": {"model_sources": ["fitted", "gmwm"]}}
    d = workdir(tmp_path / "wf", {"motion": manifest(tmp_path / "data", changing=True)}, cfg)
    p = smk(d, "-n")
    assert "motion.yaml: no long or constant-rate log to fit GMWM on: model source gmwm not run for " \
           "motion (runs fitted)" in p.stderr
    out = p.stdout + p.stderr
    assert "filtered/fitted/changing_0.npz" in out and "filtered/gmwm" not in out
