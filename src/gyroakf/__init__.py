"""gyroakf: the dynamic-variance adaptive Kalman filter for MEMS gyros (Zhang et al. 2018).

Modules, in the order of the paper: :mod:`simulate` (the default dataset),
:mod:`variance` (Table 1, Eq. 1), :mod:`timeseries` (Eq. 2-4, 9-10), :mod:`kalman`
(Eq. 5-8), :mod:`experiments` (Table 2, the changing-rate and long runs, Fig. 9) with the
measures of :mod:`metrics`; baselines in :mod:`sage_husa`,
:mod:`iae`, :mod:`vb`, :mod:`rts`, :mod:`lowpass` and :mod:`mle`; the paper's numbers in
:mod:`paper`. File I/O: :mod:`io` (results), :mod:`readers` (logs), :mod:`manifest`.

Compiled code is cached per version of the package's source: numba's own cache key (one
function's file and its timestamp) misses edits to the functions it inlines from other
modules, so the cache directory is named after a hash of every module.
"""

import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"


def _numba_cache_dir() -> str:
    pkg = Path(__file__).resolve().parent
    h = hashlib.sha256()
    for f in sorted(pkg.glob("*.py")):
        h.update(f.name.encode() + b"\0" + f.read_bytes())
    # A user's NUMBA_CACHE_DIR stays the base; remembered so that worker processes, which
    # inherit the environment, do not nest one hash directory inside another.
    base = os.environ.setdefault("GYROAKF_NUMBA_CACHE_BASE",
                                 os.environ.get("NUMBA_CACHE_DIR") or str(pkg / "__pycache__"))
    return os.path.join(base, f"numba-{h.hexdigest()[:16]}")


os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
# A pipeline job gets its threads in OMP_NUM_THREADS (Snakemake sets it): numba's parallel
# loops use as many, instead of one per core in every job at once.
if "OMP_NUM_THREADS" in os.environ:
    os.environ.setdefault("NUMBA_NUM_THREADS", os.environ["OMP_NUM_THREADS"])
if "numba" in sys.modules:  # numba read its configuration already
    sys.modules["numba"].config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
