import fcntl
import os
import shutil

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


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """The workflow run once on the tiny simulated dataset, shared by the end-to-end tests
    (test_workflow reads it, test_faults compares an interrupted run with it). Under
    pytest-xdist (make test) the workers share one run: the first to need it makes it under
    a lock, at the depth of a worker's own temporary folders (test_faults copies it there);
    a failed run fails every worker's tests with its message, without a second attempt."""
    from test_workflow import CONFIG, TINY, smk, workdir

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
