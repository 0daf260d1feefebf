"""The documentation: its column lists match the tables a workflow run writes, its
generated references cover every schema key and command-line option, and (slow) the site
builds with warnings as errors."""
import argparse
import csv
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "docs" / "_ext"))

import gyroakf_docs  # noqa: E402


def test_documented_columns_are_the_tables_columns(tiny):
    columns = yaml.safe_load((ROOT / "docs" / "columns.yaml").read_text())
    tables = sorted((tiny / "results" / "tiny-sim" / "tables").glob("*.csv"))
    assert len(tables) > 10
    for t in tables:
        with open(t) as f:
            header = next(csv.reader(f))
        assert t.name in columns, f"{t.name} is not in docs/columns.yaml"
        assert columns[t.name] == header, t.name


def test_schema_reference_lists_every_key_with_its_default():
    for name in ("manifest", "config"):
        schema = yaml.safe_load((ROOT / "workflow" / "schemas" / f"{name}.schema.yaml").read_text())
        rows = {r[0]: r for r in gyroakf_docs.schema_rows(schema, schema)}
        text = gyroakf_docs.schema_reference(ROOT / "workflow" / "schemas" / f"{name}.schema.yaml")
        for key, node in schema["properties"].items():
            assert key in rows and f"| `{key}` |" in text
            for sub, child in node.get("properties", {}).items():
                assert f"{key}.{sub}" in rows
                assert (rows[f"{key}.{sub}"][2] != "") == ("default" in child), (key, sub)
    schema = yaml.safe_load((ROOT / "workflow" / "schemas" / "manifest.schema.yaml").read_text())
    rows = {r[0]: r for r in gyroakf_docs.schema_rows(schema, schema)}
    assert rows["reader.time_tick_s"][1:3] == ("number (> 0)", "`1.0`")
    assert rows["constant_rate_logs[].files[].t_start_s"][1] == "number (>= 0)"  # through $ref and oneOf
    assert rows["name"][3] == "yes" and rows["axis"][3] == ""


def test_the_example_manifests_are_valid():
    """The manifests a newcomer copies from the README and the docs pass the schema."""
    import re

    from gyroakf.common.schemas import SCHEMA_DIR
    from gyroakf.io.validation import check_schema

    for page in ("README.md", "docs/own-gyroscope.md"):
        (example,) = re.findall(r"```yaml\n(name: my-gyro.*?)```", (ROOT / page).read_text(), re.S)
        check_schema(yaml.safe_load(example), SCHEMA_DIR / "manifest.schema.yaml", page)


def test_cli_reference_lists_every_option():
    from gyroakf.cli.main import build_parser

    text = gyroakf_docs.cli_reference()
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    for name, p in sub.choices.items():
        assert f"## `gyroakf {name}`" in text
        for a in p._actions:
            if a.option_strings and a.dest != "help":
                assert f"| `{a.option_strings[0]}`" in text, (name, a.option_strings)


@pytest.mark.slow
def test_docs_build_without_warnings(tmp_path):
    """make docs in a copy of the tree (its _generated/ and _build/ stay out of the checkout)."""
    for name in ("docs", "workflow", "notebooks", "config", "src"):
        shutil.copytree(ROOT / name, tmp_path / name,
                        ignore=shutil.ignore_patterns("_build", "_generated", "__pycache__", "*.egg-info"))
    shutil.copy(ROOT / "config.yaml", tmp_path / "config.yaml")
    p = subprocess.run([sys.executable, "-m", "sphinx", "-W", "--keep-going", "-b", "html", "-q",
                        "docs", "docs/_build/html"], cwd=tmp_path, capture_output=True, text=True,
                       timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    html = tmp_path / "docs" / "_build" / "html"
    for page in ("index", "getting-started", "own-gyroscope", "cli", "outputs", "method", "api",
                 "benchmarks", "robustness", "notebooks"):
        assert (html / f"{page}.html").exists(), page
    ref = (html / "own-gyroscope.html").read_text()
    assert "time_tick_s" in ref and "bootstrap_replicas" in ref
    assert "without outputs" in (html / "notebooks.html").read_text()  # no results/ in the copy
    assert len(list((html / "_generated" / "api").glob("gyroakf.*.html"))) > 40


def test_api_pages_show_the_entry_points_first_and_each_function_before_its_helpers():
    """A module's API page: the subpackage's "Start here" functions first, then every
    function before the functions of its module it calls (tests/test_doctests.py checks
    that those functions have examples)."""
    order = [name for name, _ in gyroakf_docs.page_order("gyroakf.filters.kalman", ["kf_and_akf"])]
    assert order[0] == "kf_and_akf"
    assert order.index("run_filter") < order.index("kf_core")  # run_filter calls kf_core
    steps = [name for name, _ in gyroakf_docs.page_order("gyroakf.filters.steps", [])]
    assert steps.index("update_and_record") < steps.index("store_matrix")
    from gyroakf.filters import kalman

    assert sorted(order) == sorted(n for n in vars(kalman) if not n.startswith("_")
                                   and getattr(getattr(kalman, n), "__module__", "") == kalman.__name__)
    page = gyroakf_docs.module_page("gyroakf.filters.kalman", "filters", "filters", ["kf_and_akf"])
    assert page.index(".. autofunction:: gyroakf.filters.kalman.kf_and_akf") < \
        page.index(".. autofunction:: gyroakf.filters.kalman.kf_core")
