"""The warm-up compiles exactly what the stages load: after it, a fresh process running the
filters of that state size finds every function in the cache and compiles nothing."""
import os
import subprocess
import sys

USE = """
import numpy as np
from gyroakf import kalman, mle, rts
z = np.sin(np.arange(300) / 5.0)
c = np.array([0.5, 0.2, -0.1])
kalman.kf_and_akf(z, c, 0.01, 0.02, np.array([0.02, 0.0, 0.003]), 1e-4)
kalman.run_filter(z, c, 0.01, 0.02, r=np.full(z.size, 0.02), store_cov=True)
rts.rts_smoother(z, c, 0.01, 0.02, 0.02, return_var=True)
mle.kf_loglik(z, c, 0.01, 0.02, burn_in=10)
fs = [kalman.kf_core(3), rts.rts_core(3), mle.loglik_core(3)]
print(sum(sum(f.stats.cache_misses.values()) for f in fs),
      sum(sum(f.stats.cache_hits.values()) for f in fs))
"""


def run(code, cache):
    env = {k: v for k, v in os.environ.items() if not k.startswith(("NUMBA_", "GYROAKF_"))}
    return subprocess.run([sys.executable, "-c", code], env=dict(env, NUMBA_CACHE_DIR=str(cache)),
                          capture_output=True, text=True, check=True).stdout.split()


def test_warm_up_leaves_nothing_to_compile(tmp_path):
    run("from gyroakf import jit; jit.compile_state_sizes([3])", tmp_path / "warm")
    misses, hits = map(int, run(USE, tmp_path / "warm"))
    assert (misses, hits) == (0, 3)
