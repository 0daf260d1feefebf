"""The Examples sections of the docstrings run as written (doctest), on the modules a user
calls first; each is a few seconds at most."""
import doctest
import importlib

import pytest

MODULES = ["gyroakf.common.paper", "gyroakf.cli.compile", "gyroakf.common.schemas", "gyroakf.io.readers",
           "gyroakf.io.calibration", "gyroakf.noise.variance", "gyroakf.noise.timeseries",
           "gyroakf.noise.allan", "gyroakf.noise.gmwm", "gyroakf.noise.gmwm_nested", "gyroakf.noise.ieee952",
           "gyroakf.noise.wavelet",
           "gyroakf.noise.temperature", "gyroakf.noise.record_plan", "gyroakf.noise.records",
           "gyroakf.io.ingest", "gyroakf.io.quality",
           "gyroakf.filters.kalman", "gyroakf.filters.sage_husa", "gyroakf.filters.lowpass",
           "gyroakf.experiments.characterize", "gyroakf.experiments.metrics",
           "gyroakf.experiments.plotting", "gyroakf.report.pages", "gyroakf.report.markdown",
           "gyroakf.noise.dynamic_allan",
           "gyroakf.experiments.dynamic_allan", "gyroakf.pipeline.codedeps", "gyroakf.cli.main",
           "gyroakf.cli.compile"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0, f"{name} has no Examples"
    assert result.failed == 0, f"{result.failed} of {result.attempted} examples of {name} failed"


def test_every_module_with_examples_is_run():
    """A module whose docstrings hold an example is in MODULES."""
    from pathlib import Path

    import gyroakf

    pkg = Path(gyroakf.__file__).parent
    found = {"gyroakf." + ".".join(f.relative_to(pkg).with_suffix("").parts)
             for f in pkg.rglob("*.py") if ">>> " in f.read_text(encoding="utf-8")}
    assert found <= set(MODULES), sorted(found - set(MODULES))


@pytest.mark.parametrize("sub", __import__("gyroakf").SUBPACKAGES)
def test_each_subpackage_names_where_to_start_and_each_has_an_example(sub):
    """The functions a subpackage's docstring lists under "Start here:" (the first on their
    API pages, docs/_ext/gyroakf_docs.py) exist and have an Examples section that runs."""
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "docs" / "_ext"))
    from gyroakf_docs import entry_points

    starts = entry_points(sub)
    assert starts, f"gyroakf.{sub} lists no function under 'Start here:'"
    for name, _ in starts:
        module, _, func = name.rpartition(".")
        doc = getattr(importlib.import_module(module), func).__doc__ or ""
        assert "Examples\n    --------" in doc and ">>> " in doc, f"{name}: no Examples section"
        assert module in MODULES, f"{module} (of {name}) is not in MODULES"
