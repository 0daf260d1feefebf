"""Compile the package's compiled functions once per version of the source, not once per job.

numba compiles a function the first time a process calls it and keeps the machine code in
its disk cache (one directory per version of the package source, see :mod:`gyroakf`);
later processes load it in a fraction of a second. Jobs that start together on an empty
cache would each compile the same functions, seconds each (the first compile in a process
costs about 3.5 s more than the next). So every job that runs the filters first calls
:func:`ensure_compiled`: under a lock on the cache directory it compiles, or loads, every
kernel for its state sizes; a job that finds the lock taken waits and then loads what the
other compiled. Each function is called on a few samples with the argument types the stages
use, so the cache entries are the ones they load. No pipeline job depends on another for
this, so the rerun rules (a job reruns when what its script imports changes) stay exact.
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path

import numpy as np

from . import allan, iae, kalman, mle, rts, sage_husa, vb
from . import timeseries as ts

_Z = np.linspace(-1.0, 1.0, 32)
_Q, _R = 0.01, 0.1


def compile_state_sizes(state_sizes) -> list[str]:
    """The filters specialised on the state size m (KF/A-KF, RTS, likelihood), each m."""
    for m in sorted({int(s) for s in state_sizes}):
        c = np.full(m, 1.0 / m)
        kalman.kf_and_akf(_Z, c, _Q, _R, np.array([_R, 0.0, 0.01]), 1e-4)
        rts.rts_smoother(_Z, c, _Q, _R, _R)
        mle.kf_loglik(_Z, c, _Q, _R)
    return [f"{f} (m = {m})" for m in sorted(set(state_sizes))
            for f in ("kf_core", "rts_core", "loglik_core")]


def compile_all(state_sizes) -> list[str]:
    """The adaptive-R baselines and the overlapping ADEV (compiled for any state size), and
    the specialised filters for the paper's model and for each of ``state_sizes``."""
    c = np.full(3, 1.0 / 3)
    for store_cov in (False, True):
        sage_husa.sage_husa(_Z, c, _Q, _R, _R, store_cov=store_cov)
        iae.innovation_adaptive(_Z, c, _Q, _R, _R, window=4, store_cov=store_cov)
        vb.vb_adaptive(_Z, c, _Q, _R, _R, store_cov=store_cov)
    allan.oadev(_Z, 1.0, np.array([1.0, 2.0]))
    sizes = {len(ts.paper_model()["arima"]), *map(int, state_sizes)}
    return ["sage_husa", "innovation_adaptive", "vb_adaptive", "oadev"] + compile_state_sizes(sizes)


def ensure_compiled(state_sizes) -> list[str]:
    """:func:`compile_all` under an exclusive lock on the numba cache directory."""
    cache = Path(os.environ["NUMBA_CACHE_DIR"])  # set on import of gyroakf
    cache.mkdir(parents=True, exist_ok=True)
    with open(cache / "compile.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        return compile_all(state_sizes)
