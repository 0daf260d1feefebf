"""Issue 15's bad-input battery (config, manifests, the filter CLI).

Every case asserts the message (one line, naming the file and the key or line), that
nothing is left half-written, and that every input's hash is unchanged. The functions the
pipeline and the CLI call are called directly; test_badinput_workflow.py checks the
wiring through Snakemake for a few of them.
"""
import copy
import hashlib
import os
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from guards import hang_guard

from gyroakf.cli.main import main
from gyroakf.common.errors import DataError, short_repr, shorten
from gyroakf.io.results import write_json
from gyroakf.io.validation import check_no_shared_values, check_schema, load_dataset_manifest

ROOT = Path(__file__).resolve().parents[1]
SCHEMAS = ROOT / "workflow" / "schemas"
ROOTS = {"real": "/nonexistent/real"}


def digests(*dirs) -> dict:
    return {str(p): hashlib.sha256(p.read_bytes()).hexdigest()
            for d in dirs for p in sorted(Path(d).rglob("*")) if p.is_file()}


@contextmanager
def untouched(*dirs):
    """No file in ``dirs`` changes, and none appears (no output, no temporary)."""
    before = digests(*dirs)
    yield
    assert digests(*dirs) == before


def one_line(msg: str, *names) -> str:
    assert msg and "\n" not in msg.strip(), msg
    assert len(msg) < 400, msg
    for n in names:
        assert str(n) in msg, (n, msg)
    return msg


# ------------------------------------------------------------------ config and manifests
def measured(tmp_path):
    tmp_path.mkdir(parents=True, exist_ok=True)
    """A small measured dataset: two logs and a manifest dict that loads."""
    data = tmp_path / "data"
    data.mkdir()
    for name, rate in (("a.csv", 40), ("b.csv", 0)):
        (data / name).write_text("t_s,rate_dps\n" + "".join(
            f"{k / 100:.2f},{rate + 0.01 * (k % 7):.3f}\n" for k in range(300)))
    m = {"name": "m", "sensor": "x", "sample_rate_hz": 100, "gyro_unit": "dps", "data_dir": str(data),
         "reader": {"gyro_column": "rate_dps", "time_column": "t_s"},
         "constant_rate_logs": [{"rate_dps": 40, "files": ["a.csv"]}, {"rate_dps": 0, "files": ["b.csv"]}]}
    return data, m


def write(tmp_path, manifest):
    p = tmp_path / "m.yaml"
    p.write_text(manifest if isinstance(manifest, str) else yaml.safe_dump(manifest))
    return p


def load(tmp_path, manifest, roots=ROOTS):
    return load_dataset_manifest(write(tmp_path, manifest), roots, SCHEMAS / "manifest.schema.yaml"), None


def manifest_error(tmp_path, edit, roots=ROOTS):
    data, m = measured(tmp_path)
    text = edit(m)
    p = write(tmp_path, text if isinstance(text, str) else m)
    with untouched(tmp_path), pytest.raises(DataError) as e:
        load_dataset_manifest(p, roots, SCHEMAS / "manifest.schema.yaml")
    return str(e.value)


def test_good_manifest_loads_with_defaults(tmp_path):
    data, m = measured(tmp_path)
    out, _ = load(tmp_path, m)
    assert out["reader"]["delimiter"] == "," and out["min_samples"] == 100
    assert out["changing_rate_logs"] == [] and out["data_dir"] == str(data)


def _set(key, value):
    def edit(m):
        m[key] = value
    return edit


def _bomb(levels=9):
    """About 700 bytes of nested anchors that expand to 9**levels strings."""
    lines = ['a0: &a0 ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    lines += [f"a{k}: &a{k} [" + ",".join([f"*a{k - 1}"] * 9) + "]" for k in range(1, levels)]
    return "\n".join(lines)


def _bomb_manifest(m):
    return yaml.safe_dump(m) + "x_bomb:\n" + "\n".join("  " + ln for ln in _bomb().splitlines()) + "\n"


def _duplicate_key(m):
    return yaml.safe_dump(m) + "constant_rate_logs: [{rate_dps: 40, files: [a.csv]}]\n"


def _data_dir(value):
    def edit(m):
        m["data_dir"] = value
    return edit


def _file_is_dir(m):
    (Path(m["data_dir"]) / "sub.csv").mkdir()
    m["constant_rate_logs"][0]["files"] = ["sub.csv"]


@pytest.mark.parametrize("edit,names", [
    (_bomb_manifest, ["m.yaml", "line ", "YAML alias *a0: aliases are not allowed"]),
    (_duplicate_key, ["m.yaml", "line ", "key 'constant_rate_logs' appears twice"]),
    (_set("sample_rate_hz", 0), ["m.yaml: sample_rate_hz: 0 is out of range (allowed: a number > 0)"]),
    (_set("gyro_unit", "rpm"), ["m.yaml: gyro_unit: 'rpm' is not one of 'dps', 'rps'"]),
    (_set("reader", {"gyro_column": -1}), ["m.yaml: reader.gyro_column: -1 is none of: a string | "
                                           "an integer >= 0"]),
    (_set("changing_rate_logs", [{"file": "a.csv"}]),
     ["m.yaml: changing_rate_logs[0]: ", "is none of: with reference_column | with reference_profile"]),
    (_set("changing_rate_logs", [{"file": "a.csv", "reference_column": "w",
                                  "reference_profile": {"rate_dps": 40, "angle_deg": 3600}}]),
     ["m.yaml: changing_rate_logs[0]: ", "matches more than one of: with reference_column | with "
      "reference_profile"]),
    (_set("constant_rate_logs", [{"rate_dps": 40, "files": []}]),
     ["m.yaml: constant_rate_logs[0].files: [] has 0 items, fewer than 1"]),
    (_set("name", "x" * 500_000), ["m.yaml: name: 'xxxxx", "characters)", "more than 100"]),
    (_set("sensor", ["y" * 500_000]), ["m.yaml: sensor: ", "is not a string"]),
    (_set("sensor", "y" * 2_000_000), ["m.yaml: manifest is 2000", "bytes, more than 1000000"]),
    (_data_dir("{realdata}/gyro"), ["m.yaml: data_dir '{realdata}/gyro': unknown root {realdata} "
                                    "(defined in the config's data_roots: {real}"]),
    (_data_dir("/data/run{2024}"), ["m.yaml: data_dir '/data/run{2024}': unknown root {2024} ",
                                    "write {{ and }} for a literal brace"]),
    (_data_dir("/data/run{"), ["m.yaml: data_dir '/data/run{': Single '{'"]),
    (_file_is_dir, ["sub.csv: is a directory, not a log file (listed in ", "m.yaml"]),
], ids=["alias bomb", "repeated key", "sample_rate_hz 0", "enum", "column index", "oneOf", "oneOf twice",
        "empty files", "long name", "long value", "2 MB manifest", "unknown root", "run{2024}", "lone brace",
        "log is a directory"])
def test_manifest_errors(tmp_path, edit, names):
    with hang_guard(60):  # an expanded alias bomb would never finish
        one_line(manifest_error(tmp_path, edit), *names)


def test_literal_braces_in_data_dir(tmp_path):
    data, m = measured(tmp_path)
    odd = tmp_path / "run{2024}"
    data.rename(odd)
    m["data_dir"] = str(odd).replace("{", "{{").replace("}", "}}")
    out, _ = load(tmp_path, m)
    assert out["data_dir"] == str(odd)
    m["data_dir"] = "{real}"
    out, _ = load(tmp_path, m, {"real": str(odd)})
    assert out["data_dir"] == str(odd)


def test_manifest_is_a_directory_or_missing(tmp_path):
    (tmp_path / "d.yaml").mkdir()
    for p, what in ((tmp_path / "d.yaml", "is a directory"), (tmp_path / "no.yaml", "manifest not found")):
        with pytest.raises(DataError) as e:
            load_dataset_manifest(p, ROOTS, SCHEMAS / "manifest.schema.yaml")
        one_line(str(e.value), p, what)


def test_python_tag_in_manifest_is_refused(tmp_path):
    msg = manifest_error(tmp_path, lambda m: yaml.safe_dump(m) + "x: !!python/object/apply:os.system [ls]\n")
    one_line(msg, "m.yaml", "line ", "not valid YAML", "python/object")


CONFIG_SCHEMA = SCHEMAS / "config.schema.yaml"


@pytest.mark.parametrize("config,message", [
    ({"datasets": []},
     "config.yaml: datasets: [] has 0 items, fewer than 1 (allowed: a list of at least 1 item)"),
    ({"datasets": ["a.yaml"], "timeseries": {"max_ar_order": "ten"}},
     "config.yaml: timeseries.max_ar_order: 'ten' is not an integer (allowed: an integer >= 1 and <= 30)"),
    ({"datasets": ["a.yaml"], "timeseries": {"ar_order": "ten"}},
     "config.yaml: timeseries.ar_order: 'ten' is none of: an integer >= 1 and <= 30 | 'aic' or 'bic'"),
    ({"datasets": ["a.yaml"], "timeseries": {"d": 3}},
     "config.yaml: timeseries.d: 3 is none of: an integer >= 0 and <= 2 | 'auto'"),
    ({"datasets": ["a.yaml"], "filter": {"model_sources": ["fited"]}},
     "config.yaml: filter.model_sources[0]: 'fited' is not one of 'fitted', 'paper', 'gmwm'"),
    ({"datasets": ["a.yaml"], "filtr": {}},
     "config.yaml: Additional properties are not allowed ('filtr' was"),
], ids=["datasets []", "max_ar_order ten", "ar_order ten", "d 3", "enum in a list", "unknown key"])
def test_config_errors(config, message):
    with pytest.raises(DataError) as e:
        check_schema(copy.deepcopy(config), CONFIG_SCHEMA, "config.yaml")
    assert one_line(str(e.value)).startswith(message), str(e.value)


def test_config_alias_bomb_is_refused_quickly():
    config = yaml.safe_load("datasets: [a.yaml]\n" + _bomb(12))
    with hang_guard(60), pytest.raises(DataError) as e:
        check_no_shared_values(config, "config.yaml")
    one_line(str(e.value), "config.yaml: a", "a YAML alias repeats an earlier value")


def test_messages_shorten_values():
    assert len(shorten("x" * 2_000_000)) < 90 and "2000000 characters" in shorten("x" * 2_000_000)
    bomb = yaml.safe_load(_bomb(12))
    assert len(short_repr(bomb)) < 90  # bounded, without expanding 9**12 strings


# ------------------------------------------------------------------ the filter CLI
def gyro_log(path, fs=100.0, time_column=True, n=1500):
    rng = np.random.default_rng(1)
    cols = {"t": np.arange(n) / fs} if time_column else {}
    cols["gz"] = 40 + rng.normal(0, 0.16, n)
    path.parent.mkdir(parents=True, exist_ok=True)
    pd.DataFrame(cols).to_csv(path, index=False)
    return path


def cli_error(capsys, tmp_path, *args):
    """Run the CLI expecting exit 1: nothing in tmp_path changes, one line on stderr."""
    with untouched(tmp_path):
        assert main(["filter", *map(str, args)]) == 1
    err = capsys.readouterr().err
    assert err.startswith("error: ")
    return one_line(err)


@pytest.mark.parametrize("link", ["same", "symlink", "hardlink", "dotted"])
def test_output_over_the_input_is_refused(tmp_path, models, capsys, link):
    src = gyro_log(tmp_path / "in" / "imu.csv")
    out = {"same": src, "dotted": tmp_path / "in" / ".." / "in" / "imu.csv",
           "symlink": tmp_path / "in" / "link.csv", "hardlink": tmp_path / "in" / "hard.csv"}[link]
    if link == "symlink":
        out.symlink_to(src)
    elif link == "hardlink":
        os.link(src, out)
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output", out,
                    "--gyro-column", "gz", "--time-column", "t")
    assert "refusing to write over an input" in msg and str(src) in msg
    assert ("is a link to the input" in msg) == (link in ("symlink", "hardlink"))


def test_output_over_a_model_file_is_refused(tmp_path, models, capsys):
    src = gyro_log(tmp_path / "imu.csv")
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output",
                    models / "variance_model.json", "--gyro-column", "gz", "--time-column", "t")
    assert "refusing to write over an input" in msg


def test_output_is_a_directory(tmp_path, models, capsys):
    src = gyro_log(tmp_path / "imu.csv")
    (tmp_path / "out").mkdir()
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output", tmp_path / "out",
                    "--gyro-column", "gz", "--time-column", "t")
    assert f"{tmp_path / 'out'}: --output is a directory" in msg


def test_sample_rate_must_be_stated_without_a_time_column(tmp_path, models, capsys):
    src = gyro_log(tmp_path / "imu10.csv", fs=10.0, time_column=False)
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output",
                    tmp_path / "f.csv", "--gyro-column", "gz")
    assert (f"{src}: no time column, so the sample rate must be stated: add --fs "
            "(the model is for 100 Hz)") in msg
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output",
                    tmp_path / "f.csv", "--gyro-column", "gz", "--fs", "10")
    assert f"{src}: sample rate 10 Hz does not match the model's 100 Hz" in msg


def test_time_column_at_another_rate_than_the_model(tmp_path, models, capsys):
    src = gyro_log(tmp_path / "imu10.csv", fs=10.0)
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output",
                    tmp_path / "f.csv", "--gyro-column", "gz", "--time-column", "t")
    assert f"{src}: time steps are 0.1 s (10 Hz) but the sample rate is 100 Hz" in msg


def test_models_is_a_file(tmp_path, models, capsys):
    src = gyro_log(tmp_path / "imu.csv")
    msg = cli_error(capsys, tmp_path, "--models", models / "arima_model.json", "--input", src,
                    "--output", tmp_path / "f.csv", "--gyro-column", "gz", "--time-column", "t")
    assert "arima_model.json: --models is a file, not a folder: give results/<dataset>/models" in msg


def test_truncated_model_json(tmp_path, models, capsys):
    p = models / "variance_model.json"
    p.write_text(p.read_text()[:40])
    src = gyro_log(tmp_path / "imu.csv")
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output", tmp_path / "f.csv",
                    "--gyro-column", "gz", "--time-column", "t")
    assert f"{p}: line " in msg and "not valid JSON" in msg and "rerun the pipeline" in msg


def test_model_json_without_its_keys(tmp_path, models, capsys):
    write_json(models / "arima_model.json", {"sample_rate_hz": 100.0})
    src = gyro_log(tmp_path / "imu.csv")
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output", tmp_path / "f.csv",
                    "--gyro-column", "gz", "--time-column", "t")
    assert f"{models}: model files lack or garble 'arima'" in msg


def test_euroc_header_suggests_the_euroc_format(tmp_path, models, capsys):
    src = tmp_path / "data.csv"
    src.write_text("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1]\n"
                   + "".join(f"{1403636579758555392 + k * 10_000_000},0.01,0.02,0.7\n" for k in range(50)))
    msg = cli_error(capsys, tmp_path, "--models", models, "--input", src, "--output", tmp_path / "f.csv",
                    "--time-column", "#timestamp [ns]", "--time-tick", "1e-9")
    assert f"{src}: no gyro column 'rate_dps'" in msg and "use --format euroc" in msg


def test_every_option_has_help_and_its_default(capsys):
    from gyroakf.cli.main import build_parser

    with pytest.raises(SystemExit):
        main(["filter", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    sub = next(a for a in build_parser()._actions if a.dest == "command").choices["filter"]
    options = [a for a in sub._actions if a.option_strings and a.dest != "help"]
    assert all(a.help for a in options)
    assert text.count("(default: ") + text.count("(required)") == len(options) > 10


@pytest.mark.parametrize("bad", ["0", "-1", "nan", "fast"])
def test_fs_and_time_tick_must_be_positive_numbers(tmp_path, models, capsys, bad):
    with pytest.raises(SystemExit):
        main(["filter", "--models", str(models), "--input", "x", "--output", "y", "--fs", bad])
    assert "--fs" in capsys.readouterr().err


# ------------------------------------------------------------------ kill -9 during a write
def test_temporary_of_a_killed_writer_is_removed(tmp_path):
    """kill -9 mid-write leaves the hidden temporary; the next write of that file, or the
    pipeline's start-up sweep, removes it; a live writer's temporary is left alone."""
    import signal
    import subprocess
    import sys

    from gyroakf.io.results import atomic_path, remove_orphaned_temporaries, write_text

    out = tmp_path / "tables" / "t.csv"
    code = ("import sys, time\nfrom gyroakf.io.results import atomic_path\n"
            f"with atomic_path({str(out)!r}, '.csv') as tmp:\n"
            "    open(tmp, 'w').write('partial')\n    print('ready', flush=True)\n    time.sleep(60)\n")
    for sweep in (False, True):
        p = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
        assert p.stdout.readline().strip() == "ready"
        os.kill(p.pid, signal.SIGKILL)
        p.wait()
        stale = list(out.parent.glob(".t.csv.tmp~*"))
        assert len(stale) == 1
        assert out.read_text() == "done\n" if sweep else not out.exists()  # never half-written
        with atomic_path(tmp_path / "tables" / "other.csv", ".csv") as live:
            if sweep:
                assert remove_orphaned_temporaries(tmp_path) == stale
                assert Path(live).exists()
            else:
                write_text(out, "done\n")
                assert out.read_text() == "done\n"
        assert not stale[0].exists()
    assert sorted(p.name for p in out.parent.iterdir()) == ["other.csv", "t.csv"]


def test_makefile_and_readme_say_what_to_do_after_a_kill():
    make = (ROOT / "Makefile").read_text()
    assert "\nunlock: " in make and "\tsnakemake --unlock" in make
    readme = " ".join((ROOT / "README.md").read_text().split())
    assert "make unlock" in readme and "LockException" in readme


# ------------------------------------------------------------------ logs (the readers)
READER = {"delimiter": ",", "header": True, "gyro_column": "rate_dps", "time_column": "t_s",
          "time_tick_s": 1.0, "time_tolerance": 0.2}


def rows(n=1500, rate=40.0, fs=100.0, seed=2):
    rng = np.random.default_rng(seed)
    return [f"{k / fs:.2f},{rate + rng.normal(0, 0.14):.4f}" for k in range(n)]


def read(path, reader=READER, **kw):
    from gyroakf.io.readers import read_log

    return read_log(path, reader, kw.pop("fs_hz", 100.0), kw.pop("gyro_unit", "dps"), 100, **kw)


def log_error(tmp_path, name, content, reader=READER, **kw):
    p = tmp_path / name
    (p.write_bytes if isinstance(content, bytes) else p.write_text)(content)
    with untouched(tmp_path), pytest.raises(DataError) as e:
        read(p, reader, **kw)
    return one_line(str(e.value), p)


@pytest.mark.parametrize("newline", ["", "\n"])
def test_last_row_cut_mid_write_is_dropped_with_a_warning(tmp_path, caplog, newline):
    good = rows()
    p = tmp_path / "p40.csv"
    p.write_text("t_s,rate_dps\n" + "\n".join(good[:-1] + ["14.99,4"]) + newline)
    with untouched(tmp_path):
        out = read(p)
    assert out["rate_dps"].size == 1499
    assert np.var(out["rate_dps"]) == pytest.approx(np.var([float(r.split(",")[1]) for r in good[:-1]]))
    warning = one_line(caplog.records[-1].getMessage(), p, "line 1501: last row looks cut mid-write",
                       "gyro 4 far outside the preceding samples", "dropped")
    assert caplog.records[-1].levelname == "WARNING", warning


@pytest.mark.parametrize("last", ["14.99,", "14.9", "1", "14.99,-"])
def test_last_row_cut_in_other_places(tmp_path, caplog, last):
    p = tmp_path / "p40.csv"
    p.write_text("t_s,rate_dps\n" + "\n".join(rows()[:-1] + [last]))
    assert read(p)["rate_dps"].size == 1499
    one_line(caplog.records[-1].getMessage(), p, "line 1501: last row looks cut mid-write")


def test_a_damaged_row_before_the_last_is_still_an_error(tmp_path):
    r = rows()
    r[700] = "7.00,4"  # a plausible number: read as data (despiking is the manifest's choice)
    r[701] = "7.01,"
    msg = log_error(tmp_path, "p40.csv", "t_s,rate_dps\n" + "\n".join(r) + "\n")
    assert "line 703: missing value in gyro column" in msg


def test_gzip_header_then_garbage(tmp_path):
    import gzip

    data = gzip.compress(("t_s,rate_dps\n" + "\n".join(rows())).encode())[:20] + b"\x13garbage" * 50
    msg = log_error(tmp_path, "p40.csv.gz", data)
    assert "damaged or truncated compressed file" in msg


def test_truncated_gzip(tmp_path):
    import gzip

    data = gzip.compress(("t_s,rate_dps\n" + "\n".join(rows()) + "\n").encode())
    msg = log_error(tmp_path, "p40.csv.gz", data[: len(data) // 2])
    assert "damaged or truncated compressed file" in msg


def test_decimal_commas(tmp_path):
    text = "t_s,rate_dps\n" + "\n".join(r.replace(",", ";").replace(".", ",") for r in rows()) + "\n"
    comma = "t_s,rate_dps\n" + "\n".join(r.replace(",", ";").replace(".", ",").replace(";", ",")
                                         for r in rows()) + "\n"
    msg = log_error(tmp_path, "a.csv", comma)
    assert "line 2: 4 fields where the header has 2" in msg and "decimal commas?" in msg
    msg = log_error(tmp_path, "b.csv", text.replace("t_s,rate_dps", "t_s;rate_dps"),
                    {**READER, "delimiter": ";"})
    assert "line 2: decimal comma in '40," in msg and "set reader decimal: ','" in msg
    p = tmp_path / "c.csv"
    p.write_text(text.replace("t_s,rate_dps", "t_s;rate_dps"))
    out = read(p, {**READER, "delimiter": ";", "decimal": ","})
    assert out["rate_dps"].size == 1500 and abs(out["rate_dps"].mean() - 40) < 0.05


def test_trailing_comma_on_data_rows(tmp_path):
    msg = log_error(tmp_path, "a.csv", "t_s,rate_dps\n" + "\n".join(r + "," for r in rows()) + "\n")
    assert "line 2: 3 fields where the header has 2: a trailing ',' ends each row" in msg


def test_semicolon_file_read_with_commas(tmp_path):
    msg = log_error(tmp_path, "a.csv", "t_s;rate_dps\n" + "\n".join(r.replace(",", ";") for r in rows()))
    assert "no gyro column 'rate_dps' (columns: t_s;rate_dps); the header looks delimited by ';'" in msg


def test_log_path_is_a_directory(tmp_path):
    (tmp_path / "p40.csv").mkdir()
    for fmt in ("delimited", "npy"):
        with pytest.raises(DataError) as e:
            read(tmp_path / "p40.csv", {**READER, "format": fmt})
        one_line(str(e.value), tmp_path / "p40.csv", "is a directory, not a log file")


def test_euroc_timestamps_written_as_6e(tmp_path):
    head = "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1]\n"
    body = "".join(f"{1403636579758555392 + k * 5_000_000:.6e},0.01,0.02,{0.7 + 0.001 * (k % 5)}\n"
                   for k in range(400))
    msg = log_error(tmp_path, "data.csv", head + body, {"format": "euroc"}, fs_hz=200.0)
    assert "duplicate timestamp" in msg and "the timestamps lost precision" in msg and "%.6e" in msg


def test_a_500_kb_cell_is_shortened(tmp_path):
    r = rows()
    r[10] = "0.10," + "x" * 500_000
    msg = log_error(tmp_path, "a.csv", "t_s,rate_dps\n" + "\n".join(r) + "\n")
    assert "line 12: non-numeric value 'xxxxxxxx" in msg and "(500000 characters)" in msg


def test_a_2_mb_line_is_refused_before_parsing(tmp_path):
    r = rows()
    r[10] = "0.10," + "x" * 2_000_000
    msg = log_error(tmp_path, "a.csv", "t_s,rate_dps\n" + "\n".join(r) + "\n")
    assert msg.endswith("a.csv: line 12: longer than 1 MB: not a log of numbers (a binary file, or "
                        "line ends the reader does not know?)")


def test_bom_and_crlf_are_read(tmp_path):
    text = "t_s,rate_dps\n" + "\n".join(rows()) + "\n"
    for name, data in (("bom.csv", "\ufeff" + text), ("crlf.csv", text.replace("\n", "\r\n"))):
        p = tmp_path / name
        p.write_bytes(data.encode())
        assert read(p)["rate_dps"].size == 1500


def test_pickled_npy_and_text_named_bag(tmp_path):
    p = tmp_path / "a.npy"
    np.save(p, np.array([{"a": 1}] * 200, dtype=object), allow_pickle=True)
    with untouched(tmp_path), pytest.raises(DataError) as e:
        read(p, {"format": "npy"})
    one_line(str(e.value), p, "not a .npy array")
    msg = log_error(tmp_path, "imu.bag", "t_s,rate_dps\n" + "\n".join(rows()),
                    {"format": "rosbag", "topic": "/imu"})
    assert "cannot read as a ROS bag" in msg


def test_noise_level_tells_a_unit_mix_up_at_zero_rate():
    from gyroakf.io.manifest import noise_level_warning

    rng = np.random.default_rng(3)
    dps = rng.normal(0.0, 0.14, 6000)  # a static log, deg/s: ARW 0.84 deg/sqrt(h) at 100 Hz
    assert noise_level_warning("s.csv", dps, 100.0, "dps") is None
    as_rps = dps * 180 / np.pi  # the same numbers declared rad/s, converted by the reader
    msg = one_line(noise_level_warning("s.csv", as_rps, 100.0, "rps"), "s.csv: white noise 8.0")
    assert "above the range of MEMS gyros" in msg and "read as deg/s it would be 0.84" in msg
    assert "is gyro_unit 'rps' right?" in msg
    msg = noise_level_warning("s.csv", dps * np.pi / 180, 100.0, "dps")
    assert "below the range" in msg and "read as rad/s it would be 0.84" in msg


def test_same_file_in_two_places(tmp_path):
    def twice(m):
        m["constant_rate_logs"] = [{"rate_dps": 40, "files": ["a.csv"]}, {"rate_dps": 42, "files": ["a.csv"]}]

    def twice_in_one(m):
        m["constant_rate_logs"] = [{"rate_dps": 40, "files": ["a.csv", "./a.csv"]}]

    def linked(m):
        os.link(Path(m["data_dir"]) / "a.csv", Path(m["data_dir"]) / "copy.csv")
        m["constant_rate_logs"][1]["files"] = ["copy.csv"]

    one_line(manifest_error(tmp_path / "1", twice), "m.yaml: a.csv at constant_rate_logs[1].files[0] "
             "(42 deg/s) is the file a.csv already listed at constant_rate_logs[0].files[0] (40 deg/s): "
             "one file, one place")
    one_line(manifest_error(tmp_path / "2", twice_in_one), "./a.csv at constant_rate_logs[0].files[1]",
             "one file, one place")
    one_line(manifest_error(tmp_path / "3", linked), "copy.csv at constant_rate_logs[1].files[0] (0 deg/s) "
             "is the file a.csv already listed at constant_rate_logs[0].files[0] (40 deg/s)")


def test_simulated_log_must_be_csv(tmp_path):
    m = yaml.safe_load((ROOT / "config/datasets/adis16488-sim.yaml").read_text())
    m["constant_rate_logs"][0]["files"] = ["c0.dat"]
    p = write(tmp_path, m)
    with untouched(tmp_path), pytest.raises(DataError) as e:
        load_dataset_manifest(p, ROOTS, SCHEMAS / "manifest.schema.yaml")
    one_line(str(e.value), "m.yaml: constant_rate_logs[0].files[0] (-150 deg/s): 'c0.dat': a simulated "
             "dataset's logs are written as CSV files")


def test_code_without_the_pipeline_takes_the_schemas_defaults():
    """What the command line and notebooks use when no config is given is what validating a
    config fills in (one written default each)."""
    from gyroakf.common import schemas
    from gyroakf.experiments import characterize

    config = {"datasets": ["a.yaml"]}
    check_schema(config, CONFIG_SCHEMA, "config.yaml")
    assert characterize.ALLAN_DEFAULTS == config["allan"] == schemas.defaults("allan")
    assert schemas.defaults("experiments")["movmean_window_s"] == config["experiments"]["movmean_window_s"]
