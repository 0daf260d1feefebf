"""Motion data: the joint calibration with a time offset and V(w) from the aligned residual,
on the synthetic motion rig of motion_rig.py (known delay, scale, bias and V(w))."""
import numpy as np
import pytest
from motion_rig import BIAS, DELAY_S, FS, SCALE, motion_log, profiles, true_var_dps2

from gyroakf.io import calibration as C
from gyroakf.noise import variance as V


@pytest.fixture(scope="module")
def rig():
    rng = np.random.default_rng(30)
    return [motion_log(p, rng) for p in profiles()]


def test_delayed_reference_is_the_shifted_signal():
    t = np.arange(4000) / FS
    f = lambda t: 50 * np.sin(2 * np.pi * 0.3 * t) + 20 * np.cos(2 * np.pi * 1.1 * t)  # noqa: E731
    for d in (0.0, 1.0, 2.37, -4.6):
        got = C.delay_reference(f(t), d)[20:-20]
        np.testing.assert_allclose(got, f(t - d / FS)[20:-20], atol=2e-3)
    np.testing.assert_array_equal(C.delay_reference(np.arange(10.0), 0.0).round(12), np.arange(10.0))


def test_delay_scale_bias_and_sign_recovered(rig):
    for _, gyro, enc, _ in rig:
        cal = C.fit_calibration_delay(gyro, C.reference_to_dps(enc, "rpm", -1), FS)
        assert abs(cal["delay_ms"] - 1e3 * DELAY_S) < 1.0
        assert abs(cal["delay_ms"] - 1e3 * DELAY_S) < 3 * cal["delay_se_ms"] + 0.05
        assert cal["sign"] == 1 and not cal["delay_at_limit"]
        assert abs(cal["scale"] - SCALE) < 3 * cal["scale_se"]
        assert abs(cal["bias_dps"] - BIAS) < 3 * cal["bias_se_dps"]
        # Undeclared sign: found, and the delay with it.
        neg = C.fit_calibration_delay(gyro, C.reference_to_dps(enc, "rpm"), FS)
        assert neg["sign"] == -1 and neg["delay_ms"] == pytest.approx(cal["delay_ms"], abs=1e-6)


def test_without_delay_the_fit_is_worse(rig):
    _, gyro, enc, _ = rig[0]
    ref = C.reference_to_dps(enc, "rpm", -1)
    assert C.fit_calibration(gyro, ref)["residual_var_dps2"] > 10 * C.fit_calibration_delay(
        gyro, ref, FS)["residual_var_dps2"]


def test_gyro_leading_gives_a_negative_delay():
    rng = np.random.default_rng(2)
    t, gyro, enc, _ = motion_log(profiles()[1], rng, delay_s=-0.0412)
    cal = C.fit_calibration_delay(gyro, -6 * enc, FS)
    assert cal["delay_ms"] == pytest.approx(-41.2, abs=1.0)


def test_delay_beyond_the_search_range_is_flagged():
    rng = np.random.default_rng(4)
    t, gyro, enc, _ = motion_log(profiles()[0], rng, delay_s=0.15)
    cal = C.fit_calibration_delay(gyro, -6 * enc, FS, max_delay_s=0.1)
    assert cal["delay_at_limit"]
    assert any("widen calibration.max_delay_ms" in m for m in C.calibration_warnings(cal, "x", 0.1))


def test_delay_se_covers_the_truth_over_replicates():
    """The HAC standard error of d is honest: |error| < 2 SE in ~95 % of 40 runs."""
    rng = np.random.default_rng(5)
    hits = 0
    for _ in range(40):
        t, gyro, enc, _ = motion_log(profiles()[1], rng, duration_s=30)
        cal = C.fit_calibration_delay(gyro, -6 * enc, FS)
        hits += abs(cal["delay_ms"] - 1e3 * DELAY_S) < 2 * cal["delay_se_ms"]
    assert hits >= 33


def test_sample_and_hold_adds_half_the_hold():
    """A gyro held 3 samples: the held value is on average 1 sample old, seen as 10 ms more."""
    rng = np.random.default_rng(6)
    t, gyro, enc, _ = motion_log(profiles()[0], rng, bias=0.0)
    held = np.repeat(gyro[::3], 3)[:gyro.size]
    cal = C.fit_calibration_delay(held, -6 * enc, FS)
    assert C.hold_delay_ms(3, FS) == pytest.approx(10.0)
    assert cal["delay_ms"] == pytest.approx(1e3 * DELAY_S + C.hold_delay_ms(3, FS), abs=1.0)


def test_perfectly_aligned_noiseless_rig_has_zero_residual():
    t = np.arange(6000) / FS
    w = profiles()[0]
    for d in (0.0, 0.0237):
        logs = [(0.3 + 1.02 * w(t - d), w(t))]
        rows = V.motion_residual_variance(logs, FS, 25.0, 100, 0.1)["rows"]
        assert max(r["var_dps2"] for r in rows) < 1e-5 * true_var_dps2(0)  # the interpolation's error
        if d:
            assert min(r["var_unaligned_dps2"] for r in rows) > 0.01


def binned_truth(rig, width):
    """Mean true V over each bin's samples (the gyro's true rate, binned as the stage bins)."""
    w = np.concatenate([x[3] for x in rig])
    v = true_var_dps2(w)
    j = np.round(w / width)
    return {float(b * width): float(v[j == b].mean()) for b in np.unique(j)}


def test_binned_variance_after_alignment_matches_truth(rig):
    logs = [(g, C.reference_to_dps(e, "rpm", -1)) for _, g, e, _ in rig]
    rows = V.motion_residual_variance(logs, FS, 25.0, 200, 0.1)["rows"]
    truth = binned_truth(rig, 25.0)
    assert len(rows) >= 11
    within = [abs(r["var_dps2"] - truth[r["rate_dps"]]) < 2 * r["var_se_dps2"] for r in rows]
    assert np.mean(within) >= 0.8, rows
    # Unaligned, the same bins are far from the truth (the test could fail).
    far = [r["var_unaligned_dps2"] > 1.5 * truth[r["rate_dps"]] for r in rows]
    assert np.mean(far) >= 0.8
    for r in rows:
        # The rate-of-change share is what a 23.7 ms offset explains: (dw/dt)^2 d^2.
        assert r["var_unaligned_dps2"] - r["var_dps2"] == pytest.approx(
            r["var_per_ms2_dps2"] * (1e3 * DELAY_S) ** 2, rel=0.25, abs=0.05)


def test_delay_consistency():
    c = C.delay_consistency([23.7, 23.9, 23.5], [0.1, 0.1, 0.2])
    assert c["consistent"] and c["mean_ms"] == pytest.approx(23.76, abs=0.01)
    assert not C.delay_consistency([10.0, 23.9], [0.1, 0.1])["consistent"]
    assert C.delay_consistency([5.0], [1.0])["consistent"]


def test_report_states_one_delay_or_several():
    from gyroakf.report.sections import delay_lines
    cal = [{"log": f"changing_{i}", "delay_ms": d, "delay_se_ms": 0.1, "hold_delay_ms": 10.0}
           for i, d in enumerate((23.7, 23.8))]
    text = " ".join(delay_lines(cal))
    assert "One delay across the 2 runs: the gyro lags the reference by 23.8 +- 0.071 ms" in text
    assert "sample-and-hold accounts for 10 ms in changing_0, changing_1" in text
    cal[1]["delay_ms"] = -5.0
    assert "The delay differs between the 2 runs (-5 to 23.7 ms" in " ".join(delay_lines(cal))


def test_causes_come_from_the_decomposition():
    """A filter that smooths the noise but lags: the lag is named, and the lag-removed error
    shows the noise reduction apart from it."""
    from gyroakf.experiments import paper_runs
    from gyroakf.report.reproduction import cause_note
    rng = np.random.default_rng(8)
    t = np.arange(3000) / FS
    ref = 100 * np.sin(2 * np.pi * 0.5 * t)
    raw = ref + rng.normal(0, 1.0, t.size)
    lagged = np.interp(t - 0.05, t, ref) + rng.normal(0, 0.2, t.size)  # 50 ms late, 5x less noise
    run = {"log": "c", "model_source": "fitted", "raw": raw, "kf": lagged, "akf": lagged, "ref": ref}
    rows = {r["series"]: r for r in paper_runs.changing_rate(run, FS, 0.0, 0.2)}
    kf = rows["kf"]
    assert kf["lag_ms"] == pytest.approx(50, abs=1) and kf["err_var_over_raw"] > 1
    assert kf["lag_removed_over_raw"] == pytest.approx(0.04, rel=0.2)
    assert kf["lag_share"] + kf["noise_share"] + kf["bias_share"] == pytest.approx(1)
    note = cause_note(kf, "fitted")
    assert "mostly lag" in note
    assert f"own lag removed the error is {100 * kf['lag_removed_over_raw']:.1f}%" in note
    assert "mostly noise" in cause_note(rows["raw"], "fitted")


def test_quantisation_is_set_against_the_residual_not_the_motion():
    """A motion log quantised at 0.5 deg/s with 0.2 deg/s of noise: against the motion's spread
    the step looks negligible; against the residual it is 2.5 noise standard deviations."""
    from gyroakf.io import quality as Q
    rng = np.random.default_rng(9)
    t, gyro, enc, _ = motion_log(profiles()[0], rng, bias=0.0)
    ref = -6 * enc
    q = np.round((ref + rng.normal(0, 0.2, t.size)) / 0.5) * 0.5
    cal = C.fit_calibration_delay(q, ref, FS)
    resid = C.aligned_residual(q, ref, cal, FS)["residual_dps"]
    whole = Q.quality_row(t, q, FS)
    inside = Q.quality_row(t, q, FS, noise_dps=resid)
    assert whole["quantisation_over_sd"] < 0.01
    assert inside["quantisation_over_sd"] == pytest.approx(0.5 / np.std(resid, ddof=1))
    assert any("quantised in steps of 0.5" in m for m in Q.quality_warnings(inside, "m.csv"))
