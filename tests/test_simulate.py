"""The simulator reproduces what it was calibrated to, and its parts are what they claim."""
from pathlib import Path

import allantools
import numpy as np
import pytest
import yaml

from gyroakf.common import paper
from gyroakf.io import simulate as sim

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def params():
    m = yaml.safe_load(open(ROOT / "config/datasets/adis16488-sim.yaml"))
    t1 = paper.numbers()["table1_variance"]
    p = {"seed": 1, "constant_duration_s": 60, "arw_dpsh": 0.26, "bias_dps": 0.1,
         "bias_instability_dph": 5.1, "rrw_dphsh": 0.0,
         "quantization_lsb_dps": 0.0, "drift_warmup_s": 1200, **m["simulate"]}
    p.update(sample_rate_hz=m["sample_rate_hz"], table_rate_dps=[r["rate_dps"] for r in t1],
             table_var_dps2=[r["variance"] for r in t1], target_changing_error_var_dps2=0.2686,
             target_long_var_dps2=0.0985)
    return p


def test_datasheet_arw_gives_paper_q():
    assert sim.white_variance_dps2(0.26, 100) == pytest.approx(0.0019, abs=3e-5)


@pytest.mark.parametrize("colour", ["blue", "white"])
def test_per_rate_variance_matches_table1(params, colour):
    # Both hypotheses are calibrated alike: the same raw per-rate variance, blue or white.
    p = dict(params, excess_colour=colour)
    cal = sim.calibration(p)
    z, lag1 = [], []
    for k, (rate, target) in enumerate(zip(p["table_rate_dps"], p["table_var_dps2"])):
        y = sim.simulate_log(sim.constant_profile(rate, 60, 100), p, cal["scale_error"], k)
        # sampling s.d. of a variance estimate from 6000 nearly independent samples
        z.append((y.var(ddof=1) - target) / (target * np.sqrt(2 / y.size)))
        d = y - y.mean()
        lag1.append(np.dot(d[1:], d[:-1]) / np.dot(d, d))
    z = np.array(z)
    assert np.all(np.abs(z) < 4.5)
    assert abs(z.mean()) < 4.5 / np.sqrt(z.size)
    if colour == "white":  # neighbouring samples uncorrelated, within sampling error
        assert np.all(np.abs(lag1) < 4.5 / np.sqrt(6000))
    else:  # blue: lag-1 autocorrelation -v/2 / V_table, below -0.4 for most of Table 1
        assert np.median(lag1) < -0.4


def test_calibrated_raw_statistics(params):
    cal = sim.calibration(params)
    lg = params["long"]
    y = sim.simulate_log(sim.constant_profile(lg["rate_dps"], lg["duration_s"], 100), params,
                         cal["scale_error"], 99, cal["drift_amplitude_dps"])
    assert y.var(ddof=1) == pytest.approx(0.0985, rel=0.05)
    ref = cal["changing_ref_dps"]
    errs = [np.var(sim.simulate_log(ref, params, cal["scale_error"], 100 + s) - ref, ddof=1)
            for s in range(5)]
    assert np.mean(errs) == pytest.approx(0.2686, rel=0.03)
    assert 0.005 < cal["scale_error"] < 0.015  # a ~1 % scale-factor error closes the gap


def test_changing_profile_shape():
    p = sim.changing_profile(3, 150, 30, 3, 12, 100)
    assert p.size == 7500 and p[0] == 3 and p.max() == 150 and np.all(p[-1200:] == 0)
    assert np.allclose(np.diff(p[:2999]), 147 / 3000)


def test_high_frequency_noise_leaves_arw_alone(params):
    # Where the slope -1 part has died out (tau = 10 s, about 1 % of the Allan variance)
    # ADEV follows the datasheet ARW, 0.26 deg/sqrt(h) -> 15.6/sqrt(10) deg/h, although
    # the per-sample variance is 14x the white part.
    p = dict(params, bias_instability_dph=0.0)
    y = sim.simulate_log(sim.constant_profile(0.0, 2000, 100), p, 0.0, 5)
    taus, adev, *_ = allantools.oadev(y, rate=100, data_type="freq", taus=np.array([10.0]))
    assert adev[0] * 3600 == pytest.approx(0.26 * 60 / np.sqrt(10), rel=0.1)
    assert y.var() > 10 * sim.white_variance_dps2(0.26, 100)


def test_flicker_floor_is_0664_b():
    # Flicker alone: flat ADEV at 0.664 B over every tau (IEEE 952), B = 5.1 deg/h.
    rng = np.random.default_rng(3)
    x = sim.flicker_noise(2**20, 5.1 / 3600, rng)
    t, adev, *_ = allantools.oadev(x, rate=10, data_type="freq", taus=np.array([1.0, 10.0, 100.0]))
    np.testing.assert_allclose(adev * 3600, 0.664 * 5.1, rtol=0.12)


def test_expected_slow_variance_matches_simulation():
    p = {"bias_instability_dph": 500.0, "rrw_dphsh": 0.0, "sample_rate_hz": 100}
    rng = np.random.default_rng(4)
    v = [sim.flicker_noise(4000, 500 / 3600, rng).var(ddof=1) for _ in range(300)]
    assert np.mean(v) == pytest.approx(sim.expected_slow_variance(p, 4000), rel=0.06)


def test_seeded_and_deterministic(params):
    a = sim.simulate_log(np.full(500, 10.0), params, 0.01, 3)
    b = sim.simulate_log(np.full(500, 10.0), params, 0.01, 3)
    c = sim.simulate_log(np.full(500, 10.0), params, 0.01, 4)
    np.testing.assert_array_equal(a, b)
    assert not np.allclose(a, c)


@pytest.fixture(scope="module")
def white(params):
    return dict(params, excess_colour="white")


def test_white_hypothesis_arw_is_implied_by_table1(white):
    # ARW = 60 sqrt(V_table / fs) (about 0.98 deg/sqrt(h) at the paper's 40 deg/s), read from
    # the ADEV at tau = 1 s and 10 s within 4 sampling s.d. (Greenhall EDF, white FM).
    t1 = {e["rate_dps"]: e["variance"] for e in paper.numbers()["table1_variance"]}
    target = 60 * np.sqrt(t1[40] / 100)
    assert sim.sensor_arw_dpsh(40, white) == pytest.approx(target, rel=1e-12)
    assert sim.sensor_arw_dpsh(40, dict(white, excess_colour="blue")) == white["arw_dpsh"]
    p = dict(white, bias_instability_dph=0.0)
    y = sim.simulate_log(sim.constant_profile(40.0, 2000, 100), p, 0.0, 5)
    taus = np.array([1.0, 10.0])
    _, adev, *_ = allantools.oadev(y, rate=100, data_type="freq", taus=taus)
    for tau, a in zip(taus, adev):
        edf = allantools.edf_greenhall(alpha=0, d=2, m=int(tau * 100), N=y.size, overlapping=True)
        assert abs(a * 60 * np.sqrt(tau) / target - 1) < 4 * np.sqrt(0.5 / edf)


def test_excess_colour_is_checked(params):
    with pytest.raises(ValueError, match="excess_colour"):
        sim.simulate_log(np.full(10, 1.0), dict(params, excess_colour="pink"), 0.0, 1)


def test_white_dataset_differs_from_the_default_only_in_the_hypothesis():
    # Same logs, seed, profiles and calibration targets: only the noise colour (and so the
    # ARW) and the Monte Carlo switch differ.
    load = lambda n: yaml.safe_load(open(ROOT / f"config/datasets/{n}.yaml"))  # noqa: E731
    default, white = load("adis16488-sim"), load("adis16488-sim-white")
    sim_w = dict(white.pop("simulate"))
    assert (sim_w.pop("excess_colour"), sim_w.pop("monte_carlo")) == ("white", False)
    assert sim_w == default.pop("simulate")
    for k in ("name", "sensor"):
        assert white.pop(k) != default.pop(k)
    assert white == default
