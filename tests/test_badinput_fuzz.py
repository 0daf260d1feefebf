"""Seeded fuzz of the log readers: random bytes, random truncation and random cell edits of
a valid log. Every outcome is either the correct result or a one-line DataError naming the
file; never another exception, never a hang (each read has a 60 s hang guard)."""
import gzip
import io

import numpy as np
import pytest
from guards import hang_guard

from gyroakf.common.errors import DataError
from gyroakf.io.readers import read_log

FS = 100.0
N = 300
READER = {"delimiter": ",", "header": True, "gyro_column": "rate_dps", "time_column": "t_s",
          "time_tick_s": 1.0, "time_tolerance": 0.2}
TOKENS = ["", " ", "nan", "NaN", "inf", "-inf", "abc", "1e400", "-", "+", ".", "4,5", "40.1.2",
          "0x10", "1e-300", "🙂", "\x00", "\"40\"", "40;1", "'", "NULL", "None", "1_000",
          "9" * 5000, "-0", "4e1", " 40.5 "]


def valid_rows(rng):
    t = np.arange(N) / FS
    y = 40 + rng.normal(0, 0.15, N)
    return t, y, [f"{a:.2f},{b:.4f}" for a, b in zip(t, y)]


def read(path, reader=READER, min_samples=100):
    """(result or None, message or None); any other exception fails the test."""
    with hang_guard(60):
        try:
            return read_log(path, reader, FS, "dps", min_samples), None
        except DataError as e:
            msg = str(e)
            assert "\n" not in msg and msg.startswith(str(path)), msg
            assert len(msg) < 400, msg[:500]
            return None, msg


def check_result(out, t, y, edited=None, cut=False):
    """Rows not touched are read exactly; an edited or cut row is the edit's own value, or dropped."""
    n = out["rate_dps"].size
    assert np.all(np.isfinite(out["rate_dps"])) and np.all(np.diff(out["t_s"]) > 0)
    keep = [k for k in range(len(y)) if k != edited]
    if cut:
        assert n in (len(y), len(y) - 1)
        np.testing.assert_allclose(out["rate_dps"][:len(y) - 1], y[:len(y) - 1], atol=5e-5)
        if n == len(y):  # the cut left a shorter but valid number (40.123 -> 40.1)
            assert abs(out["rate_dps"][-1] - y[-1]) < 1.0
        return
    if n == len(y):
        return keep
    assert edited == len(y) - 1 and n == len(y) - 1  # only a damaged last row may go
    np.testing.assert_allclose(out["rate_dps"], y[:-1], atol=5e-5)
    return None


def test_random_bytes(tmp_path):
    rng = np.random.default_rng(11)
    for k in range(120):
        kind = k % 4
        body = rng.integers(0, 256, int(rng.integers(0, 3000)), dtype=np.uint8).tobytes()
        if kind == 0:
            name, data = "b.csv", body
        elif kind == 1:
            name, data = "b.csv", b"t_s,rate_dps\n" + body
        elif kind == 2:
            name, data = "b.csv.gz", gzip.compress(b"t_s,rate_dps\n")[:12] + body
        else:
            name, data = "b.npy", b"\x93NUMPY\x01\x00" + body
        p = tmp_path / f"{k}_{name}"
        p.write_bytes(data)
        reader = {**READER, "format": "npy"} if name.endswith(".npy") else READER
        out, msg = read(p, reader, min_samples=2)
        assert out is None or np.all(np.isfinite(out["rate_dps"]))


def test_random_truncation(tmp_path):
    rng = np.random.default_rng(12)
    t, y, rows = valid_rows(rng)
    text = "t_s,rate_dps\n" + "\n".join(rows) + "\n"
    gz = gzip.compress(text.encode())
    npy = io.BytesIO()
    np.save(npy, y)
    for k in range(120):
        kind = k % 3
        if kind == 0:
            cut = int(rng.integers(len(text) // 2, len(text)))
            p = tmp_path / f"{k}.csv"
            p.write_text(text[:cut])
            out, msg = read(p)
            if out is not None:
                whole = text[:cut].count("\n") - 1  # complete data rows
                rows_in = whole + (0 if text[:cut].endswith("\n") else 1)
                check_result(out, t[:rows_in], y[:rows_in], cut=not text[:cut].endswith("\n"))
        elif kind == 1:
            p = tmp_path / f"{k}.csv.gz"
            p.write_bytes(gz[:int(rng.integers(10, len(gz)))])
            out, msg = read(p)
            assert out is None or np.all(np.isfinite(out["rate_dps"]))
        else:
            p = tmp_path / f"{k}.npy"
            raw = npy.getvalue()
            p.write_bytes(raw[:int(rng.integers(0, len(raw)))])
            out, msg = read(p, {**READER, "format": "npy"})
            if out is not None:
                np.testing.assert_array_equal(out["rate_dps"], y[:out["rate_dps"].size])


@pytest.mark.parametrize("seed", [13, 14])
def test_random_cell_edits(tmp_path, seed):
    rng = np.random.default_rng(seed)
    t, y, rows = valid_rows(rng)
    for k in range(80):
        edited = list(rows)
        i = int(rng.integers(0, N)) if k % 4 else N - 1  # every 4th edit on the last row
        col = int(rng.integers(0, 2))
        token = TOKENS[int(rng.integers(0, len(TOKENS)))] if k % 3 else f"{rng.normal(40, 30):.3f}"
        cells = edited[i].split(",")
        cells[col] = token
        edited[i] = ",".join(cells)
        p = tmp_path / f"{seed}_{k}.csv"
        p.write_text("t_s,rate_dps\n" + "\n".join(edited) + "\n", encoding="utf-8")
        out, msg = read(p)
        if out is None:
            continue
        keep = check_result(out, t, y, edited=i)
        if keep is None:
            continue
        np.testing.assert_allclose(out["rate_dps"][keep], y[keep], atol=5e-5)
        if col == 1:  # an accepted gyro cell holds a number, read as written
            assert out["rate_dps"][i] == pytest.approx(float(token.strip().strip('"')), rel=1e-9)
        else:  # an accepted time cell kept the time steps within tolerance
            assert abs(out["t_s"][i] - t[i]) < 0.2 / FS + 1e-9
