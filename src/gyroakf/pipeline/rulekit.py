"""Glue for the rule scripts: one-line errors, a log file, headless plotting."""

from __future__ import annotations

import atexit
import gc
import logging
import os
import sys
import threading
import warnings

from gyroakf.common.errors import DataError, storage_error


def run(main, smk) -> None:
    """Call ``main(smk)``; on bad input print one line naming the file and exit 1.

    Snakemake then removes the job's (atomically written, so never partial) outputs. On
    success the exit handlers run (logging's closes the log) and the process ends without
    the interpreter's teardown, which frees every module and numba's compiled code one by
    one: 0.3 s of CPU in a job that loaded numba, pandas and matplotlib, 7 s in a default
    run (measured). Nothing is left to a finaliser: the outputs are written by
    :mod:`gyroakf.io.results`, closed and renamed before ``main`` returns (so a ResourceWarning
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
    # What is alive now, mostly the modules the script imported (numba's, pandas',
    # matplotlib's: 55-240 thousand objects), lives until the job ends; frozen, the
    # collector's full passes no longer walk it (cyclic garbage pending now is kept until the
    # job ends, a few kilobytes). Cyclic garbage made from here on is still collected. 7.6 ->
    # 5.7 s of collection in a default run, 4.8 -> 2.8 s of it in full passes (gc.callbacks).
    gc.freeze()
    try:
        _profiled(main, smk) if os.environ.get("GYROAKF_PROFILE_DIR") else main(smk)
    except DataError as e:
        logging.error("%s", e)
        sys.exit(1)
    except OSError as e:
        if (msg := storage_error(e)) is None:
            raise
        logging.error("%s", msg)
        sys.exit(1)
    if any(t.is_alive() and not t.daemon for t in threading.enumerate()
           if t is not threading.main_thread()):
        return
    atexit._run_exitfuncs()  # CPython's: the handlers a normal exit runs
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(0)


def _profiled(main, smk) -> None:
    """``main(smk)`` under cProfile, the statistics written to ``$GYROAKF_PROFILE_DIR/<rule>
    [-<wildcards>].prof`` (for ``python -m pstats`` or snakeviz): a job's own profile, without
    the work of re-creating its inputs by hand."""
    import cProfile
    from pathlib import Path

    name = "-".join([smk.rule, *map(str, smk.wildcards)])
    out = Path(os.environ["GYROAKF_PROFILE_DIR"])
    out.mkdir(parents=True, exist_ok=True)
    prof = cProfile.Profile()
    try:
        prof.runcall(main, smk)
    finally:
        prof.dump_stats(out / f"{name}.prof")


def filter_models(smk) -> dict:
    """:func:`models_of` for a filtering job: the sources ``smk.params.sources`` (else those of
    ``smk.params.runs``) from its inputs arima, variance and, for 'gmwm', gmwm_terms (read for
    ``smk.params.axis``, fitted on a log at ``smk.params.imu_rate_dps``)."""
    from gyroakf.io.results import read_json

    sources = (getattr(smk.params, "sources", None)
               or list(dict.fromkeys(r["source"] for r in smk.params.runs)))
    gmwm = {"terms_path": smk.input.gmwm_terms, "axis": smk.params.axis,
            "imu_rate_dps": smk.params.imu_rate_dps} if "gmwm" in sources else {}
    return models_of(read_json(smk.input.arima), read_json(smk.input.variance), sources, smk.params.filter,
                     **gmwm)


def models_of(arima: dict, variance: dict, sources, cfg: dict, terms_path=None, axis=None,
              imu_rate_dps=None) -> dict:
    """{model source: :func:`gyroakf.filters.kalman.filter_model` dict} from the model files' contents
    and the ``filter`` config; for 'gmwm' the GMWM terms of ``axis`` in the table
    ``terms_path``, fitted on a log at ``imu_rate_dps``. A bad table is a DataError naming
    it; a warning says when the floor, not the fitted WN, sets the gmwm filters' R."""
    from gyroakf.filters import gmwm_kf, kalman
    from gyroakf.io.results import read_csv

    models = {s: kalman.filter_model(arima, variance, s, cfg["r_static"]) for s in sources if s != "gmwm"}
    if "gmwm" in sources:
        fs_hz, rate_q = arima["sample_rate_hz"], cfg["gmwm_rate_q_dps2"]
        try:
            spec = gmwm_kf.gmwm_spec(read_csv(terms_path), axis, fs_hz, rate_q, imu_rate_dps)
            models["gmwm"] = kalman.filter_model(arima, variance, "gmwm", cfg["r_static"], spec)
        except (KeyError, ValueError) as e:
            raise DataError(f"{terms_path}: {e}") from None
        if models["gmwm"]["r_floored"]:
            logging.warning("%s: axis %s: the fitted white noise %.3g (deg/s)^2 is below "
                            "variance_model.floor_dps2 = %.3g: the gmwm filters' R is the floor", terms_path,
                            axis, models["gmwm"]["r_wn"], models["gmwm"]["floor_dps2"])
    return {s: models[s] for s in sources}
