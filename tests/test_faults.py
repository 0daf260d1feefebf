"""Interrupted runs resume to the same bytes; fresh runs are byte-identical; SLURM dry-run."""
import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from test_workflow import CONFIG, ROOT, SNAKEMAKE, TINY, smk, workdir

COMPARED = (".csv", ".json", ".md", ".png", ".ipynb", ".yaml")


def content(p: Path) -> bytes:
    """A file's bytes; an executed notebook without what the format stamps (execution times)."""
    if p.suffix != ".ipynb":
        return p.read_bytes()
    nb = json.loads(p.read_text())
    for c in nb["cells"]:
        c["metadata"].pop("execution", None)
    return json.dumps(nb, sort_keys=True).encode()


def digests(results: Path) -> dict:
    return {str(p.relative_to(results)): hashlib.sha256(content(p)).hexdigest()
            for p in sorted(results.rglob("*")) if p.suffix in COMPARED}


def running_script(group: int, name: str) -> bool:
    """Whether a process of the process group runs the rule script ``name`` (its cmdline)."""
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            pgrp = int(stat.read_text().rsplit(")", 1)[1].split()[2])
            cmd = (stat.parent / "cmdline").read_bytes()
        except (OSError, ValueError, IndexError):
            continue  # ended meanwhile
        if pgrp == group and f".{name}.py".encode() in cmd:
            return True
    return False


# (rule, its script, the outputs removed first): the Monte Carlo summary (two tables and a
# figure), near the end of the DAG, so that the resumed run is seconds; the Allan stage,
# whose rerun takes the notebooks after it along (slow: their rerun is most of a minute).
MONTE_CARLO = ("monte_carlo", "monte_carlo",
               ("tables/monte_carlo.csv", "tables/monte_carlo_summary.csv", "figures/monte_carlo.png"))
ALLAN = ("allan_tiny_sim", "allan", ("allan",))


def interrupted_run(d: Path, rule: str, script: str, outputs: tuple[str, ...]) -> None:
    """In a copy of a finished run, ``rule`` forced to run again (its ``outputs`` removed),
    and with it the jobs after it: SIGINT the workflow once that job's script is running
    (its process, not its outputs, which Snakemake may make first), then run it again; a
    run that ends otherwise fails with Snakemake's output."""
    for f in outputs:
        path = d / "results/tiny-sim" / f
        shutil.rmtree(path) if path.is_dir() else path.unlink()
    env = dict(os.environ, PATH=f"{Path(sys.executable).parent}:{os.environ['PATH']}")
    out = d / "interrupted_run.log"
    with open(out, "w") as log:
        # SIGINT as a terminal delivers it: a suite started in the background by a script
        # (`make test &`, a CI runner) inherits SIGINT ignored, and so would the run, which
        # then finished despite the signal.
        p = subprocess.Popen(SNAKEMAKE + ["--forcerun", rule], cwd=d, env=env, stdout=log,
                             stderr=subprocess.STDOUT, start_new_session=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
        deadline = time.time() + 120
        while not running_script(p.pid, script) and p.poll() is None and time.time() < deadline:
            time.sleep(0.02)
        assert p.poll() is None, f"run ended (rc {p.returncode}) before its {rule} job ran:\n" \
                                 f"{out.read_text()[-3000:]}"
        os.killpg(p.pid, signal.SIGINT)
        assert p.wait(timeout=120) != 0, f"run finished despite the signal:\n{out.read_text()[-3000:]}"
    smk(d, "--rerun-incomplete")


def resumed(fresh: Path, tmp_path_factory, case) -> tuple[dict, dict]:
    """Digests of the fresh run (never modified by the tests that read it) and of a copy
    interrupted in ``case`` and resumed; the copy at the fresh run's depth, so that the code
    inputs' relative paths are the same."""
    b = tmp_path_factory.mktemp("interrupted")
    shutil.copytree(fresh, b, symlinks=True, dirs_exist_ok=True)
    interrupted_run(b, *case)
    return digests(fresh / "results"), digests(b / "results")


def assert_same_outputs(a: dict, b: dict) -> None:
    assert len(a) > 30 and set(a) == set(b)
    differ = [k for k in a if a[k] != b[k]]
    assert not differ, differ


def test_interrupted_run_resumes_to_identical_outputs(tiny, tmp_path_factory):
    assert_same_outputs(*resumed(tiny, tmp_path_factory, MONTE_CARLO))


@pytest.mark.slow
def test_interrupted_allan_stage_resumes_to_identical_outputs_and_notebooks(tiny, tmp_path_factory):
    assert_same_outputs(*resumed(tiny, tmp_path_factory, ALLAN))


def test_no_temporary_files_left(tiny):
    # The fresh run itself (not a resumed copy).
    assert not [k for k in digests(tiny / "results") if Path(k).name.startswith(".")]


def test_slurm_profile_dry_run_two_datasets(tmp_path):
    second = dict(TINY, name="tiny-sim-2")
    cfg = dict(CONFIG, datasets=["tiny-sim.yaml", "tiny-sim-2.yaml"])
    d = workdir(tmp_path, {"tiny-sim": TINY, "tiny-sim-2": second}, cfg)
    out = smk(d, "-n", "--profile", str(ROOT / "profiles/slurm")).stdout
    assert "results/tiny-sim/reproduction.md" in out and "results/tiny-sim-2/reproduction.md" in out
