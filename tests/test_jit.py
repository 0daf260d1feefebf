"""Compiled once per version of the source: of two jobs that start together on an empty
cache, one compiles the kernels (two here) and the other waits, then loads them all from the
cache and compiles nothing."""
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
    (misses_b, hits_b), (misses_a, hits_a) = counts
    assert (misses_b, hits_b) == (0, 2)  # the one that waited loaded both
    assert misses_a == 2 and hits_a == 0  # the other compiled them
