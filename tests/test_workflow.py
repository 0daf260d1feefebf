"""End to end: the workflow on a small simulated dataset in a temporary directory."""
import hashlib
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import snakerun
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = [sys.executable, "-m", "snakemake", "--cores", "2"]  # a process of its own (signals)

TINY = {
    "name": "tiny-sim", "sensor": "simulated", "sample_rate_hz": 100, "gyro_unit": "dps",
    "reader": {"delimiter": ",", "header": True, "gyro_column": "rate_dps", "time_column": "t_s"},
    "constant_rate_logs": [{"rate_dps": r, "files": [f"c{i}.csv"]}
                           for i, r in enumerate([-150, -40, -5, 5, 40, 150])],
    "changing_rate_logs": [{"file": "changing.csv", "reference_column": "ref_dps"}],
    "long_logs": [{"rate_dps": 40, "file": "long.csv"}],
    "simulate": {"seed": 7, "constant_duration_s": 20,
                 "changing_rate": {"ramp_s": 8, "hold_s": 2, "static_s": 3},
                 "long": {"rate_dps": 40, "duration_s": 300}},
}
CONFIG = {"datasets": ["tiny-sim.yaml"],
          "timeseries": {"max_ar_order": 4},
          "monte_carlo": {"replicates": 3, "first_seed": 7},  # 7: the manifest's own seed
          "allan": {"bootstrap_replicas": 5},
          "tradeoff": {"bootstrap_replicas": 50},
          "gmwm": {"bootstrap_replicas": 5, "max_gm": 1},
          "experiments": {"changing_zoom_s": [5, 10], "sensitivity": {"points": 7}}}


WORKFLOW = ("Snakefile", "workflow", "scripts", "notebooks", "profiles")  # what a run reads


def copy_workflow(dst: Path, *extra: str) -> Path:
    """The workflow's files, and the project's ``extra`` items, copied to dst without caches."""
    dst.mkdir(parents=True, exist_ok=True)
    for item in WORKFLOW + extra:
        src = ROOT / item
        if src.is_dir():
            shutil.copytree(src, dst / item, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy(src, dst / item)
    return dst


def workdir(tmp_path: Path, manifests: dict, config: dict) -> Path:
    copy_workflow(tmp_path)
    for name, m in manifests.items():
        (tmp_path / f"{name}.yaml").write_text(yaml.safe_dump(m))
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    return tmp_path


def smk(cwd, *args, check=True):
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    p = snakerun.run(SNAKEMAKE[3:] + list(args), cwd, env)
    if check and p.returncode != 0:
        raise AssertionError(p.stdout[-3000:] + p.stderr[-3000:])
    return p


def test_outputs(tiny):
    r = tiny / "results/tiny-sim"
    for f in ("tables/table1_variance.csv", "models/variance_model.json",
              "figures/fig1_variance_model.png", "models/arima_model.json",
              "figures/fig4_residual_variance.png", "tables/table2_constant_rate.csv",
              "figures/fig5_constant_rate.png", "tables/changing_rate.csv",
              "figures/fig6_changing_rate.png", "figures/fig7_changing_rate_error.png",
              "tables/long_term.csv", "figures/fig8_long_term.png", "tables/sensitivity.csv",
              "figures/fig9_allan_deviation.png", "tables/allan_noise_terms.csv", "reproduction.md",
              "tables/baselines.csv", "tables/mle_noise.csv", "tables/monte_carlo_summary.csv"):
        assert (r / f).stat().st_size > 0, f
    t1 = pd.read_csv(r / "tables/table1_variance.csv")
    assert list(t1.rate_dps) == [-150, -40, -5, 5, 40, 150] and (t1.n == 2000).all()
    t2 = pd.read_csv(r / "tables/table2_constant_rate.csv")
    assert set(t2.model_source) == {"fitted", "paper", "gmwm"}
    assert ((t2.kf_over_raw > 0) & (t2.kf_over_raw < 1.5)).all()


def test_motion_outputs_of_a_rig_without_delay(tiny):
    """The simulator logs gyro and reference at one instant: the fitted delay is zero within its
    SE, the alignment changes no bin much, and the changing-rate rows carry their shares."""
    r = tiny / "results/tiny-sim/tables"
    cal = pd.read_csv(r / "calibration.csv")
    assert (cal.delay_ms.abs() < 3 * cal.delay_se_ms + 0.05).all() and (cal.hold_delay_ms == 0).all()
    res = pd.read_csv(r / "table1_residual.csv")
    assert ((res.var_dps2 / res.var_unaligned_dps2 - 1).abs() < 0.05).all()
    assert (res.var_se_dps2 > 0).all() and (res.var_per_ms2_dps2 >= 0).all()
    ch = pd.read_csv(r / "changing_rate.csv")
    assert ((ch.lag_share + ch.bias_share + ch.noise_share - 1).abs() < 1e-5).all()  # 6 digits in the csv
    assert (ch[ch.series == "raw"].lag_removed_over_raw == 1).all()


def test_tradeoff_outputs(tiny):
    """The trade-off stage: every family over at least 8 settings, the paper's points the filter
    stage's KF and A-KF (Table 2's ratios), lag budgets, an interval for every filtered run."""
    r = tiny / "results/tiny-sim"
    t = pd.read_csv(r / "tables/tradeoff.csv", keep_default_na=False, na_values=[""])
    assert list(t.columns[:8]) == ["filter", "model_source", "knob", "setting", "value", "lag_ms",
                                   "added_lag_ms", "var_ratio"]
    for col in ("err_var_ratio", "long_var_ratio", "status", "paper_point", "on_frontier"):
        assert col in t
    grid = t[~t.paper_point]
    sizes = grid.groupby(["filter", "model_source"]).size()
    assert set(grid["filter"]) == {"lowpass1", "lowpass2", "movmean", "kf", "akf", "sage_husa", "iae", "vb",
                                   "rts"}
    assert (sizes >= 8).all()
    assert set(grid.query("filter == 'kf'").model_source) == {"fitted", "paper", "gmwm"}
    ok = t.query("status == 'ok'")
    # (A percentile interval need not hold the estimate: the most smoothed settings' blocks
    # are a large part of this 20 s record.)
    assert ok.lag_ms.notna().all() and (ok.var_ratio_lo <= ok.var_ratio_hi).all()
    t2 = pd.read_csv(r / "tables/table2_constant_rate.csv").query("metric == 'var'").set_index("model_source")
    for p in t[t.paper_point].itertuples():
        assert p.var_ratio == pytest.approx(t2.loc[p.model_source, f"{p.filter}_over_raw"], rel=1e-9)
    assert t.on_frontier.any() and not t.query("filter == 'rts'").on_frontier.any()
    budget = pd.read_csv(r / "tables/lag_budget.csv")
    # KF and A-KF of each of the 3 sources
    assert sorted(set(budget.budget_ms)) == [5, 10, 20, 50, 100] and len(budget) == 5 * 2 * 3
    iv = pd.read_csv(r / "tables/intervals.csv")
    assert len(iv) == 3 * 3 * 4 and (iv.lo <= iv.hi).all()  # experiments x sources x ratios
    c = iv.query("experiment == 'constant' and ratio == 'kf_over_raw'").set_index("model_source")
    for source in ("fitted", "paper", "gmwm"):
        assert c.loc[source, "estimate"] == pytest.approx(t2.loc[source, "kf_over_raw"], rel=1e-9)
    assert (r / "figures/tradeoff.png").stat().st_size > 0
    assert len(pd.read_csv(r / "tables/tradeoff_verdicts.csv")) == 6
    md = (r / "reproduction.md").read_text()
    assert "noise against lag" in md and "A-KF/raw - KF/raw beyond its interval?" in md


def test_monte_carlo_replicate_of_the_dataset_seed_is_the_pipeline(tiny):
    # Replicate seed 7 is the dataset itself: the same numbers by the same method.
    r = tiny / "results/tiny-sim/tables"
    mc = pd.read_csv(r / "monte_carlo.csv").set_index("seed").loc[7]
    t2 = pd.read_csv(r / "table2_constant_rate.csv").query("metric == 'var'").set_index("model_source")
    for source in ("fitted", "paper"):
        for ratio in ("kf_over_raw", "akf_over_raw", "akf_over_kf"):
            assert mc[f"constant_{source}_{ratio}"] == pytest.approx(t2.loc[source, ratio], rel=1e-5)


def test_hypotheses_table_covers_every_printed_filtered_number(tiny):
    from gyroakf.common import paper
    from gyroakf.report import forensic

    h = pd.read_csv(tiny / "results/hypotheses.csv")
    numbers = {t["number"] for t in forensic.printed_targets(paper.numbers())}
    assert set(h.number) == numbers and set(h.dataset) == {"tiny-sim"}
    assert (h.query("kind == 'as written'").groupby("number").size() == 1).all()
    summary = (tiny / "results/hypotheses_summary.txt").read_text()
    assert "`tiny-sim`" in summary
    md = (tiny / "results/tiny-sim/reproduction.md").read_text()
    assert md.split("\n")[2] == summary.split("\n")[0]  # the first screen of the report

def test_rerun_is_noop_and_config_change_reruns_only_dependents(tiny):
    assert "Nothing to be done" in smk(tiny, "-n").stdout
    (tiny / "changed.yaml").write_text(yaml.safe_dump({"variance_model": {"floor_dps2": 2e-4}}))
    out = smk(tiny, "-n", "--configfile", "config.yaml", "changed.yaml", "--quiet", "rules").stdout
    rules = set(out.split())
    assert {"variance_model", "filter_tiny_sim"} <= rules, out
    assert not {"simulate_tiny_sim", "ingest_tiny_sim", "stationarity", "arima_model"} & rules, out


def test_bad_input_stops_with_one_line_and_no_output(tmp_path):
    data = tmp_path / "data"
    data.mkdir()
    rows = "\n".join(f"{k / 100:.2f},{40 + 0.01 * (k % 7):.3f}" for k in range(300))
    (data / "a.csv").write_text("t_s,rate_dps\n" + rows + "\n")
    bad = rows.split("\n")
    bad[150] = "1.50,oops"
    (data / "b.csv").write_text("t_s,rate_dps\n" + "\n".join(bad) + "\n")
    digest = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in data.iterdir()}
    m = {"name": "bad", "sensor": "x", "sample_rate_hz": 100, "gyro_unit": "dps",
         "data_dir": str(data), "reader": {"gyro_column": "rate_dps", "time_column": "t_s"},
         "constant_rate_logs": [{"rate_dps": 0, "files": ["a.csv"]},
                                {"rate_dps": 40, "files": ["b.csv"]}]}
    d = workdir(tmp_path / "wf", {"bad": m}, {"datasets": ["bad.yaml"]})
    p = smk(d, "results/bad/tables/table1_variance.csv", check=False)
    assert p.returncode != 0
    # read up front (issue 42), so no job starts
    assert (f"{data / 'b.csv'}: line 152: non-numeric value 'oops' in gyro column (1 bad cell in all) "
            "(listed in bad.yaml)") in p.stderr
    assert not (d / "results/bad/ingest").exists()
    assert not (d / "results/bad/tables").exists()
    assert digest == {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in data.iterdir()}


def test_bad_config_key_is_named(tmp_path):
    d = workdir(tmp_path, {"tiny-sim": TINY}, {**CONFIG, "filtr": {}})
    p = smk(d, "-n", check=False)
    assert p.returncode != 0 and "filtr" in p.stdout + p.stderr


def measured(tmp_path, rows_a=None, **manifest):
    data = tmp_path / "data"
    data.mkdir(exist_ok=True)
    ok = [f"{k / 100:.2f},{40 + 0.01 * (k % 7):.3f}" for k in range(300)]
    (data / "a.csv").write_text("t_s,rate_dps\n" + "\n".join(rows_a or ok) + "\n")
    (data / "b.csv").write_text("t_s,rate_dps\n" + "\n".join(
        f"{k / 100:.2f},{0.01 * (k % 5):.3f}" for k in range(300)) + "\n")
    m = {"name": "m", "sensor": "x", "sample_rate_hz": 100, "gyro_unit": "dps", "data_dir": str(data),
         "reader": {"gyro_column": "rate_dps", "time_column": "t_s"},
         "constant_rate_logs": [{"rate_dps": 40, "files": ["a.csv"]}, {"rate_dps": 0, "files": ["b.csv"]}]}
    m.update(manifest)
    return data, {k: v for k, v in m.items() if v is not None}


def gapped():
    return [f"{k / 100:.2f},40.0" for k in range(300) if not 100 <= k < 110]


@pytest.mark.parametrize("case,manifest,rows,message", [
    ("missing file", {"constant_rate_logs": [{"rate_dps": 40, "files": ["nope.csv"]},
                                             {"rate_dps": 0, "files": ["b.csv"]}]}, None,
     "nope.csv: file not found"),
    ("unknown key", {"colour": "red"}, None, "m.yaml: Additional properties are not allowed ('colour'"),
    ("missing key", {"sample_rate_hz": None}, None, "m.yaml: 'sample_rate_hz' is a required property"),
    ("duplicated rate", {"constant_rate_logs": [{"rate_dps": 40, "files": ["a.csv"]},
                                                {"rate_dps": 40, "files": ["b.csv"]}]}, None,
     "m.yaml: rate 40 deg/s is listed twice"),
    ("unit disagrees", {"gyro_unit": "rps"}, None,
     "a.csv: mean rate 2294 deg/s is far from the commanded 40 deg/s; the values look like deg/s"),
    ("gap in time", {}, gapped(), "a.csv: line 102: gap in time of 0.11 s"),
])
def test_bad_input_cases(tmp_path, case, manifest, rows, message):
    data, m = measured(tmp_path, rows, **manifest)
    digest = {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in data.iterdir()}
    d = workdir(tmp_path / "wf", {"m": m}, {"datasets": ["m.yaml"]})
    p = smk(d, check=False)
    assert p.returncode != 0, case
    assert message in p.stdout + p.stderr, (p.stdout + p.stderr)[-2000:]
    assert not list((d / "results").rglob("*.csv")) if (d / "results").exists() else True
    assert digest == {p.name: hashlib.sha256(p.read_bytes()).hexdigest() for p in data.iterdir()}


def test_too_few_samples_for_the_ar_orders_stop_the_dry_run(tmp_path):
    data, m = measured(tmp_path)
    d = workdir(tmp_path / "wf", {"m": m}, {"datasets": ["m.yaml"], "timeseries": {"max_ar_order": 30}})
    p = smk(d, "-n", "results/m/models/arima_model.json", check=False)
    assert p.returncode != 0
    assert (f"{data / 'a.csv'}: 300 samples, at least 301 needed (10 x timeseries.max_ar_order = 300 "
            "differenced samples after d = 1; listed in m.yaml)") in p.stdout
    assert not (d / "results").exists()


def test_imu_yaml_agrees_with_the_noise_terms(tiny):
    from gyroakf.noise import kalibr

    r = tiny / "results/tiny-sim"
    doc = yaml.safe_load((r / "models/imu.yaml").read_text())
    assert doc["update_rate"] == 100.0
    terms = pd.read_csv(r / "tables/imu_noise_terms.csv").set_index(["axis", "method", "term"])
    iv = pd.read_csv(r / "models/imu_intervals.csv").query("written").set_index("key")
    adev = pd.read_csv(r / "tables/imu_allan_deviation.csv")
    for key, term, conv in (("gyroscope_noise_density", "N", kalibr.noise_density_rps_rthz),
                            ("gyroscope_random_walk", "K", kalibr.random_walk_rps2_rthz)):
        row = iv.loc[key]
        if row.method == "upper_bound":  # not resolved: the largest value the ADEV allows
            a = adev[adev.axis == row.axis]
            slope, tau0 = {"N": (-0.5, 1.0), "K": (0.5, 3.0)}[term]
            value = (a.hi_dph / 3600 * (tau0 / a.tau_s) ** slope).min() * {"N": 60, "K": 216000}[term]
        else:
            value = terms.loc[(row.axis, row.method, term), "value"]
        assert doc[key] == pytest.approx(conv(value), rel=1e-5)
    # The manifest's axis is the Allan stage's raw series, so both tables agree.
    allan_terms = pd.read_csv(r / "tables/allan_noise_terms.csv").query("series == 'raw'")
    n_fit = allan_terms.query("method == 'fit' and term == 'N'").value.iloc[0]
    assert terms.loc[("z", "fit", "N"), "value"] == pytest.approx(n_fit, rel=1e-9)


def test_imu_stage_writes_the_wavelet_variance_and_gmwm_tables(tiny):
    from gyroakf.common import schemas
    from gyroakf.common.units import samples
    from gyroakf.noise import wavelet

    r = tiny / "results/tiny-sim"
    wv = pd.read_csv(r / "tables/wavelet_variance.csv")
    assert list(wv.columns) == ["axis", "scale", "tau_s", "wv_dps2", "lo_dps2", "hi_dps2", "n_coef"]
    n = 300 * 100 - samples(schemas.defaults("experiments")["burn_in_s"], 100)  # the long log less burn-in
    assert list(wv.scale) == list(range(1, wavelet.default_levels(n) + 1))
    assert (wv.n_coef == n - 2**wv.scale + 1).all() and (wv.lo_dps2 < wv.wv_dps2).all()
    terms = pd.read_csv(r / "tables/gmwm_terms.csv")
    assert list(terms.columns) == ["axis", "process", "parameter", "value", "lo", "hi", "unit", "max_share"]
    sel = pd.read_csv(r / "tables/gmwm_selection.csv")
    assert sel.selected.sum() == 1 and len(sel) == 16  # WN with the 8 subsets of QN, RW, DR, 0..1 GM
    chosen = sel[sel.selected].iloc[0]
    assert chosen.wvic == sel.wvic.min() or abs(chosen.wvic - sel.wvic.min()) < 1e-3
    assert set(terms.process.str.rstrip("0123456789")) == set(chosen.model.split("+"))
    assert "Noise model: IEEE 952 reading, Allan joint fit and GMWM" in (r / "reproduction.md").read_text()
    assert (r / "figures/imu_wavelet_variance.png").stat().st_size > 0
    st = pd.read_csv(r / "tables/imu_stationarity.csv")  # the dynamic Allan deviation of every axis
    assert set(st.axis) == set(terms.axis) and set(st.verdict) <= {"stationary", "non-stationary"}
    dyn = pd.read_csv(r / "tables/imu_dynamic_allan.csv")
    assert set(dyn.axis) == set(st.axis) and (dyn.lo <= dyn.adev).all() and (dyn.adev <= dyn.hi).all()
    assert (r / "figures/imu_dynamic_allan.png").stat().st_size > 0


def test_the_allan_stage_raw_series_from_the_imu_stage_is_what_it_would_compute(tiny, tmp_path):
    """The Allan stage reads the long log's raw series from the IMU stage instead of
    computing it: the same function of its own input (the filtered file's raw column after
    the burn-in) gives the same file, byte for byte."""
    from gyroakf.common import schemas
    from gyroakf.common.units import samples
    from gyroakf.experiments import characterize
    from gyroakf.io.results import read_npz, write_json

    r = tiny / "results/tiny-sim"
    burn = samples(schemas.defaults("experiments")["burn_in_s"], TINY["sample_rate_hz"])
    raw = read_npz(r / "filtered/fitted/long_0.npz")["raw"][burn:]
    write_json(tmp_path / "raw.json", characterize.series_noise(raw, TINY["sample_rate_hz"], CONFIG["allan"]))
    assert (tmp_path / "raw.json").read_bytes() == (r / "allan/long_0/raw.json").read_bytes()
    assert (r / "imu/primary_axis.json").read_bytes() == (r / "allan/long_0/raw.json").read_bytes()


NOTEBOOKS = sorted(p.name for p in (ROOT / "notebooks").glob("*.ipynb"))


def outputs_of(nb) -> list[str]:
    def text(o):
        data = o.get("data", {})
        kinds = ("text/markdown", "text/plain")
        return "".join(o.get("text", "")) + "".join("".join(data.get(k, "")) for k in kinds)

    return [text(o) for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])]


def run_by_hand(tiny, names, out):
    """Notebooks run from notebooks/ with jupyter nbconvert, outside Snakemake."""
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}",
               GYROAKF_DATASET="tiny-sim")
    p = subprocess.run(["jupyter", "nbconvert", "--to", "notebook", "--execute", "--output-dir", str(out),
                        *names], cwd=tiny / "notebooks", capture_output=True, text=True, env=env)
    assert p.returncode == 0, p.stderr[-3000:]
    return out


def no_errors_and_outputs(path):
    import nbformat

    nb = nbformat.read(path, as_version=4)
    errors = [o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error"]
    assert not errors and any(outputs_of(nb)), path
    return "\n".join(outputs_of(nb))


def test_notebooks_run_in_the_pipeline_and_by_hand(tiny, tmp_path):
    """Every notebook in the pipeline, each numbered as in a kernel of its own (a job runs a
    dataset's notebooks in one kernel), with a log free of warnings (nbclient's kernel clients
    left their sockets open: a ResourceWarning each) that names the kernel; by hand the one
    that runs fastest (they share the cell that finds the dataset; the slow test runs all four
    by hand)."""
    import nbformat

    log = (tiny / "logs/tiny-sim/notebooks.log").read_text()
    assert "executed in" in log and "WARNING" not in log, log
    assert "Executing notebook with kernel: python3" in log, log

    for name in NOTEBOOKS:
        path = tiny / "results/tiny-sim/notebooks" / name
        no_errors_and_outputs(path)
        counts = [(c.execution_count, o.execution_count) for c in nbformat.read(path, as_version=4).cells
                  if c.cell_type == "code" for o in c.get("outputs", []) if "execution_count" in o]
        assert counts and all(i == o for i, o in counts), (name, counts)
    name = "02_time_series_model.ipynb"
    text = no_errors_and_outputs(run_by_hand(tiny, [name], tmp_path) / name)
    assert "Dataset **tiny-sim**" in text


@pytest.mark.slow
def test_every_notebook_runs_by_hand(tiny, tmp_path):
    run_by_hand(tiny, NOTEBOOKS, tmp_path)
    for name in NOTEBOOKS:
        text = no_errors_and_outputs(tmp_path / name)
        assert "Dataset **tiny-sim**" in text, name


def test_the_r_q_cell_changes_table2(tiny):
    import nbformat
    from nbclient import NotebookClient

    name = "03_filtering_experiments.ipynb"
    nb = nbformat.read(tiny / "notebooks" / name, as_version=4)
    (cell,) = [c for c in nb.cells if "try" in c.metadata.get("tags", [])]
    assert "R_SCALE = 1.0" in cell.source and "Q_SCALE = 1.0" in cell.source
    cell.source = cell.source.replace("R_SCALE = 1.0", "R_SCALE = 10.0").replace(
        "Q_SCALE = 1.0", "Q_SCALE = 0.1")
    # read the two tables back out of the kernel
    nb.cells.append(nbformat.v4.new_code_cell(
        "import json; print(json.dumps({'tried': tried.kf_over_raw.tolist(), "
        "'before': before.kf_over_raw.tolist()}))"))
    os.environ["GYROAKF_DATASET"] = "tiny-sim"
    try:
        NotebookClient(nb, timeout=300, resources={"metadata": {"path": str(tiny / "notebooks")}}).execute()
    finally:
        del os.environ["GYROAKF_DATASET"]
    assert "R x 10, q x 0.1" in "".join(outputs_of(nbformat.v4.new_notebook(cells=[cell])))
    ratios = json.loads(outputs_of(nbformat.v4.new_notebook(cells=[nb.cells[-1]]))[0])
    t2 = pd.read_csv(tiny / "results/tiny-sim/tables/table2_constant_rate.csv")
    t2 = t2[t2.model_source == "fitted"]
    assert ratios["before"] == pytest.approx(t2.kf_over_raw.tolist(), rel=1e-4)  # live = pipeline
    # R/q 100 times larger: heavier smoothing, every KF variance ratio falls
    assert all(a < b for a, b in zip(ratios["tried"], ratios["before"])), ratios


def test_manifest_axes_three_axis_euroc_static(tmp_path):
    """axes: [x, y, z] on a static EuRoC log: every axis characterised, imu.yaml the worst;
    with reader accel: true the accelerometer's three axes too, and all four Kalibr keys."""
    import numpy as np
    from test_characterize import SD_DPS, noisy_axes

    data = tmp_path / "data"
    data.mkdir()
    w = np.deg2rad(noisy_axes(24_000, 200.0, SD_DPS, 4))
    acc_density = 2.5e-3  # m/s^2/sqrt(Hz): white, sd acc_density sqrt(fs)
    acc = acc_density * np.sqrt(200.0) * np.random.default_rng(5).standard_normal((24_000, 3)) + [0, 0, 9.81]
    head = ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
            "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]")
    rows = [f"{1403636579758555392 + k * 5_000_000},{a:.9f},{b:.9f},{c:.9f},{ax:.9f},{ay:.9f},{az:.9f}"
            for k, ((a, b, c), (ax, ay, az)) in enumerate(zip(w, acc))]
    (data / "data.csv").write_text(head + "\n" + "\n".join(rows) + "\n")
    m = {"name": "euroc3", "sensor": "three-axis test IMU", "sample_rate_hz": 200, "gyro_unit": "rps",
         "axis": "z", "axes": ["x", "y", "z"], "data_dir": str(data),
         "reader": {"format": "euroc", "accel": True},
         "constant_rate_logs": [{"rate_dps": 0, "files": ["data.csv"]}]}
    cfg = {"datasets": ["euroc3.yaml"], "allan": {"bootstrap_replicas": 5},
           "gmwm": {"bootstrap_replicas": 5, "model": "WN+RW"}}
    d = workdir(tmp_path / "wf", {"euroc3": m}, cfg)
    smk(d, "results/euroc3/models/imu.yaml")
    r = d / "results/euroc3"
    terms = pd.read_csv(r / "tables/imu_noise_terms.csv").query("term == 'N' and method == 'ieee952'")
    terms = terms.set_index("axis")
    for axis, sd in zip("xyz", SD_DPS):
        truth = sd / np.sqrt(200.0) * 60  # deg/sqrt(h)
        assert terms.loc[axis, "lo"] <= truth <= terms.loc[axis, "hi"], (axis, truth)
    iv = pd.read_csv(r / "models/imu_intervals.csv")
    assert set(iv.axis) == {"x", "y", "z"}
    doc = yaml.safe_load((r / "models/imu.yaml").read_text())
    z = iv[(iv.axis == "z") & (iv.key == "gyroscope_noise_density")].iloc[0]
    assert z.written and doc["gyroscope_noise_density"] == pytest.approx(z.value, rel=1e-5)
    # the accelerometer: its axes' terms, all four keys, the inflated sets of both sensors
    acc_terms = pd.read_csv(r / "tables/imu_accel_noise_terms.csv").query("term == 'N' & method == 'ieee952'")
    vrw = acc_density * 60  # m/s/sqrt(h)
    assert set(acc_terms.axis) == set("xyz") and (acc_terms.lo <= vrw).all() and (vrw <= acc_terms.hi).all()
    assert {"accelerometer_noise_density", "accelerometer_random_walk"} <= set(doc)
    assert doc["accelerometer_noise_density"] == pytest.approx(acc_density, rel=0.1)
    assert set(pd.read_csv(r / "tables/imu_accel_gmwm_terms.csv").axis) == set("xyz")
    assert set(iv[iv.method == "bound"].sensor) == {"gyro", "accel"}
    assert (iv.method == "bound gmwm WN+RW").sum() == 12


def test_manifest_axes_must_hold_axis_and_match_columns(tmp_path):
    data, m = measured(tmp_path, axes=["x", "y"])
    d = workdir(tmp_path / "wf", {"m": m}, {"datasets": ["m.yaml"]})
    p = smk(d, "-n", check=False)
    assert p.returncode != 0 and "m.yaml: axis z is not listed in axes (x, y)" in p.stdout + p.stderr
    data, m = measured(tmp_path, axes=["x", "y", "z"])
    d = workdir(tmp_path / "wf2", {"m": m}, {"datasets": ["m.yaml"]})
    p = smk(d, "-n", check=False)
    assert p.returncode != 0
    assert "m.yaml: reader.gyro_column names 1 column(s) for 3 axis/axes (x, y, z)" in p.stdout + p.stderr


@pytest.mark.slow
def test_a_log_replaced_under_an_old_mtime_is_read_again(tmp_path):
    """cp -p / rsync -t of new content with an older mtime: Snakemake's mtime check sees
    nothing, the up-front check's checksum (an ingest parameter) does."""
    data, m = measured(tmp_path)
    d = workdir(tmp_path / "wf", {"m": m}, {"datasets": ["m.yaml"]})
    target = "results/m/ingest/const_p40_0.npz"
    smk(d, target)
    assert "Nothing to be done" in smk(d, "-n", target).stdout + smk(d, "-n", target).stderr
    log = data / "a.csv"
    before = log.stat()
    new = tmp_path / "new.csv"
    new.write_text(log.read_text().replace(",40.0", ",40.1"))
    os.utime(new, ns=(before.st_atime_ns, before.st_mtime_ns - 3_600 * 10**9))
    shutil.copy2(new, log)  # cp -p
    p = smk(d, "-n", target)
    out = p.stdout + p.stderr
    assert "ingest_m" in out and "Params have changed" in out, out[-2000:]


def test_a_failed_run_marks_its_dataset_incomplete(tmp_path):
    """A log that passes the up-front check but not ingest (a constant gyro column): one line
    naming the user's file, and INCOMPLETE.md beside the results the run did make."""
    rows = [f"{k / 100:.2f},40.000" for k in range(300)]
    data, m = measured(tmp_path, rows)
    d = workdir(tmp_path / "wf", {"m": m}, {"datasets": ["m.yaml"]})
    (d / "results/m/tables").mkdir(parents=True)
    (d / "results/m/tables/table1_variance.csv").write_text("rate_dps\n40\n")  # an earlier run's
    p = smk(d, check=False)
    assert p.returncode != 0
    assert (f"{data / 'a.csv'}: the gyro column is constant (40 deg/s in all 300 samples): no noise to "
            "model; is gyro_column the right column?") in p.stderr
    assert "INCOMPLETE.md: written" in p.stderr
    assert "stopped with an error" in (d / "results/m/INCOMPLETE.md").read_text()


def test_the_script_jobs_ran_in_the_job_server(tiny):
    """The tiny run has enough script jobs for the server (gyroakf.pipeline.jobserver); its
    jobs' benchmark files hold the CPU time the server's wait4 measured, so also for the jobs
    shorter than Snakemake's 0.5 s sampling (which reads 0 for them)."""
    import csv

    from gyroakf.pipeline import jobserver

    (log,) = (tiny / ".snakemake/log").glob("*.snakemake.log")
    lines = [ln for ln in log.read_text().splitlines() if ln.startswith("job server: ")]
    assert len(lines) == 1 and int(lines[0].split()[4]) >= jobserver.MIN_JOBS, lines
    rows = {f.stem: list(csv.DictReader(f.open(), delimiter="\t"))[-1]
            for f in (tiny / "benchmarks/results/tiny-sim").glob("*.tsv")}
    served = {k: r for k, r in rows.items() if r["max_vms"] == "-"}  # no sampler: wait4's figures
    assert len(served) >= jobserver.MIN_JOBS, rows
    assert all(float(r["cpu_time"]) > 0 and float(r["max_rss"]) > 0 for r in served.values()), served


@pytest.mark.slow
def test_the_job_server_changes_no_result(tiny, tmp_path):
    """The tiny run again, each job a process of its own: every result the same to the byte
    (the notebooks' cell timestamps and the HTML pages that embed them aside)."""
    d = workdir(tmp_path / "own", {"tiny-sim": TINY}, CONFIG)
    env = dict(os.environ, GYROAKF_JOB_SERVER="0")
    p = snakerun.run(SNAKEMAKE[3:], d, dict(env, PATH=f"{Path(sys.executable).parent}:{env['PATH']}"))
    assert p.returncode == 0, p.stderr[-3000:]
    assert "job server: " not in p.stderr

    def digests(root):
        return {str(f.relative_to(root)): hashlib.sha256(f.read_bytes()).hexdigest()
                for f in sorted((root / "results").rglob("*"))
                if f.is_file() and f.suffix not in (".ipynb", ".html")}

    served, own = digests(tiny), digests(d)
    assert served.keys() == own.keys()
    assert [k for k in served if served[k] != own[k]] == []
