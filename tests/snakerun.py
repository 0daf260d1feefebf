"""Snakemake's command line run in a forked child of a process that has imported it.

A test that runs the workflow pays Snakemake's start before its own work: the import of
Snakemake and of every installed plugin (the slurm executor's loads pandas), about 1.8 s of
CPU, the same in each of the suite's runs. :func:`run` takes the child from a
``forkserver`` that imported them once and built the plugin registries
(:mod:`snakemake_plugins`), sets the child's working directory, environment and
``sys.argv``, and calls ``snakemake.cli.main`` with the arguments, its output sent to files:
Snakemake's own start, what it reads and its exit status are those of ``python -m snakemake``,
only the imports and the plugins' collection are shared. The package under test is not
imported ahead: each run imports it as a fresh process would, from the PYTHONPATH of the
run's environment (the child's module search path is rebuilt with it, as a fresh
interpreter builds it).
"""
import importlib
import multiprocessing
import multiprocessing.forkserver
import os
import subprocess
import sys
import tempfile
import threading
from pathlib import Path

PRELOAD = ["snakemake.cli", "snakemake.api", "snakemake.workflow", "snakemake.persistence",
           "snakemake.scheduling.job_scheduler", "snakemake_plugins"]
_context = None
_starting = threading.Lock()  # first runs from two threads (test_badinput_workflow) start one server


def _forkserver():
    global _context
    with _starting:  # and neither reads the other's PYTHONPATH below as the one to restore
        if _context is None:
            _context = _start_server()
    return _context


def _start_server():
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload(PRELOAD)
    # The server imports PRELOAD from a module search path built from the environment
    # alone (Python 3.11 drops the sys.path it is handed, and a module it cannot import is
    # skipped without a word): tests/ goes on its PYTHONPATH while it starts, and each
    # child's search path is rebuilt without it (_child).
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join(filter(None, [str(Path(__file__).parent), old]))
    try:
        multiprocessing.forkserver.ensure_running()
    finally:
        if old is None:
            del os.environ["PYTHONPATH"]
        else:
            os.environ["PYTHONPATH"] = old
    return context


def _search_path(old: str | None, new: str | None) -> list[str]:
    """``sys.path`` with the entries of PYTHONPATH ``old`` (the server's) replaced by those of
    ``new``, in their place: after the script's directory, ahead of the standard library."""
    def entries(value):
        return [os.path.abspath(p) for p in (value or "").split(os.pathsep) if p]

    drop = set(entries(old))
    kept = [p for p in sys.path if not (p and os.path.abspath(p) in drop)]
    return kept[:1] + entries(new) + kept[1:]


def _child(args, cwd, env, out, err):
    if env.get("PYTHONPATH") != os.environ.get("PYTHONPATH"):
        assert not any(m == "gyroakf" or m.startswith("gyroakf.") for m in sys.modules)
        sys.path[:] = _search_path(os.environ.get("PYTHONPATH"), env.get("PYTHONPATH"))
        importlib.invalidate_caches()
    for fd, path in ((1, out), (2, err)):
        os.dup2(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), fd)
    os.chdir(cwd)
    os.environ.clear()
    os.environ.update(env)
    sys.argv = [sys.executable, "-m", "snakemake", *args]
    import snakemake.workflow
    from snakemake.cli import main

    snakemake.workflow.Workflow._rundir = str(Path.cwd())  # read at Snakemake's import otherwise
    code = 1
    try:
        main(args)
    except SystemExit as e:
        code = e.code if isinstance(e.code, int) else int(e.code is not None)
    except BaseException:
        import traceback

        traceback.print_exc()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def run(args, cwd, env) -> subprocess.CompletedProcess:
    """``python -m snakemake *args`` in ``cwd`` with environment ``env``, as
    ``subprocess.run(..., capture_output=True, text=True)`` returns it."""
    with tempfile.TemporaryDirectory() as tmp:
        out, err = Path(tmp, "stdout"), Path(tmp, "stderr")
        p = _forkserver().Process(target=_child, args=(list(args), str(cwd), dict(env), out, err))
        p.start()
        p.join()
        return subprocess.CompletedProcess([sys.executable, "-m", "snakemake", *args], p.exitcode,
                                           out.read_text(), err.read_text())
