import fcntl
import os
import shutil

import matplotlib

matplotlib.use("Agg")


import pytest  # noqa: E402

from gyroakf import paper  # noqa: E402
from gyroakf import timeseries as ts  # noqa: E402
from gyroakf.io import write_json  # noqa: E402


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
    a lock, at the depth of a worker's own temporary folders (test_faults copies it there)."""
    from test_workflow import CONFIG, TINY, smk, workdir

    if not os.environ.get("PYTEST_XDIST_WORKER"):
        d = workdir(tmp_path_factory.mktemp("wf"), {"tiny-sim": TINY}, CONFIG)
        smk(d)
        return d
    shared = tmp_path_factory.getbasetemp().parent / "shared"
    shared.mkdir(exist_ok=True)
    d = shared / "wf"
    with open(shared / "wf.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not (shared / "wf.done").exists():
            shutil.rmtree(d, ignore_errors=True)  # a worker's failed attempt
            smk(workdir(d, {"tiny-sim": TINY}, CONFIG))
            (shared / "wf.done").touch()
    return d
