import numpy as np
import pytest

from gyroakf.experiments import metrics
from gyroakf.io import ingest


def test_lag_of_a_delayed_ramp_profile():
    fs = 100.0
    t = np.arange(0, 60, 1 / fs)
    ref = np.interp(t, [0, 20, 25, 45, 60], [3, 150, 150, 0, 0])
    y = metrics.shift(ref, 7.3) + np.random.default_rng(0).normal(0, 0.1, t.size)
    d = metrics.error_decomposition(y, ref, fs, 50)
    assert d["lag_samples"] == pytest.approx(7.3, abs=0.3)
    assert d["lag_ms"] == pytest.approx(73, abs=3)
    assert d["noise_var"] == pytest.approx(0.01, rel=0.1)
    assert d["err_var"] > d["noise_var"]


def test_variance_variants():
    rng = np.random.default_rng(1)
    k = np.arange(10000)
    y = 0.001 * k + rng.normal(0, 1, k.size)
    v = metrics.variance_variants(y, 500)
    assert v["var_detrended"] == pytest.approx(1.0, rel=0.05)
    assert v["var"] == pytest.approx(1.0 + (0.001 * 10000) ** 2 / 12, rel=0.05)
    assert v["var_movmean"] < v["var_detrended"]


def test_trapezoid_reference_from_rate_and_angle():
    fs = 10.0
    t = np.arange(0, 60, 1 / fs)
    truth = np.interp(t, [8, 11, 8 + 3 + 36, 8 + 3 + 36 + 3], [0, 30, 30, 0], left=0, right=0)
    y = truth + 0.08 + np.random.default_rng(2).normal(0, 0.02, t.size)  # bias + noise
    angle = np.trapezoid(truth, t)
    ref = ingest.trapezoid_reference(t, y, 30.0, angle)
    assert np.trapezoid(ref, t) == pytest.approx(angle, rel=1e-3)
    assert np.max(np.abs(ref - truth)) < 1.5  # within one sample of ramp timing at 10 deg/s^2


def test_despike_replaces_only_outliers():
    rng = np.random.default_rng(3)
    y = rng.normal(0, 0.4, 5000)
    y[[100, 2000]] = [17.0, -9.0]
    clean, bad = ingest.despike(y, 8.0)
    assert list(bad) == [100, 2000]
    assert abs(clean[100]) < 2 and np.array_equal(np.delete(clean, bad), np.delete(y, bad))


def test_lag_costs_equal_shifted_variances():
    """The costs from sums are the variances of y minus each shifted reference (ends held),
    for leads and lags and a search wider than what a short record allows."""
    rng = np.random.default_rng(3)
    t = np.arange(3000) / 100.0
    ref = np.interp(t, [0, 5, 15, 18, 28, 30], [3, 3, 150, 150, 3, 3])
    y = metrics.shift(ref, -4.6) + rng.normal(0, 0.2, t.size)
    for max_lag in (0, 7, 250):
        brute = np.array([np.var(y - metrics.shift(ref, L)) for L in range(-max_lag, max_lag + 1)])
        np.testing.assert_allclose(metrics.lag_costs(y, ref, max_lag), brute, rtol=1e-7)
    assert np.argmin(metrics.lag_costs(y, ref, 50)) - 50 == -5
    short = metrics.lag_costs(y[:20], ref[:20], 40)  # capped at n - 1 lags either way
    assert short.size == 2 * 19 + 1


def test_detrended_variance_is_polyfits_line():
    """The closed-form line is numpy's least-squares line (polyfit, degree 1)."""
    rng = np.random.default_rng(3)
    y = np.cumsum(rng.normal(size=5001)) * 0.01 + 0.3 * np.arange(5001) / 5000 + rng.normal(size=5001)
    k = np.arange(y.size)
    want = np.var(y - np.polyval(np.polyfit(k, y, 1), k), ddof=1)
    assert metrics.variance_variants(y, 50)["var_detrended"] == pytest.approx(want, rel=1e-12)
