"""Readers: every bad input gives one line naming the file and the problem."""
import gzip

import numpy as np
import pandas as pd
import pytest

from gyroakf.common.errors import DataError
from gyroakf.io.manifest import check_manifest, log_table
from gyroakf.io.readers import read_log
from gyroakf.io.results import read_csv, write_columns_csv, write_csv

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


def write_imu_bag(path, ros1: bool, n=300, fs=100.0, wz=0.5, w_rps=None, topic="/imu/data",
                  temperature=None):
    """Imu messages; angular velocity (0.01, -0.02, wz + 1e-4 k) rad/s, or the rows of w_rps;
    ``temperature`` [(s from the first Imu stamp, degC), ...]: Temperature messages on
    /imu/temperature."""
    from rosbags.typesys import Stores, get_typestore

    store = get_typestore(Stores.ROS1_NOETIC if ros1 else Stores.ROS2_HUMBLE)
    Imu = store.types["sensor_msgs/msg/Imu"]
    Header = store.types["std_msgs/msg/Header"]
    Time = store.types["builtin_interfaces/msg/Time"]
    Quat = store.types["geometry_msgs/msg/Quaternion"]
    Vec = store.types["geometry_msgs/msg/Vector3"]
    cov = np.zeros(9)
    if ros1:
        from rosbags.rosbag1 import Writer

        writer, serialize = Writer(path), store.serialize_ros1
    else:
        from rosbags.rosbag2 import Writer

        writer, serialize = Writer(path, version=8), store.serialize_cdr
    t0 = 1_700_000_000 * 10**9
    with writer:
        conn = writer.add_connection(topic, Imu.__msgtype__, typestore=store)
        w = [(0.01, -0.02, wz + 1e-4 * k) for k in range(n)] if w_rps is None else w_rps
        for k in range(len(w)):
            ns = t0 + int(k * 1e9 / fs)
            header = (Header(seq=k, stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="imu")
                      if ros1 else Header(stamp=Time(sec=ns // 10**9, nanosec=ns % 10**9), frame_id="imu"))
            msg = Imu(header=header, orientation=Quat(x=0.0, y=0.0, z=0.0, w=1.0),
                      orientation_covariance=cov, angular_velocity=Vec(*map(float, w[k])),
                      angular_velocity_covariance=cov, linear_acceleration=Vec(x=0.0, y=0.0, z=9.81),
                      linear_acceleration_covariance=cov)
            writer.write(conn, ns, serialize(msg, Imu.__msgtype__))
        if temperature is not None:
            Temp = store.types["sensor_msgs/msg/Temperature"]
            tconn = writer.add_connection("/imu/temperature", Temp.__msgtype__, typestore=store)
            for k, (s, deg) in enumerate(temperature):
                ns = t0 + int(s * 1e9)
                stamp = Time(sec=ns // 10**9, nanosec=ns % 10**9)
                header = (Header(seq=k, stamp=stamp, frame_id="imu") if ros1
                          else Header(stamp=stamp, frame_id="imu"))
                msg = Temp(header=header, temperature=float(deg), variance=0.0)
                writer.write(tconn, ns, serialize(msg, Temp.__msgtype__))


@pytest.mark.parametrize("ros1", [True, False])
def test_rosbag_imu_topic(tmp_path, ros1):
    bag = tmp_path / ("imu.bag" if ros1 else "imu_ros2")
    write_imu_bag(bag, ros1)
    out = read(bag, reader={"format": "rosbag", "topic": "/imu/data"}, axis="z")
    np.testing.assert_allclose(out["rate_dps"], np.rad2deg(0.5 + 1e-4 * np.arange(300)), rtol=1e-12)
    assert out["t_s"][-1] == pytest.approx(2.99)
    with pytest.raises(DataError, match=r"no topic '/imu' \(topics: /imu/data\)"):
        read(bag, reader={"format": "rosbag", "topic": "/imu"})


def test_euroc_layout(tmp_path):
    p = tmp_path / "data.csv"
    head = ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
            "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]")
    t0 = 1403636579758555392
    rows = [f"{t0 + k * 5_000_000},0.1,0.2,{0.3 + 0.001 * (k % 3)},0,0,9.8" for k in range(400)]
    p.write_text(head + "\n" + "\n".join(rows) + "\n")
    out = read(p, reader={"format": "euroc"}, fs_hz=200.0, axis="y")
    np.testing.assert_allclose(out["rate_dps"], np.rad2deg(0.2))
    assert out["t_s"][1] == pytest.approx(0.005, abs=1e-12)


def test_commanded_rate_and_unit_disagreement():
    from gyroakf.io.manifest import check_commanded_rate

    check_commanded_rate("a.csv", 40.3, 40.0, 1.0, "dps")  # within tolerance
    with pytest.raises(DataError, match=r"a.csv: mean rate 35 deg/s is far from the commanded 40"):
        check_commanded_rate("a.csv", 35.0, 40.0, 1.0, "dps")
    # 0.698 rad/s = 40 deg/s written in rad/s but declared deg/s
    with pytest.raises(DataError, match="look like rad/s"):
        check_commanded_rate("a.csv", 0.698, 40.0, 1.0, "dps")
    # 40 deg/s declared rad/s: read as 2292 deg/s
    with pytest.raises(DataError, match="look like deg/s"):
        check_commanded_rate("a.csv", 40.0 / np.deg2rad(1.0), 40.0, 1.0, "rps")


def test_npy_memory_mapped(tmp_path):
    p = tmp_path / "long.npy"
    np.save(p, np.column_stack([np.zeros(500), np.full(500, 40.0)]))
    out = read(p, reader={"format": "npy", "gyro_column": 1})
    assert isinstance(out["rate_dps"], np.memmap) and out["rate_dps"][0] == 40.0
    assert out["t_s"][-1] == pytest.approx(4.99)
    bad = np.full(500, 40.0)
    bad[7] = np.nan
    np.save(p, bad)
    with pytest.raises(DataError, match="sample 7: non-finite"):
        read(p, reader={"format": "npy"})


def test_manifest_experiment_rate_must_exist():
    m = {"constant_rate_logs": [{"rate_dps": 0, "files": ["a"]}, {"rate_dps": 30, "files": ["b"]}],
         "experiments": {"constant_rate_dps": 40}, "reader": {"gyro_column": "g"}}
    with pytest.raises(DataError, match=r"m.yaml: experiments.constant_rate_dps = 40 deg/s, but no "
                                        r"constant-rate log has that rate \(rates: 0, 30\)"):
        check_manifest(m, "m.yaml")


def test_write_columns_csv_writes_what_pandas_writes(tmp_path):
    rng = np.random.default_rng(3)
    n = 100_003  # more than one chunk
    cols = {"t_s": np.arange(n) / 100.0, "rate_dps": rng.normal(-3, 40, n), "ref_dps": np.full(n, 1e-7)}
    cols["rate_dps"][:3] = [0.0, -0.0, 123456.7890125]
    for fmt in ("%.6f", "%.6g"):
        write_columns_csv(tmp_path / "fast.csv", cols, float_format=fmt)
        write_csv(tmp_path / "pandas.csv", pd.DataFrame(cols), float_format=fmt)
        assert (tmp_path / "fast.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()


# Tables with every kind of column the stages write: bools, integers, floats with and
# without gaps (None, NaN), inf, -0, text with commas, quotes and newlines, mixed columns,
# numpy scalars, a column missing from some rows, a column that is all gaps.
ROW_TABLES = [
    [{"a": 1, "b": 2.5, "c": True, "d": "x"}, {"a": 2, "b": np.nan, "c": False, "d": "y, z"}],
    [{"n": np.int64(3), "v": np.float64(1e-9), "ok": np.bool_(True)},
     {"n": 7200000, "v": -0.0, "ok": np.False_}],
    [{"a": 1, "b": None}, {"a": None, "b": None}, {"a": 3}],
    [{"x": 'say "hi"', "y": float("inf"), "z": True}, {"x": "two\nlines", "y": -float("inf"), "z": None}],
    [{"m": 1, "s": "1"}, {"m": 2.0, "s": 2}, {"m": True, "s": 3.5}],
    [{"k": "a", "late": 1.25}, {"k": "b"}, {"k": "c", "other": 123456789}],
    [{"v": 0.1 + 0.2, "w": 1.0 / 3.0, "i": -12, "t": ""}],
]


@pytest.mark.parametrize("rows", ROW_TABLES)
@pytest.mark.parametrize("fmt", ["%.6g", "%.10g"])
def test_write_csv_of_rows_writes_what_pandas_writes(tmp_path, rows, fmt):
    write_csv(tmp_path / "rows.csv", rows, float_format=fmt)
    write_csv(tmp_path / "pandas.csv", pd.DataFrame(rows), float_format=fmt)
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()
    cols = ["late", "k", "absent"] if "k" in rows[0] else list(rows[0])[::-1]
    write_csv(tmp_path / "rows.csv", rows, float_format=fmt, columns=cols)
    write_csv(tmp_path / "pandas.csv", pd.DataFrame(rows, columns=cols), float_format=fmt)
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes()


@pytest.mark.parametrize("rows", ROW_TABLES)
def test_read_csv_types_columns_as_pandas_does(tmp_path, rows):
    p = tmp_path / "t.csv"
    write_csv(p, rows)
    ours, theirs = read_csv(p), pd.read_csv(p, keep_default_na=False, na_values=[""])
    assert list(ours) == list(theirs.columns)
    for name, col in ours.items():
        ref = theirs[name]
        if ref.dtype.kind not in "biuf":  # text, or True/False with gaps: compared as text
            assert col.dtype.kind == "U" and list(col) == ["" if v is np.nan or v != v else str(v)
                                                           for v in ref], name
        else:
            assert col.dtype == ref.dtype, name
            np.testing.assert_array_equal(col, ref.to_numpy(), err_msg=name)


def test_write_csv_of_no_rows_is_the_header(tmp_path):
    write_csv(tmp_path / "rows.csv", [], columns=["a", "b"])
    write_csv(tmp_path / "pandas.csv", pd.DataFrame([], columns=["a", "b"]))
    assert (tmp_path / "rows.csv").read_bytes() == (tmp_path / "pandas.csv").read_bytes() == b"a,b\n"
    assert {k: v.size for k, v in read_csv(tmp_path / "rows.csv").items()} == {"a": 0, "b": 0}


# The rule scripts that read and write their tables with gyroakf.io.results alone.
LIGHT_SCRIPTS = ("table1", "data_quality", "variance_model", "residual_variance", "ar_order_selection",
                 "arima_model", "fig1", "fig4", "mle_noise", "experiments", "forensic", "monte_carlo",
                 "stationarity")


def test_light_jobs_import_neither_pandas_nor_statsmodels():
    """The module-level imports of those scripts, read from the scripts themselves, run in a
    fresh interpreter: pandas and statsmodels (a third of a second to over a second per job) stay out, so
    a stray import in a script or in a package module it uses fails here."""
    import ast
    import subprocess
    import sys
    from pathlib import Path

    scripts = Path(__file__).resolve().parents[1] / "scripts"
    imports = {ast.unparse(node) for name in LIGHT_SCRIPTS
               for node in ast.parse((scripts / f"{name}.py").read_text()).body
               if isinstance(node, (ast.Import, ast.ImportFrom))}
    code = "\n".join(sorted(imports) + [
        "import sys", "print(sorted(m for m in ('pandas', 'statsmodels') if m in sys.modules))"])
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout


def test_a_schema_check_imports_jsonschema_without_the_slow_format_libraries(tmp_path):
    """Each Snakemake start checks the config by jsonschema, which would import a library per
    string format it can check (rfc3987_syntax alone builds 38 parsers, 3 s); none of our
    schemas uses those formats, and the check still refuses what it should."""
    import subprocess
    import sys

    schema = tmp_path / "s.yaml"
    schema.write_text("type: object\nproperties: {n: {type: integer}}\n")
    code = ("import sys\n"
            "from gyroakf.common.errors import DataError\n"
            "from gyroakf.io.validation import check_schema\n"
            f"schema = {str(schema)!r}\n"
            "check_schema({'n': 1}, schema, 'ok.yaml')\n"
            "try:\n    check_schema({'n': 'x'}, schema, 'bad.yaml')\n"
            "except DataError as e:\n    print(e)\n"
            "print(sorted(m for m in ('rfc3987_syntax', 'rfc3986_validator', 'isoduration', 'arrow')"
            " if sys.modules.get(m) is not None))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    refused = "bad.yaml: n: 'x' is not an integer (allowed: an integer)"
    assert out.stdout.splitlines() == [refused, "[]"], out.stdout


RUN_JOB = """
import atexit, logging, os, sys, threading, time
from types import SimpleNamespace
from gyroakf.common.errors import DataError
from gyroakf.io.results import write_text
from gyroakf.pipeline.rulekit import run
out, case = sys.argv[1], sys.argv[2]
atexit.register(lambda: print("exit handlers ran"))
_exit = os._exit
os._exit = lambda code: (print("os._exit", code, flush=True), _exit(code))
def main(smk):
    logging.info("working")
    if case == "bad input":
        raise DataError("a.csv: line 3: not a number")
    if case == "bug":
        raise RuntimeError("a bug")
    if case == "thread":  # a non-daemon thread that writes after main returns
        threading.Thread(target=lambda: (time.sleep(0.3), write_text(out, "done\\n"))).start()
    else:
        write_text(out, "done\\n")
run(main, SimpleNamespace(log=[out + ".log"]))
print("after run")
"""


FROZEN_JOB = """
import gc, sys, weakref
from types import SimpleNamespace
import numpy  # what a job's script imports before run()
from gyroakf.pipeline.rulekit import run
class Node:
    pass
def main(smk):
    a, b = Node(), Node()
    a.other, b.other = b, a  # a cycle made by the job: garbage once main drops it
    ref = weakref.ref(a)
    del a, b
    gc.collect()
    print("frozen", gc.get_freeze_count(), "cycle collected", ref() is None, flush=True)
run(main, SimpleNamespace(log=[sys.argv[1]]))
"""


def test_a_jobs_imports_are_frozen_and_its_own_garbage_collected(tmp_path):
    """rulekit.run freezes what the script imported (the collector's full passes skip it);
    a reference cycle the job makes afterwards is still collected."""
    import subprocess
    import sys

    p = subprocess.run([sys.executable, "-c", FROZEN_JOB, str(tmp_path / "job.log")], capture_output=True,
                       text=True, check=True)
    words = p.stdout.split()
    assert words[0] == "frozen" and int(words[1]) > 10_000, p.stdout  # numpy's objects among them
    assert words[2:] == ["cycle", "collected", "True"], p.stdout


@pytest.mark.parametrize("case", ["ok", "thread", "bad input", "bug"])
def test_rule_script_exit(tmp_path, case):
    """A job ends in rulekit.run: on success by os._exit(0) after the exit handlers, with its
    output and log written and nothing after run() executed (the teardown is skipped); with
    a non-daemon thread still running, by the normal exit, which waits for it; on bad input
    with rc 1, the one-line error in the log and no output; on a bug with its traceback."""
    import subprocess
    import sys

    out = tmp_path / "out.txt"
    p = subprocess.run([sys.executable, "-c", RUN_JOB, str(out), case], capture_output=True, text=True)
    log = (tmp_path / "out.txt.log").read_text()
    assert "INFO working" in log and "exit handlers ran" in p.stdout
    if case == "ok":
        assert p.returncode == 0 and out.read_text() == "done\n"
        assert "os._exit 0" in p.stdout and "after run" not in p.stdout
    elif case == "thread":
        assert p.returncode == 0 and out.read_text() == "done\n"
        assert "os._exit" not in p.stdout and "after run" in p.stdout
    else:
        assert p.returncode == 1 and not out.exists() and "os._exit" not in p.stdout
        if case == "bad input":
            assert log.strip().endswith("ERROR a.csv: line 3: not a number")
        else:
            assert "RuntimeError: a bug" in p.stderr
