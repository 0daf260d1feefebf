"""Glue for the rule scripts: one-line errors, a log file, headless plotting."""

from __future__ import annotations

import logging
import os
import sys
import warnings

from .io import DataError


def run(main, smk) -> None:
    """Call ``main(smk)``; on bad input print one line naming the file and exit 1.

    Snakemake then removes the job's (atomically written, so never partial) outputs.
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
