"""Monte Carlo replicates: deterministic, and the same numbers the pipeline gives."""
import numpy as np
import pytest

from gyroakf.common import paper
from gyroakf.experiments import montecarlo
from gyroakf.io import simulate

RATES = [-150, -40, -5, 5, 40, 150]


@pytest.fixture(scope="module")
def setup():
    t1 = paper.numbers()["table1_variance"]
    p = {"seed": 7, "constant_duration_s": 20, "arw_dpsh": 0.26, "bias_dps": 0.1,
         "bias_instability_dph": 5.1, "rrw_dphsh": 0.0, "quantization_lsb_dps": 0.0,
         "drift_warmup_s": 1200, "sample_rate_hz": 100,
         "changing_rate": {"start_dps": 3, "peak_dps": 150, "ramp_s": 8, "hold_s": 2, "static_s": 3},
         "long": {"rate_dps": 40, "duration_s": 300},
         "table_rate_dps": [r["rate_dps"] for r in t1], "table_var_dps2": [r["variance"] for r in t1],
         "target_changing_error_var_dps2": 0.2686, "target_long_var_dps2": 0.0985}
    cal = simulate.calibration(p)
    cfg = {"rates_dps": RATES, "constant_rate_dps": 40, "variance_order": 4, "max_order_checked": 6,
           "floor_dps2": 1e-4,
           "d": 1, "ar_order": "bic", "max_ar_order": 4, "alpha": 0.05, "max_test_samples": 20000,
           "r_static": "model_at_zero", "rate_source": "estimate", "model_sources": ["fitted", "paper"],
           "burn_in_s": 1.0, "taus_per_decade": 15, "max_tau_fraction": 0.1,
           "adev_ranges_s": [[0.01, 1.0], [100.0, 1000.0]]}
    return p, cal, cfg


def test_replicate_is_deterministic_and_seed_dependent(setup):
    p, cal, cfg = setup
    a, b, c = (montecarlo.replicate(p, cal, cfg, s) for s in (1, 1, 2))
    assert a == b and a != c
    assert 0 < a["constant_paper_kf_over_raw"] < 1
    assert 0.5 < a["adev_fitted_0.01_1_s"] < 1.5


def test_replicate_honours_auto_orders(setup):
    """variance_model.order: auto and timeseries.d: auto choose from the replicate's own data,
    as the pipeline's stages do."""
    p, cal, cfg = setup
    a = montecarlo.replicate(p, cal, {**cfg, "variance_order": "auto", "d": "auto"}, 1)
    assert a["d"] in (0, 1, 2) and 0 <= a["variance_order"] <= 6
    fixed = montecarlo.replicate(p, cal, cfg, 1)
    assert fixed["d"] == 1 and fixed["variance_order"] == 4


def test_summary_flags_only_intervals_that_exclude_one():
    rows = [{"seed": s, "ar_order": 3, "x_akf_over_kf": 1 + 0.01 * (s - 5), "y_akf_over_kf": 0.5,
             "z_kf_over_raw": 0.3} for s in range(11)]
    out = {r["quantity"]: r for r in montecarlo.summarise(rows)}
    assert out["x_akf_over_kf"]["akf_differs_from_kf"] is False
    assert out["y_akf_over_kf"]["akf_differs_from_kf"] is True
    assert "akf_differs_from_kf" not in out["z_kf_over_raw"]
    assert out["x_akf_over_kf"]["mean"] == pytest.approx(1.0) and out["x_akf_over_kf"]["replicates"] == 11
    assert np.isclose(out["z_kf_over_raw"]["lo"], 0.3)


def test_replicate_honours_d_auto_and_the_variance_order(setup):
    """d: auto runs the stationarity tests on the replicate's own logs; the variance order is
    capped at rates - 1 as in the pipeline."""
    p, cal, cfg = setup
    auto = montecarlo.replicate(p, cal, dict(cfg, d="auto"), 1)
    fixed = montecarlo.replicate(p, cal, dict(cfg, d=auto["d"]), 1)
    assert auto == fixed
    # Simulated white noise on a drifting bias: the tests settle on d = 0 or 1, never 2.
    assert auto["d"] in (0, 1)
    with pytest.warns(UserWarning, match="order 5"):
        capped = montecarlo.replicate(p, cal, dict(cfg, variance_order=8), 1)
    assert capped == montecarlo.replicate(p, cal, dict(cfg, variance_order=5), 1)
