import matplotlib
import pytest

matplotlib.use("Agg")


@pytest.fixture(scope="session")
def tiny(tmp_path_factory):
    """The workflow run once on the tiny simulated dataset, shared by the end-to-end tests
    (test_workflow reads it, test_faults compares an interrupted run with it)."""
    from test_workflow import CONFIG, TINY, smk, workdir

    d = workdir(tmp_path_factory.mktemp("wf"), {"tiny-sim": TINY}, CONFIG)
    smk(d)
    return d
