"""Issue 42: one set of data checks at every entry point, each fault named with its kind,
where and how big; no false alarm on clean logs (docs/robustness.md states the rate)."""
import errno
import os
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from gyroakf.cli.characterize import read_axes
from gyroakf.cli.main import build_parser, main
from gyroakf.common.errors import DataError, storage_error
from gyroakf.io import checks, simulate
from gyroakf.io.manifest import log_table
from gyroakf.io.readers import read_log, sample_place
from gyroakf.io.validation import load_dataset_manifest

READER = {"delimiter": ",", "header": True, "gyro_column": "gz", "time_column": "t"}
REAL = Path(__file__).resolve().parents[2] / "shared/data/real"


def clean(n=3000, rate=40.0, sd=0.22, seed=0, lsb=0.0125):
    """A constant-rate log like the simulated ADIS16488's: white noise, flicker, quantised."""
    rng = np.random.default_rng(seed)
    y = rate + sd * rng.standard_normal(n) + simulate.flicker_noise(n, 5.1 / 3600, rng)
    return np.round(y / lsb) * lsb


def warnings_of(y, kind="constant", fs=100.0, **kw):
    t = np.arange(y.size) / fs
    place = lambda k: sample_place(READER, k)  # noqa: E731
    return checks.check_log("g.csv", y, t, fs, "dps", kind, place, **kw)["warnings"]


def one(found, word):
    hits = [w for w in found if word in w]
    assert len(hits) == 1 and "\n" not in hits[0], found
    return hits[0]


def test_a_bias_step_half_way_through_a_static_long_log_is_named():
    y = clean(60_000, 0.0)
    y[30_000:] += 2.0
    msg = one(warnings_of(y, "long"), "bias step")
    assert "g.csv: line 30002 (t = 300 s): a bias step of +2.00" in msg  # where and how big
    assert "without" in msg


def test_a_stuck_value_is_named_with_table_1_without_it():
    y = clean()
    y[1200:1700] = y[1200]
    msg = one(warnings_of(y), "stuck")
    assert "line 1202" in msg and "for 500 samples (5 s" in msg
    var_out = float(msg.split("(deg/s)^2 with the run, ")[1].split(" ")[0])
    assert var_out == pytest.approx(np.var(np.r_[y[:1200], y[1700:]], ddof=1), rel=1e-3)


def test_a_thermal_drift_of_a_constant_rate_log_is_named_with_its_size():
    y = clean(3000, 0.0) + np.linspace(0.0, 0.6, 3000)
    msg = one(warnings_of(y), "drift")
    total = float(msg.split("deg/s per s (")[1].split(" ")[0])
    assert total == pytest.approx(0.6, rel=0.05) and "over the log's 30 s" in msg


def test_a_clipped_gyro_is_saturated_not_a_scale_error():
    t = np.arange(8000) / 100
    ref = 400 * np.sin(2 * np.pi * t / 40)
    g = np.clip(ref + 0.2 * np.random.default_rng(1).standard_normal(t.size), -300, 300)
    msg = one(warnings_of(g, "changing", noise_dps=g - ref), "saturat")
    assert "4 run(s)" in msg and "-300, 300 deg/s" in msg


def test_a_burst_is_named_and_still_named_after_despiking():
    y = clean()
    y[1000:1050] += 1.1 * np.random.default_rng(2).standard_normal(50)
    assert "line 1" in one(warnings_of(y), "a burst of")
    assert "remains after despiking (despike_sigma 8)" in one(warnings_of(y, despike_sigma=8.0), "burst")


def test_a_rate_that_halves_part_way_is_a_noise_level_change():
    y = clean(6000, 0.0)
    y[3000:] = np.repeat((y[3000::2] + y[3001::2]) / 2, 2)[:3000]  # the 2nd half at 50 Hz, averaged
    assert "t = 30" in one(warnings_of(y), "white noise changes")


@pytest.mark.parametrize("seed", range(20))
def test_no_warning_on_clean_simulated_records(seed):
    for kind in ("constant", "long"):
        assert warnings_of(clean(6000, 40.0 * (seed % 3), seed=seed), kind) == []


def test_a_gap_outside_the_window_is_none_of_its_business(tmp_path):
    t = np.arange(4000) / 100.0
    t[3500:] += 5.0  # a gap at 35 s
    p = tmp_path / "g.csv"
    pd.DataFrame({"t": t, "gz": clean(4000)}).to_csv(p, index=False)
    log = read_log(p, READER, 100.0, "dps", 100, window=(2.0, 30.0))
    assert log["rate_dps"].size == 2800 and log["first_sample"] == 200
    with pytest.raises(DataError, match=r"line 3502: gap in time"):
        read_log(p, READER, 100.0, "dps", 100, window=(2.0, 45.0))


def _csv(tmp_path, y, name="g.csv"):
    p = tmp_path / name
    pd.DataFrame({"t": np.arange(y.size) / 100.0, "gz": y}).to_csv(p, index=False)
    return p


def _characterize_args(p, tmp_path):
    return build_parser().parse_args(["characterize", "--input", str(p), "--gyro-column", "gz",
                                      "--time-column", "t", "--output-dir", str(tmp_path / "out"),
                                      "--quiet"])


def test_characterize_and_the_pipeline_give_the_same_warnings(tmp_path, capsys):
    y = clean(8000, 0.0)
    y[4000:] += 2.0
    y[1000:1500] = y[1000]
    p = _csv(tmp_path, y)
    log = read_log(p, READER, None, "dps", 100)
    pipeline = checks.check_log(str(p), log["rate_dps"], log["t_s"], log["fs_hz"], "dps", "long",
                                lambda k: sample_place(READER, k))["warnings"]
    read_axes(_characterize_args(p, tmp_path))  # where characterize reads and checks the log
    told = [ln.removeprefix("warning: ") for ln in capsys.readouterr().err.splitlines()
            if ln.startswith("warning: ") and "axis z:" not in ln]
    assert told == pipeline and any("bias step" in w for w in told) and any("stuck" in w for w in told)


def test_characterize_warns_on_a_rad_per_s_log_read_as_deg_per_s(tmp_path, capsys):
    y = clean(8000, 0.0, sd=0.0138 * 10) * np.pi / 180  # N = 2.41e-4 rad/s/sqrt(Hz), in rad/s
    read_axes(_characterize_args(_csv(tmp_path, y), tmp_path))
    assert "is gyro_unit 'dps' right?" in one(capsys.readouterr().err.splitlines(), "below the range of MEMS")


@pytest.mark.parametrize("ratio, outcome", [(5.0, "warns"), (32.0, "refused")])
def test_filter_warns_on_a_noise_mismatch_and_refuses_a_large_one(tmp_path, models, capsys, ratio, outcome):
    y = 40 + np.sqrt(0.0256 * ratio) * np.random.default_rng(3).standard_normal(3000)
    code = main(["filter", "--models", str(models), "--input", str(_csv(tmp_path, y)), "--output",
                 str(tmp_path / "f.csv"), "--gyro-column", "gz", "--time-column", "t", "--quiet"])
    err = capsys.readouterr().err
    assert (code, "refused beyond 30x" in err, "beyond the 4x" in err) == (
        (1, True, False) if outcome == "refused" else (0, False, True)), err


def test_comma_space_separators_are_read(tmp_path):
    p = tmp_path / "g.csv"
    p.write_text("t, gz\n" + "".join(f"{k / 100:.2f}, {40 + (k % 7) * 0.01:.3f}\n" for k in range(200)))
    assert read_log(p, READER, 100.0, "dps", 100)["rate_dps"].size == 200


def test_a_cp1252_header_names_its_line_and_byte(tmp_path):
    p = tmp_path / "g.csv"
    p.write_bytes("t,gz_°/s\n".encode("cp1252") + b"0.00,1.0\n" * 200)
    with pytest.raises(DataError, match=r"g.csv: line 1, byte 6 \(0xb0\): not UTF-8 text \(Windows-1252"):
        read_log(p, {**READER, "gyro_column": 1, "time_column": 0}, 100.0, "dps", 100)


def test_a_link_loop_and_a_data_dir_that_is_a_file_say_so(tmp_path):
    loop = tmp_path / "loop.csv"
    os.symlink(loop, loop)
    with pytest.raises(DataError, match="loop.csv: a symbolic link loop"):
        read_log(loop, READER, 100.0, "dps", 100)
    (tmp_path / "m.yaml").write_text(
        "name: m\nsensor: x\nsample_rate_hz: 100\ngyro_unit: dps\ndata_dir: f\n"
        "reader: {gyro_column: gz}\nconstant_rate_logs: [{rate_dps: 0, files: [a.csv]}]\n")
    (tmp_path / "f").write_text("x")
    schema = Path(__file__).resolve().parents[1] / "workflow/schemas/manifest.schema.yaml"
    with pytest.raises(DataError, match="data_dir .*f is a file, not a folder"):
        load_dataset_manifest(str(tmp_path / "m.yaml"), {}, schema)


def test_a_full_disk_is_one_line():
    try:
        try:
            raise OSError(errno.ENOSPC, "No space left on device", "results/x.npz")
        except OSError as inner:
            raise RuntimeError("while writing") from inner
    except RuntimeError as e:
        assert storage_error(e) == "results/x.npz: no space left on the device: free some space, then rerun"


@pytest.mark.slow
@pytest.mark.skipif(not REAL.is_dir(), reason="measured datasets not present")
@pytest.mark.parametrize("name", ["adis16405-static", "turntable-xinli"])
def test_no_warning_on_the_measured_datasets(name):
    root = Path(__file__).resolve().parents[1]
    m = load_dataset_manifest(str(root / f"config/datasets/{name}.yaml"), {"real": str(REAL)},
                              root / "workflow/schemas/manifest.schema.yaml")
    axes = m.get("axes", [m["axis"]])
    kinds = {}  # every constant-rate and long log, as the kinds the pipeline reads it as
    for log in log_table(m):
        if log["kind"] != "changing":
            kinds.setdefault(log["file"], []).append(log["kind"])
    for f, file_kinds in kinds.items():
        log = read_log(Path(m["data_dir"]) / f, m["reader"], m["sample_rate_hz"], m["gyro_unit"], 10,
                       axis=m["axis"], axes=axes)
        for kind in file_kinds:
            for y in [v for k, v in log.items() if k.startswith("rate_")]:
                assert checks.check_log(f, y, log["t_s"], m["sample_rate_hz"], m["gyro_unit"], kind,
                                        lambda k: f"sample {k}",
                                        despike_sigma=m.get("despike_sigma") or 0.0)["warnings"] == []


def test_the_tiny_runs_clean_logs_warn_of_nothing(tiny):
    from gyroakf.io.results import read_npz

    for p in sorted((tiny / "results/tiny-sim/ingest").glob("*.npz")):
        assert list(read_npz(p)["check_warnings"]) == [], p.name


def test_t_level_is_students_quantile():
    """The step test's level is Student's t quantile, as scipy.stats gives it."""
    from scipy.stats import t

    from gyroakf.io.checks import MAD_EFFICIENCY, t_level

    for alpha, tests, n in ((1e-4, 200, 200), (1e-4, 1, 3), (0.05, 10, 5000)):
        want = t.isf(alpha / (2 * tests), max(1.0, MAD_EFFICIENCY * n))
        assert abs(t_level(alpha, tests, n) - want) < 1e-9 * want


def test_characterize_checks_every_axis_and_names_it(tmp_path, capsys):
    """A stuck run on one axis of three is named with its axis (the others stay quiet)."""
    x = clean(8000, 0.0)
    x[1000:1500] = x[1000]
    p = tmp_path / "xyz.csv"
    pd.DataFrame({"t": np.arange(8000) / 100.0, "gx": x, "gy": clean(8000, 0.0), "gz": clean(8000, 0.0)}
                 ).to_csv(p, index=False)
    args = build_parser().parse_args(["characterize", "--input", str(p), "--gyro-column", "gx,gy,gz",
                                      "--time-column", "t", "--output-dir", str(tmp_path / "out"), "--quiet"])
    read_axes(args)
    told = [ln for ln in capsys.readouterr().err.splitlines() if ln.startswith("warning: ")]
    assert any(f"{p}: axis x:" in w and "stuck" in w for w in told), told
    assert not any("axis y:" in w or "axis z:" in w for w in told), told
