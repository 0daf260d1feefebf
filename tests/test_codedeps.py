"""Code inputs are computed: each rule depends on exactly the package files its script imports,
editing a module reruns exactly the jobs that import it, moving the project reruns nothing,
and compiled code follows an edit of a function inlined from another module."""
import functools
import os
import re
import shutil
import subprocess
import sys
from modulefinder import ModuleFinder
from pathlib import Path

import pytest
import snakerun
import yaml
from test_workflow import CONFIG, TINY, copy_workflow

from gyroakf.pipeline import codedeps

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
PKG = SRC / "gyroakf"
SCRIPTS = sorted((ROOT / "scripts").glob("*.py"))


@functools.cache  # a rule's script is scanned once, not once per output of its jobs
def imported_by(script: Path, src: Path = SRC) -> frozenset[str]:
    """Package files a script (or notebook) imports, by an independent method: modulefinder
    scans the bytecode (function-local imports included); only the package is on its path."""
    finder = ModuleFinder(path=[str(src)])
    if script.suffix == ".ipynb":
        code = compile(codedeps.script_source(script), str(script), "exec")
        finder.scan_code(code, finder.add_module("__main__"))
    else:
        finder.run_script(str(script))
    files = {Path(m.__file__) for name, m in finder.modules.items()
             if name.split(".")[0] == "gyroakf" and m.__file__}
    # Data files are read, not imported: the module that names one depends on it.
    data = {f for f in (src / "gyroakf").rglob("*.yaml")}
    files |= {d for d in data for f in list(files) if d.name in f.read_text()}
    return frozenset(str(f.relative_to(src.parent)) for f in files)


@pytest.mark.parametrize("script", SCRIPTS, ids=lambda p: p.stem)
def test_code_inputs_are_the_import_closure(script):
    assert set(codedeps.code_inputs(script, start=ROOT)) == imported_by(script)


def test_every_module_is_in_the_graph_and_paths_are_relative():
    files = [f for f in PKG.rglob("*.py") if "__pycache__" not in f.parts]
    assert {codedeps.module_file(m) for m in codedeps.graph()} == set(files)
    files = codedeps.code_inputs(ROOT / "scripts/filter_run.py", start=ROOT)
    assert all(not os.path.isabs(f) for f in files)
    # What the hand-written lists missed: kalman imports variance and paper, mle timeseries;
    # and Python runs each subpackage's __init__ before its modules.
    assert "src/gyroakf/noise/variance.py" in files and "src/gyroakf/common/paper.py" in files
    assert {"src/gyroakf/__init__.py", "src/gyroakf/filters/__init__.py"} <= set(files)
    assert "src/gyroakf/noise/timeseries.py" in codedeps.code_inputs(ROOT / "scripts/mle_noise.py",
                                                                       start=ROOT)


def copy_project(dst: Path) -> Path:
    copy_workflow(dst, "src")
    (dst / "tiny-sim.yaml").write_text(yaml.safe_dump(TINY))
    (dst / "config.yaml").write_text(yaml.safe_dump(CONFIG))
    return dst


def snakemake(cwd: Path, *args) -> str:
    env = dict(os.environ, PYTHONPATH=str(cwd / "src"),
               PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    p = snakerun.run(["--cores", "1", *args], cwd, env)
    assert p.returncode == 0, p.stdout[-3000:] + p.stderr[-3000:]
    return p.stdout + p.stderr


def summary(project: Path, *args) -> dict[str, dict]:
    """Every output of the DAG with its rule, recorded input files and plan
    (snakemake --detailed-summary)."""
    lines = snakemake(project, "--detailed-summary", *args).splitlines()
    head = next(ln for ln in lines if ln.startswith("output_file\t")).split("\t")
    rows = [dict(zip(head, ln.split("\t"))) for ln in lines if ln.startswith("results/")]
    return {r["output_file"]: {"rule": r["rule"], "plan": r["plan"],
                               "input": set(r["input-file(s)"].split(","))} for r in rows}


def rule_scripts(project: Path) -> dict[str, Path]:
    """Rule name -> its script or notebook, read from the rule files. A rule written once per
    dataset (`rule:` with `name: f"<stage>_{rule_id(_ds)}"`) is listed under its stage name."""
    out = {}
    for smk in (project / "workflow/rules").glob("*.smk"):
        text = smk.read_text()
        for name, body in re.findall(r"(?ms)^rule (\w+):\n(.*?)(?=^rule |\Z)", text):
            out[name] = project / re.search(SCRIPT, body).group(1)
        for stage, body in re.findall(r'(?ms)^ +rule:\n +name:\n +f"(\w+?)_\{rule_id\(_ds\)\}"'
                                      r"(.*?)(?=^ *rule|\Z)", text):
            out[stage] = project / re.search(SCRIPT, body).group(1)
    return out


SCRIPT = r'(?:script|notebook):\n\s+"\.\./\.\./([^"]+)"'


def script_of(scripts: dict[str, Path], rule: str) -> Path:
    return scripts.get(rule) or next(p for stage, p in scripts.items() if rule.startswith(stage + "_"))


def job_imports(job: dict, scripts: dict[str, Path], project: Path) -> set[str]:
    """What a job's script imports, and each notebook it executes (its notebooks/ inputs)."""
    run = [script_of(scripts, job["rule"])] + [project / f for f in job["input"]
                                               if f.startswith("notebooks/")]
    return set().union(*(imported_by(p, project / "src") for p in run))


@pytest.fixture(scope="module")
def faked(tmp_path_factory):
    """A copy of the project whose every output exists and is up to date (snakemake --touch)."""
    proj = copy_project(tmp_path_factory.mktemp("deps") / "a")
    for out in summary(proj):
        (proj / out).parent.mkdir(parents=True, exist_ok=True)
        (proj / out).touch()
        os.utime(proj / out, (1e9, 1e9))  # older than the code: --touch records every job
    snakemake(proj, "--touch")
    return proj


def test_each_rule_lists_its_scripts_imports(faked):
    scripts = rule_scripts(faked)
    for out, job in summary(faked).items():
        code = {f for f in job["input"] if f.startswith("src/")}
        assert code == job_imports(job, scripts, faked), job["rule"]
        assert job["plan"] == "no update", out


@pytest.mark.slow
def test_editing_each_module_reruns_exactly_its_importers(faked, tmp_path):
    """Edit each package file in turn and read the plan: exactly the outputs of the jobs whose
    scripts import it, and everything downstream of them, are to be updated. Moving the
    project reruns nothing."""
    before = summary(faked)
    moved = faked.rename(tmp_path / "moved")
    jobs = summary(moved)  # every rerun trigger, the input set included
    # Same input names after the move (what snakemake's input trigger compares), nothing to do.
    assert {o: j["input"] for o, j in jobs.items()} == {o: j["input"] for o, j in before.items()}
    assert {j["plan"] for j in jobs.values()} == {"no update"}
    scripts = rule_scripts(moved)
    imports = {o: job_imports(j, scripts, moved) for o, j in jobs.items()}
    pkg = moved / "src/gyroakf"
    for f in sorted(pkg.rglob("*.py")) + [pkg / "data/reported_numbers.yaml"]:
        name = str(f.relative_to(moved))
        expected = {o for o in jobs if name in imports[o]}
        while True:  # and everything downstream
            more = {o for o, j in jobs.items() if j["input"] & expected} - expected
            if not more:
                break
            expected |= more
        text, st = f.read_text(), f.stat()
        f.write_text(text + "\n# edited\n")
        try:
            plan = {o for o, j in summary(moved, "--rerun-triggers", "mtime").items()
                    if j["plan"] == "update pending"}
        finally:
            f.write_text(text)
            os.utime(f, ns=(st.st_atime_ns, st.st_mtime_ns))
        assert plan == expected, name


def run_loglik(src: Path) -> float:
    code = ("import numpy as np; from gyroakf.filters import mle; "
            "z = np.sin(np.arange(500) / 7.0) + np.cos(np.arange(500) / 3.0); "
            "print(repr(mle.kf_loglik(z, [1.2, -0.3], 0.01, 0.02, p0=0.05)), "
            "repr(mle.kf_loglik(z, [1.2, -0.3], 0.02, 0.02, p0=0.05)))")
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "GYROAKF_"))}
    p = subprocess.run([sys.executable, "-c", code], env=dict(env, PYTHONPATH=str(src)),
                       capture_output=True, text=True, check=True)
    return [float(x) for x in p.stdout.split()]


@pytest.mark.slow
def test_compiled_code_follows_an_edit_of_an_inlined_function(tmp_path):
    """mle's compiled likelihood inlines steps.predict_step. Doubling q inside predict_step
    must give, from the on-disk cache, the likelihood of the original code at 2 q."""
    shutil.copytree(SRC, tmp_path / "src", ignore=shutil.ignore_patterns("__pycache__"))
    ll_q, ll_2q = run_loglik(tmp_path / "src")
    steps = tmp_path / "src/gyroakf/filters/steps.py"
    text = steps.read_text()
    head, body = text.split("\ndef predict_step(", 1)
    body, rest = body.split("\ndef ", 1)  # predict_step alone (the register steps have a p00 = q too)
    assert body.count("    p00 = q\n") == 1
    steps.write_text(head + "\ndef predict_step(" + body.replace("    p00 = q\n", "    p00 = 2.0 * q\n")
                     + "\ndef " + rest)
    assert run_loglik(tmp_path / "src")[0] == ll_2q != ll_q


def test_the_kept_graph_follows_an_edit(tmp_path, monkeypatch):
    pkg = tmp_path / "gyroakf"
    (pkg / "data").mkdir(parents=True)
    (pkg / "s").mkdir()
    (pkg / "data" / "numbers.yaml").write_text("x: 1\n")
    (pkg / "s" / "__init__.py").write_text("")
    (pkg / "s" / "a.py").write_text("from . import b\n")
    (pkg / "s" / "b.py").write_text("X = 1\n")
    (pkg / "c.py").write_text("def f():\n    from gyroakf.s.a import X\n")
    monkeypatch.setattr(codedeps, "PKG_DIR", pkg)
    graph = {"s": {"__init__"}, "s.a": {"s.b", "s", "__init__"}, "s.b": {"s", "__init__"},
             "c": {"s.a", "s", "__init__"}}
    for expected in (graph, graph):  # parsed, then kept
        codedeps.graph.cache_clear()
        assert codedeps.graph() == expected
    assert len(list((pkg / "__pycache__").glob("codedeps-*.json"))) == 1
    (pkg / "s" / "b.py").write_text('PATH = "numbers.yaml"\n')
    codedeps.graph.cache_clear()
    assert codedeps.graph()["s.b"] == {"s", "__init__", "data/numbers.yaml"}
    codedeps.graph.cache_clear()


def test_an_import_of_no_module_stops_naming_the_script(tmp_path, monkeypatch):
    pkg = tmp_path / "gyroakf"
    (pkg / "s").mkdir(parents=True)
    (pkg / "__init__.py").write_text("")
    (pkg / "s" / "__init__.py").write_text("")
    (pkg / "s" / "a.py").write_text("def f():\n    from gyroakf.kalman import x\n")
    script = tmp_path / "job.py"
    script.write_text("import gyroakf\nfrom gyroakf.s import a\n")
    monkeypatch.setattr(codedeps, "PKG_DIR", pkg)
    codedeps.graph.cache_clear()
    with pytest.raises(ValueError, match=r"job.py: imports gyroakf.kalman, which is no module"):
        codedeps.code_inputs(script, start=tmp_path)
    (pkg / "s" / "a.py").write_text("X = 1\n")
    codedeps.graph.cache_clear()
    assert codedeps.code_inputs(script, start=tmp_path) == [
        "gyroakf/__init__.py", "gyroakf/s/__init__.py", "gyroakf/s/a.py"]
    codedeps.graph.cache_clear()


def test_a_snakemake_run_of_a_copy_imports_the_copys_package(tmp_path):
    """The forked Snakemake (tests/snakerun.py) of a run whose PYTHONPATH names a copy's src
    searches it where a fresh interpreter would: after the script's directory, ahead of the
    standard library, the server's own PYTHONPATH dropped; and the Snakefile of the copy
    imports the copy's gyroakf."""
    old, new = str(tmp_path / "old"), f"{tmp_path / 'a'}{os.pathsep}{tmp_path / 'b'}"
    path = snakerun._search_path(old, new)
    first = [p for p in sys.path if os.path.abspath(p) != old][:1]
    assert path[:3] == first + [str(tmp_path / "a"), str(tmp_path / "b")] and old not in path
    proj = copy_project(tmp_path / "copy")
    (proj / "Snakefile").write_text("import gyroakf\nprint('package at', gyroakf.__file__)\n"
                                    "rule all:\n    input: []\n")
    assert f"package at {proj / 'src/gyroakf/__init__.py'}" in snakemake(proj)


def test_a_forked_run_has_the_plugins_built_and_a_fresh_runs_search_path(tmp_path):
    """The forked Snakemake's server imported tests/snakemake_plugins.py (a module it cannot
    import it skips without a word), and the run searches modules where a fresh
    ``python -m snakemake`` would, without tests/ on its path."""
    (tmp_path / "Snakefile").write_text(
        "import json, sys\n"
        "seen = {'plugins': 'snakemake_plugins' in sys.modules, 'path': sys.path}\n"
        "json.dump(seen, open('seen.json', 'w'))\n"
        "rule all:\n    input: []\n")
    p = snakerun.run(["--cores", "1"], tmp_path, dict(os.environ))
    assert p.returncode == 0, p.stderr[-2000:]
    import json

    seen = json.loads((tmp_path / "seen.json").read_text())
    assert seen["plugins"] is True
    assert str(Path(snakerun.__file__).resolve().parent) not in map(os.path.abspath, seen["path"])
