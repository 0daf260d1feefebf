"""Issue 31: the up-front check (gyroakf.io.preflight), outliers, short records, bounded memory,
content tracking, and the one-line errors that replaced tracebacks."""
import gzip
import os
import shutil
import subprocess
import sys
import textwrap
import zlib

import numpy as np
import pandas as pd
import pytest
import yaml

from gyroakf.cli.main import main
from gyroakf.common import schemas
from gyroakf.common.errors import DataError
from gyroakf.experiments import characterize
from gyroakf.io import preflight, quality
from gyroakf.io.readers import read_log, sample_place
from gyroakf.io.validation import check_finite, load_dataset_manifest, resolve_data_dir
from gyroakf.noise import allan_fit, ieee952

CFG = {"timeseries": {"d": 1, "max_ar_order": 10}, "experiments": {"burn_in_s": 1.0, "max_lag_s": 2.0},
       "allan": {"max_tau_fraction": 0.1}}
M = {"sample_rate_hz": 100, "min_samples": 100}


# ------------------------------------------------------------------ streaming scan
def test_scan_counts_rows_and_the_longest_line_across_chunks(tmp_path, monkeypatch):
    monkeypatch.setattr(preflight, "CHUNK_BYTES", 7)  # lines straddle chunk borders
    p = tmp_path / "a.csv"
    p.write_bytes(b"t,g\n0,1\n1,22222222222\n2,3")  # last line without a newline
    assert preflight.scan_text(p, 1) == {"bytes": 25, "rows": 4, "longest_line": 13}
    gz = tmp_path / "a.csv.gz"
    gz.write_bytes(gzip.compress(p.read_bytes()))
    assert preflight.scan_text(gz, 1)["rows"] == 4


def test_a_long_line_is_named_by_its_number(tmp_path, monkeypatch):
    monkeypatch.setattr(preflight, "MAX_LINE_BYTES", 10)
    monkeypatch.setattr(preflight, "CHUNK_BYTES", 5)
    p = tmp_path / "a.csv"
    p.write_bytes(b"t,g\n0,1\n1,1\n" + b"9" * 30 + b"\n2,2\n")
    with pytest.raises(DataError, match=r"a.csv: line 4: longer than"):
        preflight.scan_text(p, 1)


def _bomb(path, gigabytes: float):
    """A gzip of many identical members: a few MB that expand to ``gigabytes`` of text."""
    block = b"0.0,40.0\n" * (1 << 20)  # 9 MiB of rows
    c = zlib.compressobj(9, zlib.DEFLATED, 31)
    member = c.compress(block) + c.flush()
    with open(path, "wb") as f:
        for _ in range(int(gigabytes * 1e9 / len(block)) + 1):
            f.write(member)
    return path


def test_a_gzip_bomb_is_refused_within_seconds_and_little_memory(tmp_path):
    """A few MB that expand to 2 GB, refused once the limit (100 MB here: the default 1000 MB
    would take ten times the decompression to reach) is passed, in a chunk's memory."""
    bomb = _bomb(tmp_path / "bomb.csv.gz", 2.0)
    assert bomb.stat().st_size < 20e6
    code = textwrap.dedent(f"""
        import resource, sys, time
        from gyroakf.common.errors import DataError
        from gyroakf.io.readers import read_log
        base = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
        t = time.process_time()  # CPU, not wall: a loaded machine must not fail it
        try:
            read_log({str(bomb)!r}, {{"gyro_column": 1, "header": False, "max_mb": 100}}, 100.0, "dps", 100)
        except DataError as e:
            print(e)
        print(time.process_time() - t, (resource.getrusage(resource.RUSAGE_SELF).ru_maxrss - base) / 1024)
    """)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    msg, figures = out.strip().splitlines()
    seconds, added_mb = map(float, figures.split())
    assert msg == (f"{bomb}: more than 100 MB of text once decompressed (reader.max_mb): raise the "
                   "limit, or store the log as a .npy array (reader format npy, memory-mapped)")
    # the memory the refusal adds to the reader's imports (numpy, pandas: ~0.5 GB here)
    assert seconds < 30 and added_mb < 100, (seconds, added_mb)


# ------------------------------------------------------------------ samples each stage needs
def test_required_samples_name_the_binding_setting():
    need, why = max(preflight.required_samples("constant", M, CFG))
    assert (need, why) == (200, "min_samples after experiments.burn_in_s = 1 s")
    ar30 = {**CFG, "timeseries": {"d": 1, "max_ar_order": 30}}
    need, why = max(preflight.required_samples("constant", M, ar30))
    assert (need, why) == (301, "10 x timeseries.max_ar_order = 300 differenced samples after d = 1")
    auto = {**ar30, "timeseries": {"d": "auto", "max_ar_order": 30}}
    assert max(preflight.required_samples("constant", M, auto))[0] == 302
    few = {**M, "min_samples": 2}
    assert max(preflight.required_samples("long", few, CFG))[0] == 100 + 100  # burn-in + a decade of taus
    assert max(preflight.required_samples("changing", M, CFG))[0] == 100 + 400 + 100


def _manifest(tmp_path, rows, **extra):
    data = tmp_path / "data"
    data.mkdir(exist_ok=True)
    (data / "a.csv").write_text("t_s,rate_dps\n" + "".join(f"{k / 100:.2f},{40 + 0.01 * (k % 7):.2f}\n"
                                                            for k in range(rows)))
    m = {"name": "m", "sensor": "x", "sample_rate_hz": 100, "gyro_unit": "dps", "data_dir": str(data),
         "reader": {"gyro_column": "rate_dps", "time_column": "t_s"},
         "constant_rate_logs": [{"rate_dps": 40, "files": ["a.csv"]}], **extra}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(m))
    return load_dataset_manifest(tmp_path / "m.yaml", {}, schemas.SCHEMA_DIR / "manifest.schema.yaml")


def _cfg():
    return {k: schemas.defaults(k) for k in ("timeseries", "experiments", "allan")}


def test_a_log_of_exactly_min_samples_is_refused_up_front(tmp_path):
    m = _manifest(tmp_path, 100)
    cache = preflight.FactCache(tmp_path / "cache.json")
    with pytest.raises(DataError) as e:
        preflight.check_dataset(m, _cfg(), cache)
    assert str(e.value) == (f"{tmp_path / 'data' / 'a.csv'}: 100 samples, at least 200 needed (min_samples "
                            f"after experiments.burn_in_s = 1 s; listed in {tmp_path / 'm.yaml'})")


def test_a_time_window_counts_its_own_samples(tmp_path):
    m = _manifest(tmp_path, 3000)
    m["constant_rate_logs"][0]["files"] = [{"file": "a.csv", "t_start_s": 1.0, "t_end_s": 2.5}]
    with pytest.raises(DataError, match=r"a.csv: 150 samples in its time window, at least 200 needed"):
        preflight.check_dataset(m, _cfg(), preflight.FactCache(tmp_path / "cache.json"))


def test_window_counts_agree_with_ingest():
    from gyroakf.io.segments import window_mask

    n, fs = 250, 100.0
    for a in np.round(np.arange(0, 3, 0.03), 2):
        for b in np.round(np.arange(a + 0.01, 3.5, 0.13), 2):
            log = {"t_start_s": float(a), "t_end_s": float(b)}
            assert preflight._window_samples(n, log, fs) == window_mask(np.arange(n) / fs, a, b).sum(), (a, b)


def test_other_compressions_and_line_ends(tmp_path):
    import bz2

    rows = "t,g\n" + "".join(f"{k / 100:.2f},0.{k % 7}\n" for k in range(300))
    (tmp_path / "a.csv.bz2").write_bytes(bz2.compress(rows.encode()))
    assert preflight.scan_text(tmp_path / "a.csv.bz2", 1)["rows"] == 301
    (tmp_path / "mac.csv").write_bytes(rows.replace("\n", "\r").encode())
    assert preflight.scan_text(tmp_path / "mac.csv", 1)["rows"] == 301
    (tmp_path / "dos.csv").write_bytes(rows.replace("\n", "\r\n").encode())
    assert preflight.scan_text(tmp_path / "dos.csv", 1)["rows"] == 301
    (tmp_path / "a.csv.zip").write_bytes(b"PK")
    with pytest.raises(DataError, match=r"a.csv.zip: .zip compression is not read: compress the log"):
        preflight.scan_text(tmp_path / "a.csv.zip", 1)


def test_half_precision_arrays_are_refused_by_name(tmp_path):
    p = tmp_path / "a.npy"
    np.save(p, np.zeros(500, np.float16))
    with pytest.raises(DataError, match=r"a.npy: half-precision \(float16\) array"):
        read_log(p, {"format": "npy"}, 100.0, "dps", 100)
    big_endian = tmp_path / "b.npy"
    np.save(big_endian, np.arange(500, dtype=">f8"))
    assert read_log(big_endian, {"format": "npy"}, 100.0, "dps", 100)["rate_dps"].dtype.isnative


# ------------------------------------------------------------------ content, not mtime
def test_the_cache_reads_a_log_once_and_again_after_cp_p(tmp_path, monkeypatch):
    m = _manifest(tmp_path, 400)
    calls = []
    real = preflight.log_facts
    monkeypatch.setattr(preflight, "log_facts", lambda *a: calls.append(a) or real(*a))
    cache_file = tmp_path / "cache.json"
    cache = preflight.FactCache(cache_file)
    first = preflight.check_dataset(m, _cfg(), cache)["const_p40_0"]
    cache.save()
    assert preflight.check_dataset(m, _cfg(), preflight.FactCache(cache_file))["const_p40_0"] == first
    assert len(calls) == 1  # the second run read the saved facts, not the log
    log = tmp_path / "data" / "a.csv"
    old = log.stat()
    other = tmp_path / "new.csv"
    other.write_text(log.read_text().replace("40.01", "40.02"))
    os.utime(other, ns=(old.st_atime_ns, old.st_mtime_ns - 10**9))  # older than the original
    shutil.copy2(other, log)  # as cp -p: new content, an old mtime
    new = preflight.check_dataset(m, _cfg(), preflight.FactCache(cache_file))["const_p40_0"]
    assert len(calls) == 2 and new != first
    assert new == preflight.scan_text(log, 1, digest=True)["sha256"] == preflight.sha256(log)  # plain text


# ------------------------------------------------------------------ numbers and paths
@pytest.mark.parametrize("value,shown", [(float("nan"), "nan"), (float("inf"), "inf"),
                                         (-float("inf"), "-inf")])
def test_non_finite_numbers_are_refused_with_their_key(value, shown):
    with pytest.raises(DataError) as e:
        check_finite({"reader": {"time_tolerance": 0.2}, "constant_rate_logs": [{"rate_dps": value}]},
                     "m.yaml")
    assert str(e.value) == f"m.yaml: constant_rate_logs[0].rate_dps: {shown} is not a finite number"


def test_despike_sigma_nan_is_not_despiking_off(tmp_path):
    with pytest.raises(DataError, match=r"m.yaml: despike_sigma: nan is not a finite number"):
        _manifest(tmp_path, 400, despike_sigma=float("nan"))


def test_data_dir_home_relative_and_roots(tmp_path, monkeypatch):
    monkeypatch.setenv("HOME", str(tmp_path / "home"))
    assert resolve_data_dir("~/gyro", {}, "cfg/m.yaml") == str(tmp_path / "home" / "gyro")
    assert resolve_data_dir("logs/run1", {}, "cfg/sets/m.yaml") == "cfg/sets/logs/run1"
    assert resolve_data_dir("{real}/x", {"real": "../shared"}, "cfg/m.yaml") == "../shared/x"
    assert resolve_data_dir("/abs/x", {}, "cfg/m.yaml") == "/abs/x"
    with pytest.raises(DataError, match=r"m.yaml: data_dir '~nosuchuser_x/g': cannot expand '~'"):
        resolve_data_dir("~nosuchuser_x/g", {}, "m.yaml")


def test_a_units_row_after_the_header_is_skipped_and_lines_still_count(tmp_path):
    p = tmp_path / "a.csv"
    p.write_text("t,gz\ns,deg/s\n" + "".join(f"{k / 100:.2f},{0.1 * (k % 3)}\n" for k in range(200)))
    reader = {"gyro_column": "gz", "time_column": "t"}
    with pytest.raises(DataError, match=r"a.csv: line 2: non-numeric value 'deg/s' in gyro column"):
        read_log(p, reader, 100.0, "dps", 100)
    reader["skip_rows_after_header"] = 1
    assert read_log(p, reader, 100.0, "dps", 100)["rate_dps"].size == 200
    assert sample_place(reader, 0) == "line 3" and sample_place({"format": "npy"}, 5) == "sample 5"
    assert preflight.data_rows(preflight.scan_text(p, 1)["rows"], reader) == 200
    from gyroakf.io.manifest import check_manifest

    with pytest.raises(DataError, match=r"m.yaml: reader.skip_rows_after_header needs a header"):
        check_manifest({"constant_rate_logs": [{"rate_dps": 0, "files": ["a.csv"]}],
                        "reader": {"gyro_column": 1, "header": False, "skip_rows_after_header": 1}}, "m.yaml")


# ------------------------------------------------------------------ outliers
def test_a_lone_glitch_is_found_and_steps_are_not():
    rng = np.random.default_rng(3)
    y = 40 + 0.15 * rng.standard_normal(100_000)
    assert quality.spike_indices(y).size == 0  # Gaussian noise: none by chance
    y[5000], y[70_000] = 1000.0, 40.0 + 3.0  # 20 sigma of the differences
    assert list(quality.spike_indices(y)) == [5000, 70_000]
    step = np.r_[np.zeros(500), np.full(500, 90.0)] + 0.1 * rng.standard_normal(1000)
    assert quality.spike_indices(step).size == 0
    held = np.repeat(np.round(rng.standard_normal(3000), 2), 3)  # sample-and-hold at 3
    held[3000:3003] = 60.0  # a held glitch repeats too
    assert list(quality.spike_indices(held)) == [3000, 3001, 3002]
    burst = 40 + 0.15 * rng.standard_normal(10_000)
    burst[500:502] = 55.0
    assert list(quality.spike_indices(burst)) == [500, 501]
    clean = quality.set_aside(y, quality.spike_indices(y))
    assert clean[5000] == pytest.approx((y[4999] + y[5001]) / 2) and np.var(clean) < 0.03


@pytest.mark.parametrize("noise_lsb,offset_lsb", [(0.18, 0.0), (0.12, 0.2)])
def test_one_step_flicker_of_a_quantised_log_is_no_spike(noise_lsb, offset_lsb):
    lsb = 0.061  # deg/s: most differences are 0, the rest one step
    rng = np.random.default_rng(5)
    z = np.round((noise_lsb * lsb * rng.standard_normal(100_000) + offset_lsb * lsb) / lsb) * lsb
    assert quality.spike_indices(z).size == 0


def test_a_huge_glitch_is_not_blamed_on_quantisation():
    rng = np.random.default_rng(4)
    y = np.round(40 + 0.15 * rng.standard_normal(6000), 4)
    y[3000] = 1e6
    raw = quality.quality_warnings(quality.quality_row(np.arange(6000) / 100, y, 100.0), "a.csv")
    assert any("quantised in steps of" in w for w in raw)  # what the glitch did before
    clean = quality.set_aside(y, quality.spike_indices(y))
    assert quality.quality_warnings(quality.quality_row(np.arange(6000) / 100, clean, 100.0), "a.csv") == []
    assert abs(clean.mean() - 40) < 0.01


# ------------------------------------------------------------------ short records
def test_ten_seconds_of_white_noise_give_a_bound_on_b_not_a_value():
    y = 0.1 * np.random.default_rng(0).standard_normal(1000)
    r = characterize.series_noise(y, 100.0)
    b, adev_min = r["ieee952"]["B"], r["ieee952"]["ADEV_min"]
    assert b["status"] == "upper bound" and b["lo"] == 0 and b["hi"] >= b["value"] > 0
    assert adev_min["status"] == "upper bound"
    assert r["ieee952"]["N"]["status"] == "read"
    notes = characterize.short_record_notes(r, 100.0)
    span = 10 ** (4 / 15)  # min_points taus at 15 per decade
    assert notes[0] == (f"B <= {b['value']:.3g} deg/h is an upper bound (the ADEV still falls at the longest "
                        f"tau read, 1 s: its floor needs a record of at least {span / 0.1:.3g} s; the "
                        "record is 10 s)")
    assert any(n.startswith("K not resolved (0 tau(s) of slope +1/2 past the ADEV minimum at 1 s): reading "
                            f"it needs a record of at least {span / 0.1:.3g} s") for n in notes)


def test_a_vibration_hump_is_no_floor():
    rng = np.random.default_rng(2)
    t = np.arange(6000) / 100
    y = 0.1 * rng.standard_normal(6000) + 0.05 * np.sin(2 * np.pi * 2 * t)  # flat-topped hump, then falls
    b = characterize.series_noise(y, 100.0, {"bootstrap_replicas": 5})["ieee952"]["B"]
    assert b["status"] == "upper bound"


def test_a_record_that_shows_the_floor_reads_b():
    fs, n = 100.0, 360_000
    y = allan_fit.synthesize(n, fs, {"N": 0.1, "B": 20.0, "K": 2.0}, np.random.default_rng(2))  # flat 1-700 s
    r = characterize.series_noise(y, fs, {"bootstrap_replicas": 5})
    assert r["ieee952"]["B"]["status"] == "read" and r["ieee952"]["N"]["status"] == "read"
    assert not [s for s in characterize.short_record_notes(r, fs) if s.startswith("B")]


def test_a_slope_region_below_min_points_is_not_a_reading():
    taus = np.geomspace(0.01, 100, 61)
    dev = np.where(taus < 0.1, 0.001 / taus, 0.01 / np.sqrt(taus / 0.1))  # Q, then white noise
    a = {"tau_s": taus, "adev_dps": dev, "lo_dps": dev * 0.9, "hi_dps": dev * 1.1, "edf": np.full(61, 100.0)}
    p = ieee952.noise_terms(a, min_points=1)["Q"]["points"]
    assert p >= 2
    assert ieee952.noise_terms(a, min_points=p)["Q"]["status"] == "read"
    q = ieee952.noise_terms(a, min_points=p + 1)["Q"]
    assert q["status"] == "not resolved" and np.isnan(q["value"])


# ------------------------------------------------------------------ CLI: one line, not a traceback
def _constant_log(tmp_path):
    p = tmp_path / "flat.csv"
    pd.DataFrame({"t": np.arange(3000) / 100.0, "gz": np.full(3000, 0.5)}).to_csv(p, index=False)
    return p


def test_filter_on_a_constant_log(tmp_path, models, capsys):
    assert main(["filter", "--models", str(models), "--input", str(_constant_log(tmp_path)), "--output",
                 str(tmp_path / "out.csv"), "--gyro-column", "gz", "--time-column", "t"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.endswith("flat.csv: the gyro column is constant: no noise to filter; is it the right column?")
    assert len(err.splitlines()) == 1 and not (tmp_path / "out.csv").exists()


def test_characterize_on_a_constant_log(tmp_path, capsys):
    assert main(["characterize", "--input", str(_constant_log(tmp_path)), "--gyro-column", "gz",
                 "--time-column", "t", "--fs", "100", "--output-dir", str(tmp_path / "out")]) == 1
    err = capsys.readouterr().err.strip()
    assert err.endswith("flat.csv: axis z is constant (0.5 deg/s in all 3000 samples): no noise to "
                        "characterise; is the gyro column right?")
    assert not (tmp_path / "out").exists()


def test_characterize_into_a_folder_that_cannot_be_made(tmp_path, capsys):
    rng = np.random.default_rng(1)
    p = tmp_path / "log.csv"
    pd.DataFrame({"t": np.arange(3000) / 100.0, "gz": 0.1 * rng.standard_normal(3000)}).to_csv(p, index=False)
    (tmp_path / "afile").write_text("")
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--time-column", "t",
                 "--fs", "100",
                 "--output-dir", str(tmp_path / "afile" / "out"), "--bootstrap-replicas", "5",
                 "--noise-model", "WN+RW", "--gmwm-replicas", "5"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.endswith("afile/out: cannot create the output folder (Not a directory)")
    assert len(err.splitlines()) == 1


def test_characterize_into_a_read_only_folder(tmp_path, capsys, monkeypatch):
    import gyroakf.cli.characterize as cli

    rng = np.random.default_rng(1)
    p = tmp_path / "log.csv"
    pd.DataFrame({"t": np.arange(3000) / 100.0, "gz": 0.1 * rng.standard_normal(3000)}).to_csv(p, index=False)
    (tmp_path / "ro").mkdir()
    monkeypatch.setattr(cli.os, "access", lambda path, mode: False)  # as root, chmod 555 stops nothing
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--time-column", "t",
                 "--fs", "100", "--output-dir", str(tmp_path / "ro"), "--bootstrap-replicas", "5",
                 "--noise-model", "WN+RW", "--gmwm-replicas", "5"]) == 1
    assert capsys.readouterr().err.strip().endswith("ro: the output folder is not writable")
    assert not list((tmp_path / "ro").iterdir())


def test_characterize_warns_that_a_short_record_bounds_b(tmp_path, capsys):
    p = tmp_path / "log.csv"
    y = 0.1 * np.random.default_rng(0).standard_normal(1000)
    pd.DataFrame({"t": np.arange(1000) / 100.0, "gz": y}).to_csv(p, index=False)
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--time-column", "t",
                 "--fs", "100",
                 "--output-dir", str(tmp_path / "out"), "--bootstrap-replicas", "5",
                 "--noise-model", "WN+RW", "--gmwm-replicas", "5"]) == 0
    err = capsys.readouterr().err
    assert "warning: " in err and "axis z: B <= " in err and "is an upper bound" in err
    terms = pd.read_csv(tmp_path / "out" / "noise_terms.csv").query("method == 'ieee952'").set_index("term")
    assert terms.loc["B", "status"] == "upper bound" and terms.loc["N", "status"] == "read"



@pytest.mark.parametrize("reader,changing,message", [
    ({"gyro_column": "g", "time_column": "g"}, [],
     "m.yaml: reader.time_column is the column 'g' of reader.gyro_column: time and each gyro axis need a "
     "column of their own"),
    ({"gyro_column": ["gx", "gy", "gx"]}, [],
     "m.yaml: reader.gyro_column[2] is the column 'gx' of reader.gyro_column[0]"),
    ({"gyro_column": "g", "time_column": "t"}, [{"file": "b.csv", "reference_column": "t"}],
     "m.yaml: changing_rate_logs[0].reference_column is the column 't' of reader.time_column: the "
     "reference must be a column of its own"),
])
def test_columns_that_contradict_each_other(reader, changing, message):
    from gyroakf.io.manifest import check_manifest

    m = {"constant_rate_logs": [{"rate_dps": 0, "files": ["a.csv"]}], "reader": reader,
         "changing_rate_logs": changing,
         "axes": ["x", "y", "z"] if isinstance(reader["gyro_column"], list) else ["z"]}
    with pytest.raises(DataError) as e:
        check_manifest(m, "m.yaml")
    assert str(e.value).startswith(message)


def test_the_corners_of_a_rebuilt_profile_are_no_spikes():
    """A profile rebuilt from commanded rate and angle turns its corners at once; the table
    turns them smoothly, so the residual jumps in and out there as a glitch would."""
    fs = 10.0
    t = np.arange(400) / fs
    knots = ([2, 3, 30, 31], [0, 120, 120, 0])
    ref = np.interp(t, *knots)
    table = np.convolve(np.interp(t, *knots), np.ones(3) / 3, mode="same")  # a rounded corner
    gyro = table + 0.05 * np.random.default_rng(8).standard_normal(t.size)
    gyro[200] += 5.0  # a real glitch in the hold
    corners = quality.near_corners(ref)
    assert corners[[20, 30, 300, 310]].all() and not corners[200]
    found = quality.spike_indices(gyro - ref)
    assert 200 in found and (corners[found]).any()  # the corners read as spikes ...
    assert list(quality.spike_indices(gyro - ref, keep_out=corners)) == [200]  # ... unless kept out


def test_a_bags_content_is_checked_up_front(tmp_path):
    """A ROS bag has no sample count without reading it: its content check (stamps against
    the manifest's rate, length) is its up-front check, so a bad bag stops the dry run."""
    from test_io import write_imu_bag

    from gyroakf.io.readers import read_log

    data = tmp_path / "data"
    data.mkdir()
    write_imu_bag(data / "imu_ros2", ros1=False, n=4000, fs=50.0)
    m = {"name": "m", "sensor": "x", "sample_rate_hz": 100, "gyro_unit": "rps", "data_dir": str(data),
         "reader": {"format": "rosbag", "topic": "/imu/data"}, "axis": "z",
         "long_logs": [{"rate_dps": 0, "file": "imu_ros2"}]}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(m))
    m = load_dataset_manifest(tmp_path / "m.yaml", {}, schemas.SCHEMA_DIR / "manifest.schema.yaml")
    with pytest.raises(DataError, match=r"imu_ros2.*listed in"):
        preflight.check_dataset(m, _cfg(), preflight.FactCache(tmp_path / "cache.json"), read_log)
    m["sample_rate_hz"] = 50
    preflight.check_dataset(m, _cfg(), preflight.FactCache(tmp_path / "cache.json"), read_log)


def test_a_bag_too_short_for_its_stages_is_refused_up_front(tmp_path):
    """A bag's length, known once its content is read, meets its stages' need up front."""
    from test_io import write_imu_bag

    from gyroakf.io.readers import read_log

    data = tmp_path / "data"
    data.mkdir()
    write_imu_bag(data / "imu_ros2", ros1=False, n=150, fs=100.0)
    m = {"name": "m", "sensor": "x", "sample_rate_hz": 100, "gyro_unit": "rps", "data_dir": str(data),
         "reader": {"format": "rosbag", "topic": "/imu/data"}, "axis": "z", "min_samples": 100,
         "long_logs": [{"rate_dps": 0, "file": "imu_ros2"}]}
    (tmp_path / "m.yaml").write_text(yaml.safe_dump(m))
    m = load_dataset_manifest(tmp_path / "m.yaml", {}, schemas.SCHEMA_DIR / "manifest.schema.yaml")
    cache = preflight.FactCache(tmp_path / "cache.json")
    for _ in range(2):  # read, then its count remembered in the cache: refused both times
        try:
            with pytest.raises(DataError, match=r"imu_ros2: 150 samples, at least \d+ needed .*listed in"):
                preflight.check_dataset(m, _cfg(), cache, read_log)
        finally:
            cache.save()
        cache = preflight.FactCache(tmp_path / "cache.json")
