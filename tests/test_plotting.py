"""The decimation of long series for line plots keeps what the full line shows."""
import numpy as np
import pytest

from gyroakf.experiments.plotting import envelope


@pytest.mark.parametrize("n", [2_001, 2_999, 20_001, 720_000])
def test_envelope_keeps_every_runs_extremes_in_time_order(n):
    rng = np.random.default_rng(5)
    t = np.arange(n) / 100.0
    y = rng.standard_normal(n) + np.sin(t / 7.0)
    y[n // 3 + 1] = 9.0  # a single-sample spike: kept wherever it falls
    te, ye = envelope(t, y, buckets=1000)
    k = -(-n // 1000)
    edges = np.r_[np.arange(0, n, k), n]  # the documented runs: k samples, the last one shorter
    assert ye.size == 2 * (edges.size - 1) <= 2000 and np.all(np.diff(te) >= 0)
    idx = np.round(te * 100).astype(int)
    np.testing.assert_array_equal(y[idx], ye)  # points of the series, at their own times
    for a, b, lo, hi in zip(edges[:-1], edges[1:], ye[0::2], ye[1::2]):
        assert {lo, hi} == {y[a:b].min(), y[a:b].max()}
    assert ye.max() == 9.0 and ye.min() == y.min()


def test_envelope_returns_short_series_whole():
    t, y = np.arange(2000.0), np.arange(2000.0) ** 2
    te, ye = envelope(t, y, buckets=1000)
    assert te is t and ye is y
