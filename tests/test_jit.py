"""Compiled once per version of the source: two jobs that start together on an empty cache
compile each kernel (two here) once between them, and each loads from the cache what the
other compiled."""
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
    counts = [tuple(map(int, p.communicate(timeout=600)[0].split())) for p in jobs]
    assert all(p.returncode == 0 for p in jobs)
    assert sum(m for m, _ in counts) == 2  # each kernel compiled by one job only
    assert all(m + h == 2 for m, h in counts)  # and every other one loaded
