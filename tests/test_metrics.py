import numpy as np
import pytest

from gyroakf import metrics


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
