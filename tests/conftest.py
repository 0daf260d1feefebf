import fcntl
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

# One thread each for BLAS and numba's pool, as Snakemake gives a job of `threads: 1`: the
# xdist workers (one per core) would otherwise each start a thread per core, and a QR or a
# parallel loop of one worker then waits for the other's (a Monte Carlo replicate took 0.81 s
# of CPU so against 0.49 s, measured). Set before anything imports numpy.
for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import matplotlib  # noqa: E402

matplotlib.use("Agg")


import pytest  # noqa: E402

from gyroakf.common import paper  # noqa: E402
from gyroakf.io.results import write_json  # noqa: E402
from gyroakf.noise import timeseries as ts  # noqa: E402


@pytest.fixture()
def models(tmp_path):
    """A calibrated model folder: the paper's Eq. 10 (100 Hz) and Eq. 1, as the filter CLI reads it."""
    d = tmp_path / "models"
    arima = ts.expand_arima(paper.AR, 1)
    write_json(d / "arima_model.json", {"sample_rate_hz": 100.0, "arima": arima, "q": 0.0019,
                                        "paper": {"arima": arima, "q": 0.0019}})
    write_json(d / "variance_model.json", {"sample_rate_hz": 100.0, "var_coef_rps": paper.EQ1_RPS,
                                           "floor_dps2": 1e-4})
    return d


TINY_RUN = "GYROAKF_TINY_RUN"  # the shared tiny run started with the session: its folder


def _whole_suite(config) -> bool:
    """A session of the whole fast suite (``make test``): every test, none deselected by
    keyword or marker beyond the default's slow ones."""
    tests = Path(__file__).resolve().parent
    paths = [Path(str(a).split("::")[0]).resolve() for a in config.args]
    return (all(p in (tests, tests.parent) and "::" not in str(a) for p, a in zip(paths, config.args))
            and not config.option.keyword and config.option.markexpr in ("", "not slow"))


@pytest.hookimpl(trylast=True)
def pytest_configure(config):
    """A session of the whole suite starts the shared tiny run (:func:`tiny`) in the background
    at once, from xdist's controller (or the one process), so that the unit tests use the
    cores while it runs: the worker that made it first waited idle for it (about 17 s of the
    suite's 2 x 101 s of cores, measured). At the depth of a worker's own temporary folders,
    as :func:`tiny` would make it."""
    if hasattr(config, "workerinput") or TINY_RUN in os.environ or not _whole_suite(config):
        return
    base = config._tmp_path_factory.getbasetemp()
    shared = base / "shared-tiny"
    wf = shared / "wf" if getattr(config.option, "numprocesses", None) else base / "tiny-wf"
    shared.mkdir()
    code = f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import conftest; " \
           f"conftest.watch_tiny({str(wf)!r}, {str(shared)!r})"
    log = open(shared / "run.log", "w")
    config._tiny_run = subprocess.Popen([sys.executable, "-c", code], stdout=log, stderr=subprocess.STDOUT,
                                        start_new_session=True)
    log.close()
    os.environ[TINY_RUN] = f"{wf}{os.pathsep}{shared}"  # the workers inherit it


def pytest_unconfigure(config):
    """A session that ends before the tiny run does (-x, Ctrl-C) stops it; the next session
    of this process (``pytest.main`` called again) starts its own."""
    p = getattr(config, "_tiny_run", None)
    if p is None:
        return
    os.environ.pop(TINY_RUN, None)
    if p.poll() is None:
        os.killpg(p.pid, signal.SIGTERM)
        p.wait()


def watch_tiny(wf: str, shared: str) -> None:
    """:func:`run_tiny` in a child process of its own; when it ends without a marker (killed,
    out of memory, a crash of the interpreter) wf.failed says how, so that no test waits
    for a run that is gone."""
    code = f"import sys; sys.path.insert(0, {str(Path(__file__).parent)!r}); import conftest; " \
           f"conftest.run_tiny({wf!r}, {shared!r})"
    rc = subprocess.run([sys.executable, "-c", code]).returncode
    done, failed = Path(shared, "wf.done"), Path(shared, "wf.failed")
    if not (done.exists() or failed.exists()):
        failed.write_text(f"the run's process ended with status {rc} and no result: {shared}/run.log")


def run_tiny(wf: str, shared: str) -> None:
    """The tiny run into ``wf``; ``shared``/wf.done when it succeeded, else wf.failed with its
    output."""
    from test_workflow import CONFIG, TINY, smk, workdir

    try:
        smk(workdir(Path(wf), {"tiny-sim": TINY}, CONFIG))
    except BaseException as e:  # noqa: B036 (any end is reported to the waiting tests)
        Path(shared, "wf.failed").write_text(f"{type(e).__name__}: {e}")
        raise
    Path(shared, "wf.done").touch()


def _started_tiny() -> Path | None:
    """The folder of the tiny run the session started, once it has ended (None if none was)."""
    if TINY_RUN not in os.environ:
        return None
    wf, shared = map(Path, os.environ[TINY_RUN].split(os.pathsep))
    done, failed = shared / "wf.done", shared / "wf.failed"
    deadline = time.monotonic() + 1800
    while not (done.exists() or failed.exists()):
        if time.monotonic() > deadline:
            raise AssertionError(f"the shared tiny run did not end within 30 min: {shared / 'run.log'}")
        time.sleep(0.2)
    if failed.exists():
        raise AssertionError(f"the shared tiny run failed:\n{failed.read_text()}")
    return wf


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """The workflow run once on the tiny simulated dataset, shared by the end-to-end tests
    (test_workflow reads it, test_faults compares an interrupted run with it). A whole-suite
    session started it in the background (:func:`pytest_configure`): wait for it. Otherwise,
    under pytest-xdist the workers share one run: the first to need it makes it under a
    lock, at the depth of a worker's own temporary folders (test_faults copies it there); a
    failed run fails every worker's tests with its message, without a second attempt."""
    from test_workflow import CONFIG, TINY, smk, workdir

    if (started := _started_tiny()) is not None:
        return started
    run_id = os.environ.get("PYTEST_XDIST_TESTRUNUID")  # one per session, shared by its workers
    if run_id is None:
        d = workdir(tmp_path_factory.mktemp("wf"), {"tiny-sim": TINY}, CONFIG)
        smk(d)
        return d
    shared = tmp_path_factory.getbasetemp().parent / f"shared-{run_id}"
    shared.mkdir(exist_ok=True)
    d, done, failed = shared / "wf", shared / "wf.done", shared / "wf.failed"
    with open(shared / "wf.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if failed.exists():
            raise AssertionError(f"the shared tiny run failed:\n{failed.read_text()}")
        if not done.exists():
            if d.exists():  # left by a worker killed while it ran
                shutil.rmtree(d)
            try:
                smk(workdir(d, {"tiny-sim": TINY}, CONFIG))
            except AssertionError as e:
                failed.write_text(str(e))
                raise
            done.touch()
    return d
