"""Readers: every bad input gives one line naming the file and the problem."""
import gzip

import numpy as np
import pytest

from gyroakf.io import DataError, check_manifest, log_table, read_log, write_csv

READER = {"delimiter": ",", "header": True, "gyro_column": "rate_dps", "time_column": "t_s",
          "time_tick_s": 1.0, "time_tolerance": 0.2}


def csv(tmp_path, rows, header="t_s,rate_dps", name="log.csv"):
    p = tmp_path / name
    p.write_text((header + "\n" if header else "") + "\n".join(rows) + ("\n" if rows else ""))
    return p


def good_rows(n=200, fs=100.0):
    return [f"{k / fs:.4f},{40 + 0.1 * np.sin(k):.5f}" for k in range(n)]


def read(p, **kw):
    args = dict(reader=READER, fs_hz=100.0, gyro_unit="dps", min_samples=100)
    args.update(kw)
    return read_log(p, **args)


def expect(p, pattern, **kw):
    with pytest.raises(DataError, match=pattern) as e:
        read(p, **kw)
    msg = str(e.value)
    assert "\n" not in msg and msg.startswith(str(p))
    return msg


def test_good_log(tmp_path):
    out = read(csv(tmp_path, good_rows()))
    assert out["rate_dps"].size == 200 and out["t_s"][-1] == pytest.approx(1.99)


def test_missing_file(tmp_path):
    expect(tmp_path / "nope.csv", "file not found")


def test_empty_file(tmp_path):
    p = tmp_path / "e.csv"
    p.write_text("")
    expect(p, "file is empty")


def test_header_only(tmp_path):
    expect(csv(tmp_path, []), "header only")


def test_non_numeric_cell_reports_line(tmp_path):
    rows = good_rows()
    rows[41] = "0.4100,abc"
    expect(csv(tmp_path, rows), r"line 43: non-numeric value 'abc' in gyro column")


@pytest.mark.parametrize("bad", ["nan", "inf", ""])
def test_nan_inf_missing(tmp_path, bad):
    rows = good_rows()
    rows[10] = f"0.1000,{bad}"
    expect(csv(tmp_path, rows), r"line 12: (non-finite value|missing value)")


def test_duplicate_timestamp(tmp_path):
    rows = good_rows()
    rows[20] = rows[19]
    expect(csv(tmp_path, rows), "line 22: duplicate timestamp")


def test_decreasing_timestamp(tmp_path):
    rows = good_rows()
    rows[20], rows[21] = rows[21], rows[20]
    expect(csv(tmp_path, rows), "decreasing timestamp")


def test_gap_in_time(tmp_path):
    rows = good_rows(300)
    del rows[100:110]
    expect(csv(tmp_path, rows), r"line 102: gap in time of 0.11 s")


def test_jittered_timestamps(tmp_path):
    rows = good_rows()
    t, v = rows[50].split(",")
    rows[50] = f"{float(t) + 0.004:.4f},{v}"
    expect(csv(tmp_path, rows), "deviates from 1/fs")


def test_wrong_column_name_and_index(tmp_path):
    p = csv(tmp_path, good_rows())
    expect(p, "no gyro column 'gz'", reader={**READER, "gyro_column": "gz"})
    q = csv(tmp_path, [r.replace(",", "\t") for r in good_rows()], header=None, name="h.tsv")
    expect(q, "gyro column index 5 out of range",
           reader={"delimiter": "\t", "header": False, "gyro_column": 5})


def test_too_few_samples(tmp_path):
    expect(csv(tmp_path, good_rows(50)), "50 samples, at least 100 needed")


def test_gzip_headerless_ticks_and_rad_per_s(tmp_path):
    p = tmp_path / "imu.tsv.gz"
    rows = [f"{k}\t{np.deg2rad(30.0):.9f}" for k in range(0, 2000, 10)]  # 10 ms ticks
    with gzip.open(p, "wt") as f:
        f.write("\n".join(rows) + "\n")
    out = read(p, reader={"delimiter": "\t", "header": False, "gyro_column": 1,
                          "time_column": 0, "time_tick_s": 0.001}, gyro_unit="rps")
    np.testing.assert_allclose(out["rate_dps"], 30.0, atol=1e-6)
    assert out["t_s"][1] == pytest.approx(0.01)


def test_input_file_not_modified(tmp_path):
    p = csv(tmp_path, good_rows())
    before = p.read_bytes()
    read(p)
    assert p.read_bytes() == before


def test_manifest_duplicate_rate():
    m = {"constant_rate_logs": [{"rate_dps": 40, "files": ["a"]}, {"rate_dps": 40.0, "files": ["b"]}]}
    with pytest.raises(DataError, match="m.yaml: rate 40 deg/s is listed twice"):
        check_manifest(m, "m.yaml")


def test_log_ids_are_stable_and_readable():
    m = {"constant_rate_logs": [{"rate_dps": -5, "files": ["a", "b"]}, {"rate_dps": 2.5, "files": ["c"]}],
         "long_logs": [{"rate_dps": 40, "file": "l"}]}
    assert [x["id"] for x in log_table(m)] == ["const_m5_0", "const_m5_1", "const_p2.5_0", "long_0"]


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    class Boom:
        def to_csv(self, *a, **k):
            raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        write_csv(tmp_path / "t.csv", Boom())
    assert list(tmp_path.iterdir()) == []
