"""Allan deviation and IEEE 952 noise terms on data with known terms."""
import math

import allantools
import numpy as np
import pytest

from gyroakf.noise import allan, allan_fit, ieee952

TRUTH = {"Q": 0.0, "N": 0.26, "B": 5.1, "K": 20.0}  # arcsec, deg/sqrt(h), deg/h, deg/h/sqrt(h)
FS, SECONDS, SEEDS = 10.0, 2e4, range(8)


@pytest.fixture(scope="module")
def runs():
    out = []
    for seed in SEEDS:
        y = allan_fit.synthesize(int(SECONDS * FS), FS, TRUTH, np.random.default_rng(seed))
        a = allan.adev(y, FS, allan.log_taus(y.size, FS))
        out.append((a, allan_fit.fit_noise_terms(a, y.size, FS, "NBK", seed=seed), ieee952.noise_terms(a)))
    return out


def test_log_taus():
    t = allan.log_taus(720_000, 100.0)
    assert t[0] == 0.01 and t[-1] == pytest.approx(720.0, rel=0.01)
    per_decade = (t.size - 1) / np.log10(t[-1] / t[0])
    assert 10 <= per_decade <= 16 and np.all(np.diff(t) > 0)


def test_reordered_oadev_sums_are_within_1e13_of_the_exact_sums():
    # 2 h at 100 Hz, the Monte Carlo's long run: the compiled sums may be vectorised in any order
    y = 40 + np.random.default_rng(3).normal(0, 0.16, 720_000)
    x = np.r_[0.0, np.cumsum(y - y.mean())] / 100.0
    ms = np.array([1, 7, 100, 10_000, 72_000])
    sums = allan._oavar_sums(x, ms, np.ones_like(ms))
    exact = [math.fsum((x[2 * m:] - 2.0 * x[m:-m] + x[:-2 * m]) ** 2) for m in ms]
    np.testing.assert_allclose(sums, exact, rtol=1e-13, atol=0)


@pytest.mark.parametrize("n,fs", [(10_000, 100.0), (54_321, 10.0)])
def test_compiled_oadev_matches_allantools(n, fs):
    rng = np.random.default_rng(n)
    y = 40 + rng.normal(0, 0.16, n) + np.cumsum(rng.normal(0, 1e-3, n))
    taus = allan.log_taus(n, fs, 20, 0.45)
    t, d = allan.oadev(y, fs, taus)
    t_ref, d_ref, _, _ = allantools.oadev(y, rate=fs, data_type="freq", taus=taus)
    np.testing.assert_allclose(t, t_ref)
    np.testing.assert_allclose(d, d_ref, rtol=1e-9)


def test_oadev_of_a_read_only_or_strided_record_is_the_same():
    # a memory-mapped .npy is read-only, a column of a table strided (test_jit: neither
    # compiles the kernel again)
    y = 40 + np.random.default_rng(8).normal(0, 0.16, (3000, 2))
    taus = allan.log_taus(3000, 100.0, 10, 0.45)
    ref = allan.oadev(np.ascontiguousarray(y[:, 0]), 100.0, taus)
    frozen = np.ascontiguousarray(y[:, 0])
    frozen.flags.writeable = False
    for rec in (frozen, y[:, 0], list(y[:, 0])):
        np.testing.assert_array_equal(allan.oadev(rec, 100.0, taus)[1], ref[1])


def test_adev_matches_allantools_and_white_noise_theory():
    y = np.random.default_rng(0).normal(0, 0.05, 200_000)
    a = allan.adev(y, 100.0, np.array([0.01, 0.1, 1.0]))
    _, ref, _, _ = allantools.oadev(y, rate=100.0, data_type="freq", taus=np.array([0.01, 0.1, 1.0]))
    np.testing.assert_allclose(a["adev_dps"], ref)
    # white rate noise: sigma(tau) = sigma_1 / sqrt(m)
    np.testing.assert_allclose(a["adev_dps"], 0.05 / np.sqrt([1, 10, 100]), rtol=0.05)
    assert np.all(a["lo_dps"] < a["adev_dps"]) and np.all(a["adev_dps"] < a["hi_dps"])
    assert np.all(np.diff(a["hi_dps"] / a["lo_dps"]) > 0)  # fewer clusters, wider interval


# Record lengths and averaging factors that reach every case of Greenhall's EDF: the basic
# sum with F = m and F = inf, the tables (r > 3) and the 100-term sum (r <= 3).
EDF_CASES = [(a, int(m), n) for n in (40, 1000, 72_000, 720_000) for a in (-2, -1, 0, 1, 2)
             for m in np.unique(np.round(np.logspace(0, np.log10((n - 3) // 2), 25)))]


def test_edf_and_interval_equal_allantools():
    own, ref = [], []
    for a, m, n in EDF_CASES:
        if a == 2 and np.ceil((n - 2 * m) / m) <= 2:  # no EDF there
            with pytest.raises(ValueError, match="no EDF"):
                allan.edf_greenhall(a, m, n)
            with pytest.raises(NotImplementedError):
                allantools.edf_greenhall(alpha=a, d=2, m=m, N=n, overlapping=True)
            continue
        own.append(allan.edf_greenhall(a, m, n))
        ref.append(allantools.edf_greenhall(alpha=a, d=2, m=m, N=n, overlapping=True))
    np.testing.assert_array_equal(own, ref)
    dev = np.linspace(0.01, 1.0, len(own))
    lo, hi = allan.deviation_interval(dev, np.array(own), 0.683)
    ref_lo, ref_hi = np.array([allantools.confidence_interval(d, e, ci=0.683) for d, e in zip(dev, own)]).T
    np.testing.assert_array_equal(lo, ref_lo)
    np.testing.assert_array_equal(hi, ref_hi)
    # The grid itself reaches the four cases (for alpha <= 0; alpha = +1 always takes F = m).
    branches = {"sum, F = m" if 3 * m <= 100 else "sum, F = inf" if n - 2 * m <= 100
                else "table" if (n - 2 * m) / m > 3 else "100-term sum" for _, m, n in EDF_CASES}
    assert len(branches) == 4
    for bad in [(0, 5, 10), (0, 0, 10), (3, 5, 1000), (0.5, 5, 1000)]:  # M < 1, m < 1, alpha
        with pytest.raises(ValueError):
            allan.edf_greenhall(*bad)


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
    y = allan_fit.synthesize(400_000, 100.0, {"Q": 0.0, "N": 0.26, "B": 0.0, "K": 0.0},
                         np.random.default_rng(5))
    g = ieee952.noise_terms(allan.adev(y, 100.0, allan.log_taus(y.size, 100.0)))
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
    y = rng.normal(0, 0.1, 400_000) + allan_fit.synthesize(400_000, 100.0, {"B": 5.1}, rng)
    taus = allan.log_taus(y.size, 100.0)
    t, exact = allan.oadev(y, 100.0, taus)
    _, thin = allan.oadev(y, 100.0, taus, max_terms=20_000)
    np.testing.assert_allclose(thin[t < 0.08], exact[t < 0.08])  # m < 8: never thinned
    np.testing.assert_allclose(thin, exact, rtol=0.03)


@pytest.mark.parametrize("term,value", [("Q", 30.0), ("N", 0.26), ("B", 5.1), ("K", 20.0)])
def test_psd_model_gives_the_ieee_allan_variance(term, value):
    # int S |H_m|^2 df on a fine grid = the IEEE 952 AVAR of each term (m >> 1 for B and K,
    # whose discrete processes depart from the continuous law at m of a few samples).
    fs, size = 10.0, 1 << 22
    f = np.arange(1, size // 2 + 1) * fs / size
    ms = np.array([30, 1000])
    avar = ((allan_fit.psd_model(f, fs, {term: value}) * allan_fit.allan_response(f, fs, ms)).sum(1)
            * fs / size)
    expected = allan_fit.BASIS[term](ms / fs) * (value * ieee952.TO_SI[term]) ** 2
    np.testing.assert_allclose(avar, expected, rtol=0.01)


def test_avar_correlation_matches_resimulated_records():
    # Correlations of the AVAR estimates over 60 records against the PSD formula.
    n, truth = 50_000, {"N": 0.26, "B": 5.1, "K": 20.0}
    taus = allan.log_taus(n, FS)
    rng = np.random.default_rng(3)
    avar = np.array(allan_fit._time_domain_replicas(taus, n, FS, truth, 60, rng)) ** 2
    corr = allan_fit.avar_correlation(taus, n, FS, truth)
    emp = np.corrcoef(avar.T)
    for lag in (1, 3, 8):
        # 60 records: the sampling error of a correlation r is about (1 - r^2) / sqrt(60)
        se = (1 - np.diag(corr, lag) ** 2) / np.sqrt(60) + 0.02
        assert np.mean(np.abs(np.diag(emp, lag) - np.diag(corr, lag)) / se) < 2.0, lag
    assert np.all(np.linalg.eigvalsh(corr) > -1e-9) and np.allclose(np.diag(corr), 1.0)


@pytest.mark.slow
def test_avar_domain_intervals_match_time_domain_bootstrap(runs):
    # The AVAR-domain draws stand in for resimulated records: same record, same fit, the
    # intervals agree within the percentile noise of 200 time-domain replicas.
    a, _, _ = runs[0]
    n = int(SECONDS * FS)
    ref = allan_fit.fit_noise_terms(a, n, FS, "NBK", replicas=200, seed=11, domain="time")
    new = allan_fit.fit_noise_terms(a, n, FS, "NBK", replicas=2000, seed=11)
    for k in "NBK":
        assert new[k]["value"] == ref[k]["value"]
        w_ref, w_new = ref[k]["hi"] - ref[k]["lo"], new[k]["hi"] - new[k]["lo"]
        assert w_new == pytest.approx(w_ref, rel=0.25), (k, ref[k], new[k])
        assert new[k]["lo"] == pytest.approx(ref[k]["lo"], rel=0.2)
        assert new[k]["hi"] == pytest.approx(ref[k]["hi"], rel=0.2)


def test_mean_increment_covariance_matches_the_exact_weights():
    # The ramp's cross term: dbar_m = sum_j w_j y_j with w from the definition (the mean over
    # k < M of x_{k+2m} - 2 x_{k+m} + x_k, x_k = tau_0 sum_{j<k} y_j), and the exact covariance
    # of white (w w^T), angle-white (its differences) and random-walk (its reverse cumulative
    # sums) noise, as synthesize generates them, against the frequency-domain formula.
    n, fs = 20_000, 100.0
    taus = allan.log_taus(n, fs)
    ms = np.round(taus * fs).astype(int)
    big_m = n + 1 - 2 * ms
    j = np.arange(n)
    after = [lambda t, M=M: M - np.clip(t + 1, 0, M) for M in big_m]  # #{k < M: k > t}
    w = np.array([(after[i](j - 2 * m) - 2 * after[i](j - m) + after[i](j)) / (fs * big_m[i])
                  for i, m in enumerate(ms)])
    truth = {"N": 0.26, "Q": 4.0, "K": 200.0}
    si = {k: v * ieee952.TO_SI[k] for k, v in truth.items()}
    dw, rev = np.diff(w, prepend=0.0, append=0.0, axis=1), np.cumsum(w[:, ::-1], axis=1)
    exact = {"N": si["N"] ** 2 * fs * w @ w.T, "Q": (fs * si["Q"]) ** 2 * dw @ dw.T,
             "K": si["K"] ** 2 / fs * rev @ rev.T}
    for k, cov in exact.items():
        formula = allan_fit.mean_increment_covariance(taus, n, fs, {k: truth[k]})
        np.testing.assert_allclose(np.diag(formula), np.diag(cov), rtol=1e-2, err_msg=k)
        d, de = np.sqrt(np.diag(formula)), np.sqrt(np.diag(cov))
        np.testing.assert_allclose(formula / np.outer(d, d), cov / np.outer(de, de), atol=1e-2, err_msg=k)


@pytest.mark.slow
def test_avar_domain_intervals_with_a_ramp_match_time_domain_bootstrap():
    # A ramp with white, flicker, angle and random-walk noise, 2 h at 100 Hz (about the terms
    # of the default dataset's raw fit): the AVAR-domain intervals, the ramp held fixed but for
    # its cross term, as wide as resimulation's (scaling the ramp's share as chi^2 made them
    # 2.8-78x wider), and holding the truth.
    truth, n, fs = {"Q": 4.0, "N": 0.263, "B": 5.0, "K": 192.0, "R": 2900.0}, 720_000, 100.0
    width = {"avar": [], "time": []}
    for seed in range(6):
        y = allan_fit.synthesize(n, fs, truth, np.random.default_rng([5, seed]))
        a = allan.adev(y, fs, allan.log_taus(n, fs))
        for domain, replicas in (("avar", 1000), ("time", 30)):
            f = allan_fit.fit_noise_terms(a, n, fs, "QNBKR", replicas=replicas, seed=seed, domain=domain)
            width[domain].append([f[k]["hi"] - f[k]["lo"] for k in "QNBKR"])
            if domain == "avar":
                assert sum(f[k]["lo"] <= truth[k] <= f[k]["hi"] for k in "QNBKR") >= 4, (seed, f)
    ratio = np.median(width["avar"], axis=0) / np.median(width["time"], axis=0)
    assert np.all((0.6 < ratio) & (ratio < 1.6)), dict(zip("QNBKR", ratio))
