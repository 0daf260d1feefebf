"""gyroakf filter: a calibrated model applied to a new log; progress on stderr."""
import io
import sys

import numpy as np
import pandas as pd
import pytest

from gyroakf.cli import progress
from gyroakf.cli.main import main
from gyroakf.common import paper
from gyroakf.noise import variance as V


def log(tmp_path, scale=1.0):
    rng = np.random.default_rng(0)
    t = np.arange(3000) / 100.0
    rate = (40 + rng.normal(0, 0.16, t.size)) * scale
    p = tmp_path / "my.csv"
    pd.DataFrame({"t": t, "gz": rate}).to_csv(p, index=False)
    return p


def test_filter_writes_kf_and_akf(tmp_path, models, capsys):
    out = tmp_path / "filtered.csv"
    assert main(["filter", "--models", str(models), "--input", str(log(tmp_path)), "--output",
                 str(out), "--gyro-column", "gz", "--time-column", "t"]) == 0
    f = pd.read_csv(out)
    assert list(f.columns) == ["t_s", "raw_dps", "kf_dps", "akf_dps", "akf_r_dps2"]
    assert len(f) == 3000 and f.kf_dps[100:].var() < 0.2 * f.raw_dps.var()
    assert f.akf_r_dps2.iloc[-1] == pytest.approx(V.evaluate(paper.EQ1_RPS, 40.0), rel=0.01)
    assert "3000 samples filtered" in capsys.readouterr().out


def test_sample_rate_mismatch(tmp_path, models, capsys):
    out = tmp_path / "filtered.csv"
    assert main(["filter", "--models", str(models), "--input", str(log(tmp_path)), "--output",
                 str(out), "--gyro-column", "gz", "--fs", "200"]) == 1
    assert "sample rate 200 Hz does not match the model's 100 Hz" in capsys.readouterr().err
    assert not out.exists()


def test_unit_mismatch(tmp_path, models, capsys):
    out = tmp_path / "filtered.csv"
    assert main(["filter", "--models", str(models), "--input", str(log(tmp_path)), "--output",
                 str(out), "--gyro-column", "gz", "--time-column", "t", "--unit", "rps"]) == 1
    err = capsys.readouterr().err
    assert "units or sensor do not match the model" in err and "rad/s and deg/s" in err
    assert not out.exists()


def test_missing_models(tmp_path, capsys):
    assert main(["filter", "--models", str(tmp_path / "none"), "--input", "x", "--output", "y"]) == 1
    assert "model folder not found" in capsys.readouterr().err


def test_command_line_columns_are_names_or_indices():
    from gyroakf.io.readers import column_spec

    assert column_spec("3") == 3 and column_spec("gz") == "gz" and column_spec(None) is None


# ------------------------------------------------------------------ progress on stderr
class Terminal(io.StringIO):
    def isatty(self):
        return True


def run_filter(tmp_path, models, *extra):
    return main(["filter", "--models", str(models), "--input", str(log(tmp_path)), "--output",
                 str(tmp_path / "filtered.csv"), "--gyro-column", "gz", "--time-column", "t", *extra])


def test_progress_is_quiet_off_a_terminal(tmp_path, models, capsys, monkeypatch):
    monkeypatch.setattr(progress, "MIN_SAMPLES", 0)  # every log is long
    monkeypatch.setattr(progress, "MIN_READ_BYTES", 0)
    assert run_filter(tmp_path, models) == 0
    out, err = capsys.readouterr()
    assert err == "" and "3000 samples filtered" in out


def test_progress_on_a_terminal_for_long_logs_only_and_not_with_quiet(tmp_path, models, monkeypatch):
    term = Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    assert run_filter(tmp_path, models) == 0  # 3000 samples: short, no bar
    assert term.getvalue() == ""
    monkeypatch.setattr(progress, "MIN_SAMPLES", 1000)
    monkeypatch.setattr(progress, "MIN_READ_BYTES", 1000)
    assert run_filter(tmp_path, models, "--quiet") == 0
    assert term.getvalue() == ""
    assert run_filter(tmp_path, models) == 0
    shown = term.getvalue()
    assert f"reading {tmp_path / 'my.csv'} (0 MiB) ..." in shown
    for stage in ("noise level against the model", "KF and A-KF over 3000 samples", "writing "):
        assert f"filter: {stage}" in shown


@pytest.mark.slow
def test_characterize_progress_names_each_axis(tmp_path, monkeypatch):
    term = Terminal()
    monkeypatch.setattr(sys, "stderr", term)
    monkeypatch.setattr(progress, "MIN_SAMPLES", 1000)
    p = tmp_path / "log.csv"
    rng = np.random.default_rng(2)
    pd.DataFrame(rng.normal(0, 0.05, (4000, 2)), columns=["gx", "gy"]).to_csv(p, index=False)
    assert main(["characterize", "--input", str(p), "--gyro-column", "gx,gy", "--axes", "x,y", "--fs", "100",
                 "--output-dir", str(tmp_path / "out"), "--bootstrap-replicas", "5"]) == 0
    shown = term.getvalue()
    assert "axis x, Allan deviation" in shown and "axis y, Allan deviation" in shown
    assert "characterize: writing" in shown
