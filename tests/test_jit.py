"""Compiled once per version of the source: two jobs that start together on an empty cache
compile each kernel once between them, and each loads from the cache what the other
compiled; a kernel that takes the state size at run time is compiled once for all sizes."""
import os
import subprocess
import sys
import time

import pytest

JOB = """
from gyroakf.common import jit
from gyroakf.filters import rts, sage_husa
jit.ensure_compiled([3], rts.rts_smoother)
jit.ensure_compiled([3, 5], sage_husa.sage_husa)
fs = [rts.rts_core(3), sage_husa._sage_husa_core]
print(sum(sum(f.stats.cache_misses.values()) for f in fs),
      sum(sum(f.stats.cache_hits.values()) for f in fs))
"""
KERNELS = 2  # the smoother compiled for m = 3; Sage-Husa's loop, which takes m at run time, once


def test_two_jobs_on_a_cold_cache_compile_each_kernel_once(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "GYROAKF_"))}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)
    procs = [subprocess.Popen([sys.executable, "-c", JOB], env=env, stdout=subprocess.PIPE, text=True)
             for _ in range(2)]
    counts = [tuple(map(int, p.communicate(timeout=600)[0].split())) for p in procs]
    assert all(p.returncode == 0 for p in procs)
    assert sum(m for m, _ in counts) == KERNELS  # each kernel compiled by one job only
    assert all(m + h == KERNELS for m, h in counts)  # and every other one loaded


BLAS_JOB = """
import sys
import numpy as np
from gyroakf.common import jit
from gyroakf.filters import kalman
from gyroakf.noise import allan
jit.ensure_compiled([4], kalman.kf_and_akf, allan.oadev)
print("scipy.linalg" in sys.modules)
@jit.numba.njit
def dot(a, b):
    return np.dot(a, b)
print(dot(np.ones(3), np.arange(3.0)), "scipy.linalg" in sys.modules)
"""


def test_kernels_run_without_scipy_linalg_and_blas_still_works():
    """numba's BLAS probe (an import of scipy.linalg, a third of a second) is skipped when the
    package's kernels run (:mod:`gyroakf.common.jit`), and a kernel that calls BLAS still gets it."""
    out = subprocess.run([sys.executable, "-c", BLAS_JOB], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "3.0", "True"], out.stdout


def test_no_kernel_calls_what_the_blas_probe_decides():
    """With the probe skipped, np.correlate and np.convolve in a kernel would compile without
    BLAS in one process and with it in another, and the cache would keep either: so no
    compiled function of the package (module level, or made per state size) calls them."""
    import importlib
    import inspect
    import pkgutil
    import re

    from numba.core.dispatcher import Dispatcher

    import gyroakf
    from gyroakf.filters import kalman, mle, rts

    mods = [importlib.import_module(m.name) for m in pkgutil.walk_packages(gyroakf.__path__, "gyroakf.")
            if m.name != "gyroakf.__main__"]
    kernels = {f for mod in mods for f in vars(mod).values() if isinstance(f, Dispatcher)}
    kernels |= {kalman.kf_core(3), rts.rts_core(3), mle.loglik_core(3)}
    calls = [f.py_func.__name__ for f in kernels
             if re.search(r"\.(correlate|convolve)\b", inspect.getsource(f.py_func))]
    assert len(kernels) >= 15 and not calls, (len(kernels), calls)


def test_the_cache_follows_the_compiled_layers_only(tmp_path):
    """An edit below the experiments (where the kernels and what they inline live) names a
    new cache; an edit of the experiments, the report or the command line does not."""
    import shutil
    from pathlib import Path

    import gyroakf

    pkg = tmp_path / "gyroakf"
    shutil.copytree(Path(gyroakf.__file__).parent, pkg, ignore=shutil.ignore_patterns("__pycache__"))
    before = gyroakf.compiled_source_hash(pkg)
    for edited in ("experiments/montecarlo.py", "report/markdown.py", "cli/main.py"):
        (pkg / edited).write_text((pkg / edited).read_text() + "\n# edited\n")
    assert gyroakf.compiled_source_hash(pkg) == before
    for edited in ("filters/steps.py", "common/units.py", "noise/allan.py"):
        (pkg / edited).write_text((pkg / edited).read_text() + "\n# edited\n")
        assert gyroakf.compiled_source_hash(pkg) != before, edited
        before = gyroakf.compiled_source_hash(pkg)


INPUTS_JOB = """
import numpy as np
from gyroakf.filters import kalman, lowpass, mle, rts
from gyroakf.noise import allan
c = np.array([1.242, -0.022, -0.682, 0.462])
y = 40 + np.random.default_rng(1).normal(0, 0.2, (400, 2))
frozen = np.ascontiguousarray(y[:, 0])
frozen.flags.writeable = False
outs = []
for z in (np.ascontiguousarray(y[:, 0]), frozen, y[:, 0]):  # writable, read-only, strided
    outs.append(np.concatenate([
        allan.oadev(z, 100.0, np.array([0.01, 0.1]))[1],
        kalman.run_filter(z, c, 0.002, 1.0, r=0.04)[0],
        kalman.run_filter(z, c, 0.002, 1.0, var_coef_rps=np.array([0.04, 0.0, 0.01]), floor_dps2=1e-4)[0],
        lowpass.first_order_lowpass(z, 0.3),
        [mle.kf_loglik(z, c, 0.002, 0.04)],
        rts.rts_smoother(z, c, 0.002, 0.04, 1.0)]))
same = all(np.array_equal(o, outs[0]) for o in outs)
kernels = (allan._angle, kalman.kf_core(4), lowpass._smooth, mle.loglik_core(4), rts.rts_core(4))
print(same, *[len(k.signatures) for k in kernels])
"""


def test_a_read_only_or_strided_record_compiles_no_kernel_again():
    """A memory-mapped .npy is read-only and a table's column strided: numba would compile each
    kernel once more for each (seconds in a fresh process); the entry points hand their
    kernels a read-only C view (jit.read_only), the same results and one compiled signature."""
    out = subprocess.run([sys.executable, "-c", INPUTS_JOB], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["True", "1", "1", "1", "1", "1"], out.stdout


def test_compile_units_are_one_per_kernel_and_the_default_sizes_follow_the_config():
    """gyroakf compile counts, and ensure_compiled locks, one unit per size of each companion
    filter and one of a kernel that serves every size; the install compiles the paper's size and
    the default config's largest (max_ar_order + d), which every dataset here fits."""
    from gyroakf.cli import compile as compile_cmd
    from gyroakf.common import jit, schemas
    from gyroakf.filters import kalman, lowpass, mle

    units = jit.compile_units([11, 4, 4], [kalman.kf_and_akf, mle.kf_loglik, lowpass.first_order_lowpass])
    assert [n for n, _, _ in units] == ["kf_and_akf-m4", "kf_and_akf-m11", "kf_loglik-m4", "kf_loglik-m11",
                                        "first_order_lowpass"]
    with pytest.raises(ValueError, match="state sizes must be >= 1, not 0"):
        jit.compile_units([0, 4], [kalman.kf_and_akf])
    ts = schemas.defaults("timeseries")
    assert compile_cmd.state_sizes(compile_cmd.default_state_sizes()) == [4, ts["max_ar_order"] + ts["d"]]


def test_compile_covers_every_entry_point_the_stages_call():
    """``gyroakf compile`` (make's install step) takes every entry point the stages pass to
    ensure_compiled: one added there and not here would compile during a first run again."""
    from gyroakf.common import jit
    from gyroakf.experiments import kernels

    assert {f.__name__ for f in kernels.ENTRY_POINTS} == set(jit._CALLS)


def test_prune_caches_removes_the_other_versions_only(tmp_path):
    from gyroakf.common import jit

    for name in ("numba-aaaa", "numba-bbbb", "numba-keep", "numba-busy"):
        (tmp_path / name / "filters").mkdir(parents=True)
        (tmp_path / name / "filters" / "k.nbc").write_bytes(b"x" * 100)
        if name != "numba-busy":  # written to a minute ago: a run may be using it
            for p in (tmp_path / name, tmp_path / name / "filters", tmp_path / name / "filters/k.nbc"):
                os.utime(p, (time.time() - 7200, time.time() - 7200))
    (tmp_path / "codedeps-1.json").write_text("{}")  # not a numba cache: kept
    (tmp_path / "numba-link").symlink_to(tmp_path / "numba-keep")  # a link, followed nowhere
    assert jit.prune_caches(tmp_path, tmp_path / "numba-keep", idle_s=600) == (2, 200)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["codedeps-1.json", "numba-busy", "numba-keep",
                                                          "numba-link"]
    assert (tmp_path / "numba-keep/filters/k.nbc").exists()


def test_only_the_packages_own_cache_folder_is_pruned(tmp_path, monkeypatch):
    from pathlib import Path

    import gyroakf
    from gyroakf.common import jit

    own = Path(gyroakf.__file__).resolve().parent / "__pycache__"
    monkeypatch.setenv("GYROAKF_NUMBA_CACHE_BASE", str(own))
    assert jit.own_cache_base() == own
    monkeypatch.setenv("GYROAKF_NUMBA_CACHE_BASE", str(tmp_path))  # a NUMBA_CACHE_DIR of the user's
    assert jit.own_cache_base() is None


def test_compile_state_sizes_are_read_or_refused_in_one_line():
    from gyroakf.cli import compile as compile_cmd
    from gyroakf.common.errors import DataError

    assert compile_cmd.state_sizes(" 4, 1-2 ,4") == [1, 2, 4]
    for bad in ("0-3", "5-2", "four", "1-", ""):
        with pytest.raises(DataError, match=f"--state-sizes '{bad}'"):
            compile_cmd.state_sizes(bad)


@pytest.mark.slow
def test_after_compile_a_stage_loads_every_kernel(tmp_path):
    """On an empty cache, ``gyroakf compile --state-sizes 3`` in two processes, then a job's
    kernels (the smoother at m = 3 and Sage-Husa) all load: nothing compiles twice."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "GYROAKF_"))}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)
    out = subprocess.run([sys.executable, "-m", "gyroakf", "compile", "--state-sizes", "3",
                          "--processes", "2"], env=env, capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stderr
    assert "compiled or loaded the kernels of 11 entry points" in out.stdout, out.stdout
    job = subprocess.run([sys.executable, "-c", JOB], env=env, capture_output=True, text=True, check=True)
    assert tuple(map(int, job.stdout.split())) == (0, KERNELS)
