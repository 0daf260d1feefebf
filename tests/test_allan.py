"""Allan deviation and IEEE 952 noise terms on data with known terms."""
import allantools
import numpy as np
import pytest

from gyroakf import allan

TRUTH = {"Q": 0.0, "N": 0.26, "B": 5.1, "K": 20.0}  # arcsec, deg/sqrt(h), deg/h, deg/h/sqrt(h)
FS, SECONDS, SEEDS = 10.0, 2e4, range(8)


@pytest.fixture(scope="module")
def runs():
    out = []
    for seed in SEEDS:
        y = allan.synthesize(int(SECONDS * FS), FS, TRUTH, np.random.default_rng(seed))
        a = allan.adev(y, FS, allan.log_taus(y.size, FS))
        out.append((a, allan.fit_noise_terms(a, y.size, FS, "NBK", replicas=30, seed=seed),
                    allan.noise_terms(a)))
    return out


def test_log_taus():
    t = allan.log_taus(720_000, 100.0)
    assert t[0] == 0.01 and t[-1] == pytest.approx(720.0, rel=0.01)
    per_decade = (t.size - 1) / np.log10(t[-1] / t[0])
    assert 10 <= per_decade <= 16 and np.all(np.diff(t) > 0)


@pytest.mark.parametrize("n,fs", [(10_000, 100.0), (54_321, 10.0)])
def test_compiled_oadev_matches_allantools(n, fs):
    rng = np.random.default_rng(n)
    y = 40 + rng.normal(0, 0.16, n) + np.cumsum(rng.normal(0, 1e-3, n))
    taus = allan.log_taus(n, fs, 20, 0.45)
    t, d = allan.oadev(y, fs, taus)
    t_ref, d_ref, _, _ = allantools.oadev(y, rate=fs, data_type="freq", taus=taus)
    np.testing.assert_allclose(t, t_ref)
    np.testing.assert_allclose(d, d_ref, rtol=1e-9)


def test_adev_matches_allantools_and_white_noise_theory():
    y = np.random.default_rng(0).normal(0, 0.05, 200_000)
    a = allan.adev(y, 100.0, np.array([0.01, 0.1, 1.0]))
    _, ref, _, _ = allantools.oadev(y, rate=100.0, data_type="freq", taus=np.array([0.01, 0.1, 1.0]))
    np.testing.assert_allclose(a["adev_dps"], ref)
    # white rate noise: sigma(tau) = sigma_1 / sqrt(m)
    np.testing.assert_allclose(a["adev_dps"], 0.05 / np.sqrt([1, 10, 100]), rtol=0.05)
    assert np.all(a["lo_dps"] < a["adev_dps"]) and np.all(a["adev_dps"] < a["hi_dps"])
    assert np.all(np.diff(a["hi_dps"] / a["lo_dps"]) > 0)  # fewer clusters, wider interval


def test_joint_fit_recovers_known_terms_within_intervals(runs):
    for k in ("N", "B", "K"):
        covered = sum(f[k]["lo"] <= TRUTH[k] <= f[k]["hi"] for _, f, _ in runs)
        assert covered >= 6, (k, covered)  # 95 % intervals, 8 independent records
        mean = np.mean([f[k]["value"] for _, f, _ in runs])
        assert mean == pytest.approx(TRUTH[k], rel=0.06 if k != "K" else 0.25)


def test_ieee_graphical_reading_is_biased_where_terms_overlap(runs):
    # The slope -1/2 line and min/0.664 absorb their neighbours: both read high here,
    # which is why the joint fit is reported next to them.
    n = np.mean([g["N"]["value"] for _, _, g in runs])
    b = np.mean([g["B"]["value"] for _, _, g in runs])
    assert TRUTH["N"] < n < 1.1 * TRUTH["N"]
    assert 1.1 * TRUTH["B"] < b < 1.5 * TRUTH["B"]


def test_ieee_reading_on_white_noise_alone():
    y = allan.synthesize(400_000, 100.0, {"Q": 0.0, "N": 0.26, "B": 0.0, "K": 0.0},
                         np.random.default_rng(5))
    g = allan.noise_terms(allan.adev(y, 100.0, allan.log_taus(y.size, 100.0)))
    assert g["N"]["lo"] <= 0.26 <= g["N"]["hi"] and g["N"]["value"] == pytest.approx(0.26, rel=0.02)
    assert np.isnan(g["K"]["value"]) and np.isnan(g["Q"]["value"])


def test_mean_ratio_over_covered_range():
    t = np.array([0.01, 0.1, 1.0, 10.0])
    r, (lo, hi) = allan.mean_ratio(t, np.array([1, 2, 3, 4.0]), np.ones(4), 0.01, 1.0)
    assert r == pytest.approx(2.0) and (lo, hi) == (0.01, 1.0)
    r, _ = allan.mean_ratio(t, np.ones(4), np.ones(4), 100, 1000)
    assert np.isnan(r)


def test_thinned_oadev_agrees_with_exact():
    rng = np.random.default_rng(9)
    y = rng.normal(0, 0.1, 400_000) + allan.synthesize(400_000, 100.0, {"B": 5.1}, rng)
    taus = allan.log_taus(y.size, 100.0)
    t, exact = allan.oadev(y, 100.0, taus)
    _, thin = allan.oadev(y, 100.0, taus, max_terms=20_000)
    np.testing.assert_allclose(thin[t < 0.08], exact[t < 0.08])  # m < 8: never thinned
    np.testing.assert_allclose(thin, exact, rtol=0.03)
