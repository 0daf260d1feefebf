"""Issue 15's config and manifest cases through Snakemake: batched dry runs (two at a time).

The messages themselves are tested at unit level in test_badinput.py; here each case shows
that the pipeline stops before any job with that one line, creates no results/ and leaves
every input as it was.
"""
import copy
import hashlib
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
import yaml
from test_badinput import _bomb
from test_workflow import CONFIG, TINY, smk, workdir


def _measured(d: Path) -> dict:
    data = d / "data"
    data.mkdir(parents=True)
    (data / "a.csv").write_text("t_s,rate_dps\n" + "".join(f"{k / 100:.2f},40.0\n" for k in range(200)))
    return {"name": "m", "sensor": "x", "sample_rate_hz": 100, "gyro_unit": "dps",
            "data_dir": "{real}/a", "reader": {"gyro_column": "rate_dps", "time_column": "t_s"},
            "constant_rate_logs": [{"rate_dps": 40, "files": ["a.csv"]}]}


def _manifest_bomb(d):
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump(TINY) + "x:\n" + "".join(
        f"  {ln}\n" for ln in _bomb().splitlines()))


def _config_bomb(d):
    (d / "config.yaml").write_text(yaml.safe_dump(CONFIG) + _bomb(12) + "\n")


def _simulated_dat(d):
    m = copy.deepcopy(TINY)
    m["constant_rate_logs"][0]["files"] = ["c0.dat"]
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump(m))


def _unknown_root(d):
    m = _measured(d)
    m["data_dir"] = "{realdata}/gyro"
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump(m))


def _enum(d):
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump({**copy.deepcopy(TINY), "gyro_unit": "rpm"}))


def _measured_here(d: Path) -> dict:
    return {**_measured(d), "data_dir": str(d / "data")}


def _nan_setting(d):
    m = _measured_here(d)
    m["despike_sigma"] = float("nan")
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump(m))


def _short_log(d):
    m = _measured_here(d)
    (d / "data/a.csv").write_text("t_s,rate_dps\n" + "".join(f"{k / 100:.2f},40.0\n" for k in range(100)))
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump(m))


def _gzip_bomb(d):
    import gzip

    m = _measured_here(d)
    m["reader"]["max_mb"] = 1
    m["constant_rate_logs"][0]["files"] = ["a.csv.gz"]
    (d / "data/a.csv.gz").write_bytes(gzip.compress(b"t_s,rate_dps\n" + b"0.00,40.0\n" * 200_000))
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump(m))


def _bad_stamp(d):
    """Issue 42: a stamp that only reading the content finds stops the dry run, not the job."""
    m = _measured_here(d)
    rows = [f"{k / 100:.2f},40.0\n" for k in range(300)]
    rows[150] = rows[149]
    (d / "data/a.csv").write_text("t_s,rate_dps\n" + "".join(rows))
    (d / "tiny-sim.yaml").write_text(yaml.safe_dump(m))


def _gmwm_alone(d):
    """The baselines, the R/q sweep and the Monte Carlo need an ARIMA source."""
    (d / "config.yaml").write_text(yaml.safe_dump(CONFIG | {"filter": {"model_sources": ["gmwm"]}}))


CASES = {
    "not a number": (_nan_setting, "tiny-sim.yaml: despike_sigma: nan is not a finite number"),
    "too short for the stages": (_short_log, "data/a.csv: 100 samples, at least 200 needed (min_samples "
                                 "after "
                                 "experiments.burn_in_s = 1 s; listed in tiny-sim.yaml)"),
    "gzip bomb": (_gzip_bomb, "data/a.csv.gz: more than 1 MB of text once decompressed (reader.max_mb)"),
    "manifest alias bomb": (_manifest_bomb, "YAML alias *a0: aliases are not allowed in a manifest"),
    "config alias bomb": (_config_bomb, "config.yaml: a"),
    "simulated c0.dat": (_simulated_dat, "tiny-sim.yaml: constant_rate_logs[0].files[0] (-150 deg/s): "
                         "'c0.dat': a simulated dataset's logs are written as CSV files"),
    "unknown root": (_unknown_root, "tiny-sim.yaml: data_dir '{realdata}/gyro': unknown root {realdata} "
                     "(defined in the config's data_roots: {real}"),
    "enum": (_enum, "tiny-sim.yaml: gyro_unit: 'rpm' is not one of 'dps', 'rps'"),
    "bad stamp": (_bad_stamp, "data/a.csv: line 152: duplicate timestamp (listed in tiny-sim.yaml)"),
    "gmwm alone": (_gmwm_alone, "config.yaml: filter.model_sources ['gmwm'] has no ARIMA source (fitted "
                   "or paper)"),
}


def _digests(d: Path) -> dict:
    return {str(p.relative_to(d)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(d.rglob("*")) if p.is_file() and ".snakemake" not in p.parts}


@pytest.fixture(scope="module")
def dry_runs(tmp_path_factory):
    dirs = {}
    for case, (make, _) in CASES.items():
        d = workdir(tmp_path_factory.mktemp(case.replace(" ", "_")), {"tiny-sim": TINY}, CONFIG)
        make(d)
        dirs[case] = (d, _digests(d))
    with ThreadPoolExecutor(max_workers=2) as pool:
        runs = dict(zip(dirs, pool.map(lambda d: smk(d[0], "-n", check=False), dirs.values())))
    return {c: (dirs[c][0], dirs[c][1], runs[c]) for c in CASES}


@pytest.mark.parametrize("case", CASES)
def test_dry_run_stops_with_the_message(dry_runs, case):
    d, before, p = dry_runs[case]
    out = p.stdout + p.stderr
    assert p.returncode != 0
    assert CASES[case][1] in out, out[-1500:]
    assert len(out) < 5000  # no expanded value in the error text
    assert not (d / "results").exists()
    assert _digests(d) == before


@pytest.mark.slow
def test_kill_9_then_unlock_and_rerun(tmp_path):
    """kill -9 of the whole process group mid-run leaves Snakemake's lock and our temporaries;
    the next run (as `make` runs it) stops with the lock error, the README's `make unlock`
    (snakemake --unlock) clears it, and the rerun completes with no temporary left behind."""
    import os
    import signal
    import socket
    import subprocess
    import sys
    import time

    d = workdir(tmp_path, {"tiny-sim": TINY}, CONFIG)
    target = "results/tiny-sim/tables/table1_variance.csv"
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    p = subprocess.Popen([sys.executable, "-m", "snakemake", "--cores", "2", target], cwd=d, env=env,
                         stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    deadline = time.time() + 300
    while not list((d / "results/tiny-sim/raw").glob("*.csv")) and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)
    p.wait()
    dead = subprocess.Popen(["true"])
    dead.wait()  # a pid that no longer runs, as after the kill
    stale = d / f"results/tiny-sim/tables/.table1_variance.csv.tmp~{socket.gethostname()}~{dead.pid}~x.csv"
    stale.parent.mkdir(parents=True, exist_ok=True)
    stale.write_text("")
    # As `make` runs it: without --rerun-incomplete, a kill during a job can make Snakemake
    # stop first on that job's incomplete outputs, before it checks the lock.
    locked = smk(d, "--rerun-incomplete", target, check=False)
    assert locked.returncode != 0 and "Directory cannot be locked" in locked.stdout + locked.stderr
    smk(d, "--unlock")
    rerun = smk(d, "--rerun-incomplete", target)
    assert "temporary of a killed run" in rerun.stderr
    assert (d / target).stat().st_size > 0
    assert not [q for q in (d / "results").rglob(".*") if ".tmp~" in q.name]
