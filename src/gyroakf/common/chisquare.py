"""The chi-square quantile of the variance and ADEV confidence intervals
(:func:`gyroakf.noise.variance.variance_interval`, :func:`gyroakf.noise.allan.deviation_interval`), in a
module of its own so that neither stage's code is an input of the other's jobs."""

from __future__ import annotations

import numpy as np


def quantile(q, dof) -> np.ndarray:
    """chi2_q(dof) = 2 P^-1(dof/2, q), P the regularised lower incomplete gamma function: what
    scipy.stats.chi2.ppf evaluates (the same bits, tested), without importing scipy.stats
    (about a second)."""
    from scipy.special import gammaincinv

    return 2 * gammaincinv(np.asarray(dof, dtype=float) / 2, q)
