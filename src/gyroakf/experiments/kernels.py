"""The compiled kernels every run needs compiled (or loaded) into numba's cache ahead of use:
what ``gyroakf compile`` and ``make``'s install step run, so that a first pipeline run, the
test suite and ``gyroakf characterize`` load machine code instead of compiling it, but for the
companion filters of state sizes not named (the benchmarks page gives the figures).

The companion-form filters have one kernel per state size, the ARIMA(p, d, 0) model's p + d;
the stages' other kernels serve every size. Several processes given the same sizes share the
work through :func:`gyroakf.common.jit.ensure_compiled`'s locks: each compiles what no other
is compiling, then loads the rest.
"""

from __future__ import annotations

from gyroakf.common import jit
from gyroakf.filters import gmwm_kf, iae, kalman, lowpass, mle, rts, sage_husa, vb
from gyroakf.noise import allan, wavelet

from . import characterize

# The pipeline's entry points, as its scripts call jit.ensure_compiled: those serving every
# state size first, then the companion filters of each size.
ENTRY_POINTS = (allan.oadev, wavelet.gm_wv, lowpass.first_order_lowpass, sage_husa.sage_husa,
                iae.innovation_adaptive, vb.vb_adaptive, gmwm_kf.gmwm_filter_core,
                kalman.kf_and_akf, rts.rts_smoother, mle.kf_loglik)


def compile_kernels(state_sizes, worker: int = 0) -> list[str]:
    """Compile (or load) every entry point for ``state_sizes`` and the IMU stage's own
    kernels (:func:`gyroakf.experiments.characterize.warm_up`). Worker 0 starts with the IMU
    stage's, the largest single part; odd-numbered workers take the entry points in reverse
    order, so that workers started together begin on different kernels, and every worker
    but 0 ends with the IMU stage's (loading what worker 0 compiled). Returns the names of what
    was compiled or loaded, in the order of ``ENTRY_POINTS`` (``kf_and_akf-m4`` for a kernel
    per state size), then ``imu_noise``."""
    order = ENTRY_POINTS if worker % 2 == 0 else ENTRY_POINTS[::-1]
    if worker == 0:
        jit.warmed("imu_noise", characterize.warm_up)
    names = jit.ensure_compiled(state_sizes, *order)
    if worker != 0:
        jit.warmed("imu_noise", characterize.warm_up)
    rank = {f.__name__: i for i, f in enumerate(ENTRY_POINTS)}
    return sorted(names, key=lambda n: rank[n.split("-m")[0]]) + ["imu_noise"]
