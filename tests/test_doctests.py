"""The Examples sections of the docstrings run as written (doctest), on the modules a user
calls first; each is a few seconds at most."""
import doctest
import importlib

import pytest

MODULES = ["gyroakf.noise.variance", "gyroakf.noise.timeseries", "gyroakf.noise.allan", "gyroakf.noise.gmwm",
           "gyroakf.filters.kalman", "gyroakf.experiments.characterize", "gyroakf.experiments.plotting",
           "gyroakf.report.pages"]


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
