"""gyroakf: the dynamic-variance adaptive Kalman filter for MEMS gyros (Zhang et al. 2018).

One subpackage per job, lowest first: a module imports only from its own subpackage or one
listed before it in :data:`SUBPACKAGES` (``tests/test_layers.py`` checks it). The first
line of each subpackage's docstring says what it is for; the rest names its modules and
their public functions. The documentation's Architecture page shows how a log flows
through them.

Compiled code is cached per version of the source it is compiled from: numba's own cache
key (one function's file and its timestamp) misses edits to the functions it inlines from
other modules, so the cache directory is named after a hash of every module of the
subpackages up to ``filters``. The compiled functions live in ``noise`` and ``filters``, and
imports go one way, so nothing they can inline is outside those; an edit of the experiments,
the report, the pipeline's kit or the command line compiles nothing again.
"""

import hashlib
import os
import sys
from pathlib import Path

__version__ = "0.1.0"

SUBPACKAGES = ("common", "io", "noise", "filters", "experiments", "report", "pipeline", "cli")


def compiled_source_hash(pkg: Path) -> str:
    """A hash of the package source that compiled code can depend on (module docstring):
    the top ``__init__`` and every module of the subpackages up to ``filters``."""
    h = hashlib.sha256()
    compiled_from = [pkg / "__init__.py"] + [f for sub in SUBPACKAGES[:SUBPACKAGES.index("filters") + 1]
                                             for f in sorted((pkg / sub).glob("*.py"))]
    for f in compiled_from:
        h.update(str(f.relative_to(pkg)).encode() + b"\0" + f.read_bytes())
    return h.hexdigest()[:16]


def _numba_cache_dir() -> str:
    pkg = Path(__file__).resolve().parent
    # A user's NUMBA_CACHE_DIR stays the base; remembered so that worker processes, which
    # inherit the environment, do not nest one hash directory inside another.
    base = os.environ.setdefault("GYROAKF_NUMBA_CACHE_BASE",
                                 os.environ.get("NUMBA_CACHE_DIR") or str(pkg / "__pycache__"))
    return os.path.join(base, f"numba-{compiled_source_hash(pkg)}")


os.environ["NUMBA_CACHE_DIR"] = _numba_cache_dir()
# A pipeline job gets its threads in OMP_NUM_THREADS (Snakemake sets it): numba's parallel
# loops use as many, instead of one per core in every job at once.
if "OMP_NUM_THREADS" in os.environ:
    os.environ.setdefault("NUMBA_NUM_THREADS", os.environ["OMP_NUM_THREADS"])
if "numba" in sys.modules:  # numba read its configuration already
    sys.modules["numba"].config.CACHE_DIR = os.environ["NUMBA_CACHE_DIR"]
