"""Causal low-pass baselines (first-order IIR, moving average) and their ramp lags, so that
the A-KF can be compared with a plain low-pass filter of the same lag."""

from __future__ import annotations

import numpy as np

from gyroakf.common.jit import numba, read_only


def first_order_lowpass(z, alpha):
    """First-order IIR (exponential smoothing), causal::

        y_0 = z_0,    y_k = y_{k-1} + alpha (z_k - y_{k-1}),   0 < alpha <= 1

    On a ramp it lags by (1 - alpha) / alpha samples in steady state.

    Examples
    --------
    The filter of a 20-sample lag (:func:`lowpass_alpha_for_lag`) on a ramp:

    >>> import numpy as np
    >>> alpha = lowpass_alpha_for_lag(20.0)
    >>> ramp = np.arange(1000.0)
    >>> round(alpha, 4), round(float(ramp[-1] - first_order_lowpass(ramp, alpha)[-1]), 2)
    (0.0476, 20.0)
    """
    if not 0.0 < alpha <= 1.0:
        raise ValueError("alpha must be in (0, 1]")
    z = read_only(z)
    return _smooth(z, float(alpha)) if z.size else z.copy()


def second_order_lowpass(z, alpha):
    """Two :func:`first_order_lowpass` stages of the same ``alpha`` in cascade (critically
    damped second order), causal::

        H(z) = (alpha / (1 - a z^-1))^2,   a = 1 - alpha

    Its ramp lag is twice a stage's, 2 (1 - alpha) / alpha samples, and it keeps
    alpha^4 (1 + a^2) / (1 - a^2)^3 of a white noise's variance (sum of h_k^2 with
    h_k = alpha^2 (k + 1) a^k).
    """
    return first_order_lowpass(first_order_lowpass(z, alpha), alpha)


@numba.njit(cache=True, nogil=True)
def _smooth(z, alpha):
    # As scipy.signal.lfilter([alpha], [1, alpha - 1]) computes it (tested), whose import
    # costs every baselines job a second; in this form alpha = 1 gives z exactly.
    y = np.empty_like(z)
    y[0] = z[0]
    beta = 1.0 - alpha
    for k in range(1, z.size):
        y[k] = alpha * z[k] + beta * y[k - 1]
    return y


def moving_average(z, n):
    """Causal moving average y_k = mean(z_{k-n+1..k}), over the k+1 samples available when
    k < n - 1. On a ramp it lags by (n - 1) / 2 samples once the window is full.
    """
    n = int(n)
    if n < 1:
        raise ValueError("n must be >= 1")
    z = np.asarray(z, dtype=float)
    if not z.size:
        return z.copy()
    y = np.convolve(z, np.full(n, 1.0 / n))[:z.size]  # each output summed afresh: no running-sum drift
    head = min(n - 1, z.size)
    y[:head] = np.cumsum(z[:head]) / np.arange(1, head + 1)
    return y


def lowpass_alpha_for_lag(lag_samples):
    """alpha of :func:`first_order_lowpass` whose ramp lag (1 - alpha)/alpha is ``lag_samples``:
    alpha = 1 / (1 + lag)."""
    if lag_samples < 0:
        raise ValueError("lag must be >= 0")
    return 1.0 / (1.0 + float(lag_samples))


def moving_average_for_lag(lag_samples):
    """Window n of :func:`moving_average` whose ramp lag (n - 1)/2 is nearest ``lag_samples``:
    n = round(2 lag + 1) (halves rounded up), at least 1."""
    if lag_samples < 0:
        raise ValueError("lag must be >= 0")
    return max(1, int(np.floor(2.0 * float(lag_samples) + 1.5)))
