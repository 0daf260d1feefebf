"""One home each: no paper number outside gyroakf.common.paper (and its data file), no unit factor
outside gyroakf.common.units. Docstrings and comments may quote them; code and output text may not."""
import ast
import re
from pathlib import Path

import pytest

from gyroakf.common import paper
from gyroakf.pipeline import codedeps

ROOT = Path(__file__).resolve().parents[1]
CODE = sorted([*ROOT.glob("src/gyroakf/**/*.py"), *ROOT.glob("scripts/*.py"),
               *ROOT.glob("workflow/rules/*.smk"), *ROOT.glob("notebooks/*.ipynb")])


def python_source(path: Path) -> str:
    """A module's or script's text; a notebook's code cells."""
    return codedeps.script_source(path)


def _texts(values):
    """The distinctive printed paper numbers: three or more significant digits, or two below 0.1."""
    out = set()
    for v in values:
        text = getattr(v, "text", None)
        if text is None or isinstance(v, bool) or not isinstance(v, float):
            continue
        digits = len(text.lstrip("-0.").replace(".", ""))
        if digits >= 3 or (digits == 2 and 0 < abs(v) < 0.1):
            out.add(text.lstrip("-"))
    return out


def _walk(x):
    if isinstance(x, dict):
        for v in x.values():
            yield from _walk(v)
    elif isinstance(x, list):
        for v in x:
            yield from _walk(v)
    else:
        yield x


PAPER = _texts(_walk(paper.numbers())) | {
    p.split("%")[0] for block in paper.numbers().values() if isinstance(block, dict)
    for p in block.get("printed_percent", {}).values() if "." in p.split("%")[0]}


def code_constants(path: Path):
    """(line, value) of every constant in the code that is not a docstring."""
    src = python_source(path)
    if path.suffix == ".smk":  # Snakemake syntax: only the Python-looking lines matter here
        for i, line in enumerate(src.splitlines(), 1):
            for m in re.finditer(r"(?<![\w.])\d+\.\d+|\"[^\"]*\"", line.split("#")[0]):
                yield i, m.group(0)
        return
    tree = ast.parse(src)
    docs = {id(n.body[0].value) for n in ast.walk(tree)
            if isinstance(n, (ast.Module, ast.FunctionDef, ast.ClassDef, ast.AsyncFunctionDef))
            and n.body and isinstance(n.body[0], ast.Expr) and isinstance(n.body[0].value, ast.Constant)}
    for n in ast.walk(tree):
        if isinstance(n, ast.Constant) and id(n) not in docs and not isinstance(n.value, bool):
            yield n.lineno, n.value


@pytest.mark.parametrize("path", [p for p in CODE if p.name != "paper.py"],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_no_paper_number_outside_its_home(path):
    bad = []
    for line, v in code_constants(path):
        text = v if isinstance(v, str) else repr(v)
        for num in PAPER:
            if re.search(rf"(?<![\w.]){re.escape(num)}(?![\w])", text):
                bad.append(f"{path.name}:{line}: {num}")
    assert not bad


# deg/h per deg/s, sqrt(s) per sqrt(h), deg per rad, ms per s: as floats; 3600 and 180 also as
# integers (60 as an integer is a text width or an angle of tick labels, 1000 a count, not a unit).
UNIT_FACTORS = {(float, 3600.0), (float, 60.0), (float, 180.0), (int, 3600), (int, 180),
                (float, 57.29577951308232), (float, 0.017453292519943295), (float, 1000.0)}
UNIT_NAMES = {"dps", "rps", "rpm", "dph", "ms", "s", "h"}
NOT_UNITS = {"mle.py": {1000.0}}  # the likelihood's penalty weight outside the admissible set


@pytest.mark.parametrize("path", [p for p in CODE if p.name != "units.py" and p.suffix != ".smk"],
                         ids=lambda p: str(p.relative_to(ROOT)))
def test_no_unit_factor_outside_units(path):
    tree = ast.parse(python_source(path))
    bad = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Constant)
           and (type(n.value), n.value) in UNIT_FACTORS and n.value not in NOT_UNITS.get(path.name, ())]
    bad += [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Attribute)
            and n.attr in ("deg2rad", "rad2deg", "radians", "degrees")]
    # a table of units (the reference's 'rpm': 6.0 deg/s) names its factors from units.py
    bad += [v.lineno for n in ast.walk(tree) if isinstance(n, ast.Dict)
            for k, v in zip(n.keys, n.values) if isinstance(k, ast.Constant) and k.value in UNIT_NAMES
            and isinstance(v, ast.Constant) and isinstance(v.value, float) and v.value != 1.0]
    assert not bad, f"{path.name}: lines {bad}"


def test_the_paper_keeps_its_printed_text():
    t2 = paper.numbers()["constant_rate_40dps"]
    assert t2["akf_variance"] == 0.004 and t2["akf_variance"].text == "0.0040"
    assert "0.0040" in PAPER and "31.5" in PAPER
