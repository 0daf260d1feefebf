"""``gyroakf compile``: the compiled kernels every run needs into numba's cache before first
use, in parallel processes (:func:`gyroakf.experiments.kernels.compile_kernels`); the
companion filters of other state sizes than those named compile on first use. ``make``
runs it when it installs; after an edit of the package's numerical code the cache of the
new source is empty again, and each kernel compiles on first use (or run this again). It
then removes, from the package's own cache folder, the caches of the other versions of the
source (:func:`gyroakf.common.jit.prune_caches`)."""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from pathlib import Path

from gyroakf.common import paper, schemas
from gyroakf.common.errors import DataError
from gyroakf.common.units import S_PER_H


def default_state_sizes() -> str:
    """The paper's ARIMA(3, 1, 0) (Eq. 10, p + d = 4), which every pipeline run filters with,
    and the default config's largest fitted model, ``max_ar_order`` + ``d`` (11): a fitted
    model's size is the data's, and the AR order selection reaches its cap on the two
    simulated and the two measured datasets here. Other sizes compile on first use, about
    3 s of CPU a size; name them to compile them ahead.

    >>> default_state_sizes()
    '4,11'
    """
    ts = schemas.defaults("timeseries")
    return f"{paper.AR.size + paper.D},{ts['max_ar_order'] + ts['d']}"


def state_sizes(text: str) -> list[int]:
    """``"1-11"``, ``"4"`` or ``"4,11"`` as a sorted list of sizes (each >= 1).

    >>> state_sizes("3-5,11")
    [3, 4, 5, 11]
    """
    sizes = set()
    for part in text.split(","):
        lo, dash, hi = part.strip().partition("-")
        try:
            a, b = int(lo), int(hi if dash else lo)
        except ValueError:
            raise DataError(f"--state-sizes {text!r}: not sizes such as 4, 1-11 or 4,11") from None
        if a < 1 or b < a:
            raise DataError(f"--state-sizes {text!r}: sizes are whole numbers >= 1, ranges low-high")
        sizes.update(range(a, b + 1))
    return sorted(sizes)


def add_parser(sub, formatter) -> argparse.ArgumentParser:
    c = sub.add_parser("compile", help="compile the package's kernels into numba's cache (make does)",
                       description=__doc__.split("\n\n")[0].replace("\n", " "), formatter_class=formatter)
    c.add_argument("--state-sizes", default=default_state_sizes(), type=str,
                   help="state sizes p + d of the ARIMA(p, d, 0) filters to compile for: 4, 1-11 or 4,11 "
                   "(default: the paper's model's and the default config's largest)")
    c.add_argument("--processes", type=int, default=os.cpu_count() or 1,
                   help="processes compiling at once (they share the work; no more are started "
                   "than there are kernels to compile)")
    return c


def run(a) -> None:
    sizes = state_sizes(a.state_sizes)
    if a.processes < 1:
        raise DataError(f"--processes {a.processes}: at least 1")
    from gyroakf.common import jit
    from gyroakf.experiments import kernels

    units = 1 + len(jit.compile_units(sizes, kernels.ENTRY_POINTS))
    processes = min(a.processes, units)  # a unit compiles under one lock: more would only wait
    t0 = time.perf_counter()
    # spawn: each worker a fresh interpreter (numba's compiler state is not shared by fork)
    with ProcessPoolExecutor(processes, mp_context=get_context("spawn")) as pool:
        list(pool.map(_compile, [(sizes, w) for w in range(processes)]))  # raises a worker's error
    print(f"compiled or loaded the kernels of {len(kernels.ENTRY_POINTS) + 1} entry points (the stages' "
          f"and the IMU stage's; state sizes {a.state_sizes}) "
          f"in {time.perf_counter() - t0:.1f} s with {processes} processes: {os.environ['NUMBA_CACHE_DIR']}")
    if (base := jit.own_cache_base()) is not None:
        # one written to in the last hour is kept: a run of that version may still use it
        removed, freed = jit.prune_caches(base, Path(os.environ["NUMBA_CACHE_DIR"]), idle_s=S_PER_H)
        if removed:
            print(f"removed {removed} caches of other versions of the source ({freed / 1e6:.0f} MB): {base}")


def _compile(job) -> list[str]:
    from gyroakf.experiments import kernels

    return kernels.compile_kernels(*job)
