"""Compile the package's compiled functions once per version of the source, not once per job.

numba compiles a function the first time a process calls it and keeps the machine code in
its disk cache (one directory per version of the package source, see :mod:`gyroakf`);
later processes load it in a fraction of a second. Jobs that start together on an empty
cache would each compile the same functions, seconds each (the first compile in a process
costs about 3.5 s more than the next). So a job that runs the filters first calls
:func:`ensure_compiled` with the functions it will call: under a lock on the cache directory
it calls each on a few samples with the argument types the stages use, which compiles it or
loads it; a job that finds that function's lock taken compiles its other functions first,
then waits and loads what the other compiled. No
pipeline job depends on another for this, and this module imports none of the package, so
the rerun rules (a job reruns when what its script imports changes) stay exact.
"""

from __future__ import annotations

import fcntl
import os
import sys
from pathlib import Path

import numba as numba  # re-exported: the kernel modules import it from here
import numpy as np


def _without_blas_probe():
    """Load numba's array functions with scipy.linalg hidden. Their module probes for BLAS by
    importing scipy.linalg: a third of a second in every job that calls a kernel and imports
    neither scipy.optimize nor scipy.stats (the filters, experiments, baselines and Monte
    Carlo jobs). The probe's answer, kept for the process, only decides whether
    ``np.correlate`` and ``np.convolve`` in a kernel use BLAS, and no kernel calls them
    (tested); ``np.dot`` in a kernel imports scipy when numba compiles it (tested). The
    module loads when a kernel module is imported, not at its first call: under 0.1 s more for
    a job that imports the filters without running one. The package's kernel modules
    import numba from here."""
    if "numba.np.arraymath" in sys.modules or "scipy.linalg" in sys.modules:
        return
    sys.modules["scipy.linalg"] = None  # the probe's import fails: "no BLAS"
    try:
        import numba.np.arraymath  # noqa: F401
    finally:
        del sys.modules["scipy.linalg"]


_without_blas_probe()


def read_only(a) -> np.ndarray:
    """``a`` as the compiled kernels take a record: float64, C-contiguous and read-only (a
    view; a copy only of a strided or non-float record). numba compiles a kernel once per
    array layout and writability: a memory-mapped .npy is read-only and a table's column
    strided, and each would compile the kernel again, seconds in a fresh process."""
    out = np.ascontiguousarray(a, dtype=float).view()
    out.flags.writeable = False
    return out


_Z = read_only(np.linspace(-1.0, 1.0, 32))
_Q, _R = 0.01, 0.1

# How each compiled entry point is called: the argument types of the stages' calls. Those
# in _ANY_SIZE have one kernel for every state size (none, or m taken at run time, as the
# adaptive-R filters' loops do), so they are called, and locked, once whatever the sizes.
_ANY_SIZE = {"oadev", "gm_wv", "first_order_lowpass", "sage_husa", "innovation_adaptive", "vb_adaptive",
             "gmwm_filter_core"}
_CALLS = {
    "oadev": lambda f, c: f(_Z, 100.0, np.array([0.01, 0.02])),
    "gm_wv": lambda f, c: f(1.0, 0.01, np.array([2.0, 4.0])),
    "first_order_lowpass": lambda f, c: f(_Z, 0.5),
    "kf_and_akf": lambda f, c: f(_Z, {"coeffs": c, "q": _Q, "r_static": _R, "floor_dps2": 1e-4,
                                      "var_coef_rps": np.array([_R, 0.0, 0.01])}),
    "gmwm_filter_core": lambda f, c: f(_Z, np.eye(2), np.eye(2) * _Q, np.ones(2), np.array([_R]), np.zeros(2),
                                       np.eye(2), np.empty(0), 0.0, np.empty(0)),
    "rts_smoother": lambda f, c: f(_Z, c, _Q, _R, _R),
    "kf_loglik": lambda f, c: f(_Z, c, _Q, _R),
    "sage_husa": lambda f, c: [f(_Z, c, _Q, _R, _R, store_cov=s) for s in (False, True)],
    "innovation_adaptive": lambda f, c: [f(_Z, c, _Q, _R, _R, window=4, store_cov=s)
                                         for s in (False, True)],
    "vb_adaptive": lambda f, c: [f(_Z, c, _Q, _R, _R, store_cov=s) for s in (False, True)],
}


def compile_units(state_sizes, functions) -> list[tuple[str, int | None, object]]:
    """(lock name, size to call with or None, function): one per kernel that ``functions``
    (entry points named in ``_CALLS``) run on for ``state_sizes``: once for those in
    ``_ANY_SIZE``, else once per size."""
    sizes = sorted({int(s) for s in state_sizes})
    if sizes and sizes[0] < 1:
        raise ValueError(f"state sizes must be >= 1, not {sizes[0]}")
    return [(f.__name__ if m is None else f"{f.__name__}-m{m}", m, f) for f in functions
            for m in ([None] if f.__name__ in _ANY_SIZE else sizes)]


def ensure_compiled(state_sizes, *functions) -> list[str]:
    """Call each of ``functions`` (entry points named in ``_CALLS``) once for each kernel the
    state sizes run on (:func:`compile_units`), each under its own exclusive lock in the numba
    cache directory, so a job waits only for the kernels it needs. Kernels whose lock is free
    go first: of two jobs that start together, each compiles what the other is not
    compiling, and then loads the rest. Returns what was called."""
    cache = Path(os.environ["NUMBA_CACHE_DIR"])  # set on import of gyroakf
    cache.mkdir(parents=True, exist_ok=True)
    calls = compile_units(state_sizes, functions)
    pending = calls
    for blocking in (False, True):
        deferred = []
        for name, m, f in pending:
            with open(cache / f"{name}.lock", "w") as lock:
                try:
                    fcntl.flock(lock, fcntl.LOCK_EX | (0 if blocking else fcntl.LOCK_NB))
                except BlockingIOError:  # another job compiles it: the blocking pass loads it
                    deferred.append((name, m, f))
                    continue
                _CALLS[f.__name__](f, np.full(m or 2, 1.0 / (m or 2)))
        pending = deferred
    return [name for name, _, _ in calls]


def own_cache_base() -> Path | None:
    """The numba cache's base folder when it is the package's own (``gyroakf/__pycache__``),
    else None: a NUMBA_CACHE_DIR the user set may be shared with other checkouts, whose
    versions are not this one's to remove (:func:`prune_caches`)."""
    base = Path(os.environ["GYROAKF_NUMBA_CACHE_BASE"])  # set on import of gyroakf
    return base if base.resolve() == (Path(__file__).resolve().parents[1] / "__pycache__").resolve() else None


def prune_caches(base: Path, keep: Path, idle_s: float) -> tuple[int, int]:
    """Remove the numba caches under ``base`` other than ``keep``: one ``numba-<hash>``
    directory is written per version of the compiled source (:mod:`gyroakf`), so every edit
    left one behind, never read again unless the source returns to that version (which then
    compiles once more). One written to within ``idle_s`` is kept: a run of that version may
    still be using it. Returns (directories removed, bytes freed)."""
    import shutil
    import time

    removed, freed = 0, 0
    for d in sorted(base.glob("numba-*")):
        if not d.is_dir() or d.is_symlink() or d.resolve() == keep.resolve():
            continue
        files = [f for f in d.rglob("*") if f.is_file()]
        if time.time() - max([d.stat().st_mtime] + [f.stat().st_mtime for f in files]) < idle_s:
            continue
        size = sum(f.stat().st_size for f in files)
        shutil.rmtree(d, ignore_errors=True)
        if not d.exists():
            removed, freed = removed + 1, freed + size
    return removed, freed


def warmed(name: str, warm) -> None:
    """Call ``warm()``, a stage's own kernels run on a small input (those the table above
    does not list: the GMWM search, the AVAR correlations, the resimulated records), under one
    exclusive lock ``name`` in the numba cache directory. Of jobs that start together on an
    empty cache one compiles them (about 11 s of CPU for the IMU stage) while the others
    wait, then load what it compiled, instead of each compiling the same; on a warm cache
    ``warm()`` only loads and runs them (a few tenths of a second)."""
    cache = Path(os.environ["NUMBA_CACHE_DIR"])
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        warm()

