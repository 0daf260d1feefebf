"""Glue for the rule scripts: one-line errors, a log file, headless plotting."""

from __future__ import annotations

import atexit
import logging
import os
import sys
import threading
import warnings

from .io import DataError


def run(main, smk) -> None:
    """Call ``main(smk)``; on bad input print one line naming the file and exit 1.

    Snakemake then removes the job's (atomically written, so never partial) outputs. On
    success the exit handlers run (logging's closes the log) and the process ends without
    the interpreter's teardown, which frees every module and numba's compiled code one by
    one: 0.3 s of CPU in a job that loaded numba, pandas and matplotlib, 7 s in a default
    run (measured). Nothing is left to a finaliser: the outputs are written by
    :mod:`gyroakf.io`, closed and renamed before ``main`` returns (so a ResourceWarning
    that an object left open would raise at teardown is not seen). While a non-daemon
    thread still runs, the exit is the normal one, which waits for it.
    """
    os.environ.setdefault("MPLBACKEND", "Agg")  # headless, without importing matplotlib here
    log_path = smk.log[0] if len(smk.log) else None
    handlers = [logging.StreamHandler(sys.stderr)]
    if log_path:
        handlers.append(logging.FileHandler(log_path, mode="w"))
    logging.basicConfig(level=logging.INFO, format="%(levelname)s %(message)s",
                        handlers=handlers, force=True)
    logging.captureWarnings(True)
    warnings.simplefilter("default")
    try:
        main(smk)
    except DataError as e:
        logging.error("%s", e)
        sys.exit(1)
    if any(t.is_alive() and not t.daemon for t in threading.enumerate()
           if t is not threading.main_thread()):
        return
    atexit._run_exitfuncs()  # CPython's: the handlers a normal exit runs
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)
