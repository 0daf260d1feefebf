"""Snakemake's command line run in a forked child of a process that has imported it.

A test that runs the workflow pays Snakemake's start before its own work: the import of
Snakemake and of every installed plugin (the slurm executor's loads pandas), about 1.8 s of
CPU, the same in each of the suite's runs. :func:`run` takes the child from a
``forkserver`` that imported them once, sets the child's working directory, environment and
``sys.argv``, and calls ``snakemake.cli.main`` with the arguments, its output sent to files:
Snakemake's own start, what it reads and its exit status are those of ``python -m snakemake``,
only the import is shared. The package under test is not imported ahead (each run imports it
as a fresh process would), and a run whose environment changes PYTHONPATH, which decides what
a fresh process imports, is refused: start a process for it.
"""
import multiprocessing
import os
import subprocess
import sys
import tempfile
from pathlib import Path

PRELOAD = ["snakemake.cli", "snakemake.api", "snakemake.workflow", "snakemake.persistence",
           "snakemake.scheduling.job_scheduler"]
_context = None


def _forkserver():
    global _context
    if _context is None:
        _context = multiprocessing.get_context("forkserver")
        _context.set_forkserver_preload(PRELOAD)
    return _context


def _child(args, cwd, env, out, err):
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
    if env.get("PYTHONPATH") != os.environ.get("PYTHONPATH"):
        raise ValueError("a run with another PYTHONPATH imports other code: run it in a fresh process")
    with tempfile.TemporaryDirectory() as tmp:
        out, err = Path(tmp, "stdout"), Path(tmp, "stderr")
        p = _forkserver().Process(target=_child, args=(list(args), str(cwd), dict(env), out, err))
        p.start()
        p.join()
        return subprocess.CompletedProcess([sys.executable, "-m", "snakemake", *args], p.exitcode,
                                           out.read_text(), err.read_text())
