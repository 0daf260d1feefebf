"""Compiled once per version of the source: of two jobs that start together on an empty
cache and need the same kernels (two here), each kernel is compiled by one of them and
loaded from the cache by the other."""
import os
import subprocess
import sys

JOB = """
from gyroakf import jit, mle, rts
jit.ensure_compiled([3], rts.rts_smoother, mle.kf_loglik)
fs = [rts.rts_core(3), mle.loglik_core(3)]
print(sum(sum(f.stats.cache_misses.values()) for f in fs),
      sum(sum(f.stats.cache_hits.values()) for f in fs))
"""


def test_two_jobs_on_a_cold_cache_compile_once(tmp_path):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "GYROAKF_"))}
    env["NUMBA_CACHE_DIR"] = str(tmp_path)
    jobs = [subprocess.Popen([sys.executable, "-c", JOB], env=env, stdout=subprocess.PIPE, text=True)
            for _ in range(2)]
    counts = sorted(tuple(map(int, p.communicate(timeout=600)[0].split())) for p in jobs)
    assert all(p.returncode == 0 for p in jobs)
    # Every kernel compiled once in all (whichever job took its lock first), loaded by the other.
    assert sum(c[0] for c in counts) == 2 and sum(c[1] for c in counts) == 2, counts
    assert all(sum(c) == 2 for c in counts), counts
