"""Held logs decimated to the sensor's samples, and several records of one sensor fitted as one
(pooled wavelet and Allan variance, the records' agreement), against simulated truths."""
import numpy as np
import pandas as pd
import pytest
from scipy.signal import lfilter

from gyroakf.cli.main import main
from gyroakf.common.errors import DataError
from gyroakf.experiments import characterize as C
from gyroakf.experiments import repeatability as R
from gyroakf.io import ingest
from gyroakf.noise import allan, gmwm, records, wavelet
from gyroakf.noise import timeseries as ts

FS = 100.0
WN, RW = 0.01, 1e-7  # (deg/s)^2 per sample: white noise, random-walk increments
MODEL = gmwm.parse_model("WN+RW")
X = np.log([WN, RW])


def sim(n, rng, wn=WN):
    return gmwm.simulate(MODEL, np.log([wn, RW]), n, FS, rng)


# ---------------------------------------------------------------- held logs
def ar1(n, phi, rng):
    return lfilter([1.0], [1.0, -phi], rng.standard_normal(n))


def test_held_log_gets_the_ar_model_of_its_sensor_rate():
    """A sensor AR(1), phi 0.6 at 33.3 Hz, logged at 100 Hz with each sample held 3 times (the
    lab rig): after decimation the AR order and coefficient are those of the same sensor
    simulated at 33.3 Hz without a hold; fitted to the held log they are the logger's."""
    rng = np.random.default_rng(11)
    sensor = ar1(30_000, 0.6, rng)
    held = np.repeat(sensor, 3)[2:]  # the log starts inside a hold run
    log = {"t_s": np.arange(held.size) / FS, "rate_dps": held}
    out, fs, msgs = ingest.decimate_hold(log, FS, "rig.csv")
    assert fs == pytest.approx(FS / 3)
    assert msgs == ["rig.csv: held 3 samples; modelled at 33.33 Hz, the sensor's rate (one logged sample "
                    "in 3, from sample 1)"]
    assert np.array_equal(out["rate_dps"], sensor[1:])  # one sample per hold, not an average
    assert np.allclose(np.diff(out["t_s"]), 3 / FS)
    free = ar1(30_000, 0.6, np.random.default_rng(12))  # the sensor at its rate, no hold

    def order(y):
        rows = ts.select_order([y], 9)
        return min(rows, key=lambda r: r["bic"])["n"]

    assert order(out["rate_dps"]) == order(free) == 1
    dec, ref = ts.fit_ar([out["rate_dps"]], 1), ts.fit_ar([free], 1)
    assert abs(dec["ar"][0] - ref["ar"][0]) < 3 * np.hypot(dec["se"][0], ref["se"][0])
    assert abs(dec["ar"][0] - 0.6) < 4 * dec["se"][0]
    raw = ts.fit_ar([held], 1)
    assert raw["ar"][0] > 0.8 and order(held) > 1  # lags at multiples of 3: the logger's model


def test_irregular_hold_is_named_and_rates_that_differ_are_an_error():
    rng = np.random.default_rng(2)
    held = np.repeat(rng.standard_normal(3000), 3)
    held[3001] += 0.5  # a value change inside a hold run
    _, _, msgs = ingest.decimate_hold({"rate_dps": held}, FS, "g.csv")
    assert len(msgs) == 2 and "g.csv: rate_dps: 2 of" in msgs[1] and "not regular" in msgs[1]
    no_hold = {"rate_dps": rng.standard_normal(900)}
    assert ingest.decimate_hold(no_hold, FS, "g.csv") == (no_hold, FS, [])
    # an accelerometer held on another grid would lose samples: refused, not decimated
    with pytest.raises(DataError, match="g.csv: the gyro is held 3 samples and accel_x_ms2 is not on"):
        ingest.decimate_hold({"rate_dps": np.repeat(rng.standard_normal(300), 3),
                              "accel_x_ms2": rng.standard_normal(900)}, FS, "g.csv")
    with pytest.raises(DataError, match="a.npz 33.3333 Hz, b.npz 100 Hz"):
        ingest.modelled_rate_hz({"a.npz": {"fs_hz": FS / 3}, "b.npz": {"fs_hz": FS}})


# ---------------------------------------------------------------- pooling
def test_pooled_wv_is_the_coefficients_mean_and_its_dof_add():
    rng = np.random.default_rng(3)
    ys = [sim(4000, rng), sim(9000, rng)]
    w = [wavelet.haar_wv(y, 10) for y in ys]
    p = records.pool_wv(w)
    m = np.array([x["n_coef"] for x in w])
    assert np.allclose(p["wv"], (m * [x["wv"] for x in w]).sum(0) / m.sum(0))
    assert np.allclose(p["eta"], np.maximum(m.sum(0) / p["tau"], 1.0))
    assert np.array_equal(records.record_wv(p, 1)["wv"], w[1]["wv"])
    # The pooled ADEV at tau = m samples: each record's AVAR weighted by its n + 1 - 2m terms
    taus = allan.log_taus(9000, FS)
    a = [allan.adev(y, FS, taus[taus <= 0.1 * y.size / FS]) for y in ys]
    pa = records.pool_adev(a, [y.size for y in ys], FS)
    k = 3  # a tau both records have
    mm = round(pa["tau_s"][k] * FS)
    t = np.array([y.size + 1 - 2 * mm for y in ys])
    assert pa["adev_dps"][k] ** 2 == pytest.approx((t * [x["adev_dps"][k] ** 2 for x in a]).sum() / t.sum())
    assert pa["edf"][k] == pytest.approx(a[0]["edf"][k] + a[1]["edf"][k])


@pytest.fixture(scope="module")
def three():
    rng = np.random.default_rng(20)
    return [sim(40_000, rng) for _ in range(3)]


def test_three_records_of_one_process_agree_and_pool_narrower(three):
    cfg = {"model": "WN+RW", "bootstrap_replicas": 40, "weights": "bootstrap"}
    pooled = C.series_gmwm(three, FS, cfg)
    one = C.series_gmwm(three[0], FS, cfg)
    r = C.records_fits(pooled, FS, ["a", "b", "c"])
    assert r["agreement"]["overall"]["p_value"] > 0.05 and r["agreement"]["overall"]["agree"]
    for name, truth in (("sigma2", WN), ("gamma2", RW)):
        tp = next(t for t in pooled["terms"] if t["parameter"] == name)
        t1 = next(t for t in one["terms"] if t["parameter"] == name)
        assert tp["hi"] / tp["lo"] < t1["hi"] / t1["lo"], (name, tp, t1)
        # The pooled 95 % intervals covered the truth in 25 (WN) and 26 (RW) of 30 such sets
        # of three records (40 replicas each): on one set the pooled error is asserted within the
        # single record's interval half-width (log scale), and the WN within the pooled interval.
        assert abs(np.log(tp["value"] / truth)) < np.log(t1["hi"] / t1["lo"]) / 2, (name, tp, t1)
    wn = next(t for t in pooled["terms"] if t["parameter"] == "sigma2")
    assert wn["lo"] <= WN <= wn["hi"]
    rec = pd.DataFrame(r["fits"])
    assert list(rec.record.unique()) == ["pooled", "a", "b", "c"]


def test_a_record_with_doubled_white_noise_disagrees_where_white_noise_dominates(three):
    rng = np.random.default_rng(21)
    bad = [three[0] + np.sqrt(WN) * rng.standard_normal(three[0].size), three[1], three[2]]
    pooled = C.series_gmwm(bad, FS, {"model": "WN+RW", "bootstrap_replicas": 40, "weights": "bootstrap"})
    r = C.records_fits(pooled, FS, ["a", "b", "c"])
    ov = r["agreement"]["overall"]
    assert not ov["agree"] and ov["p_value"] < 1e-6
    # white noise dominates the WV where WN / tau > RW (tau^2 + 2) / (12 tau)
    tau = pooled["wv"]["tau"]
    white = WN / tau > RW * (tau**2 + 2) / (12 * tau)
    flagged = np.isin(pooled["wv"]["level"], ov["disagreeing_scales"])
    assert flagged[:3].all() and white[flagged].all()
    rows = {s["scale"]: s for s in r["agreement"]["scales"]}
    assert rows[1]["record_a_ratio"] == pytest.approx(1.5, rel=0.1)  # 2 WN against the pooled 4/3 WN
    fits = pd.DataFrame(r["fits"]).set_index(["record", "parameter"])
    assert fits.loc[("a", "sigma2"), "lo"] <= 2 * WN <= fits.loc[("a", "sigma2"), "hi"]
    assert fits.loc[("b", "sigma2"), "lo"] <= WN <= fits.loc[("b", "sigma2"), "hi"]


def test_characterize_several_inputs(tmp_path, capsys):
    rng = np.random.default_rng(5)
    paths = []
    for k, fs in enumerate((FS, FS, FS / 2)):
        p = tmp_path / f"r{k}.csv"
        pd.DataFrame({"t": np.arange(6000) / fs, "gz": sim(6000, rng)}).to_csv(p, index=False)
        paths.append(str(p))
    args = ["characterize", "--gyro-column", "gz", "--time-column", "t", "--quiet", "--gmwm-replicas", "0",
            "--bootstrap-replicas", "0", "--noise-model", "WN+RW"]
    assert main([*args, "--input", paths[0], "--input", paths[2], "--output-dir", str(tmp_path / "x")]) == 1
    assert f"{paths[0]}, {paths[2]}: records of one sensor at different rates (100 and 50 Hz)" in \
        capsys.readouterr().err
    assert not (tmp_path / "x").exists()
    out = tmp_path / "out"
    assert main([*args, "--input", paths[0], "--input", paths[1], "--output-dir", str(out)]) == 0
    rec = pd.read_csv(out / "gmwm_records.csv")
    assert set(rec.record) == {"pooled", *paths[:2]}
    agree = pd.read_csv(out / "records_agreement.csv")
    assert agree.scale.iloc[-1] == "overall" and 0 <= agree.p_value.iloc[-1] <= 1
    bias = pd.read_csv(out / "bias_repeatability.csv")
    assert bias.record.tolist() == [*paths[:2], R.ALL] and (bias.unit == "deg/h").all()
    assert "axis z: turn-on bias repeatability" in capsys.readouterr().out
    # a fixed model has no selection's replicas: the records' own intervals get their own
    with_reps = [a if a != "0" or args[i - 1] != "--gmwm-replicas" else "4" for i, a in enumerate(args)]
    assert main([*with_reps, "--input", paths[0], "--input", paths[1], "--output-dir", str(out)]) == 0
    rec = pd.read_csv(out / "gmwm_records.csv")
    assert np.isfinite(rec[rec.record != "pooled"][["lo", "hi"]].to_numpy()).all()
    assert main([*args, "--input", paths[0], "--input", paths[0], "--output-dir", str(tmp_path / "y")]) == 1
    assert f"{paths[0]}, {paths[0]}: a record is listed twice in --input" in capsys.readouterr().err


def test_the_records_verdict_is_adjusted_over_the_sensor_axes():
    """An axis whose records disagree at 0.008 alone agrees beside a second axis tested (Holm
    over the two: 0.016 > 0.01), and no warning names it; at 0.001 (0.002 adjusted) both the
    summary and a warning name it. Holm's adjustment is statsmodels'."""
    from statsmodels.stats.multitest import multipletests

    p = [0.01, 0.04, 0.03, 0.2, 0.001, 0.03]
    np.testing.assert_allclose(records.holm(p), multipletests(p, method="holm")[1], rtol=1e-15)

    def table(p_x):
        rows = []
        for axis, pv in (("x", p_x), ("y", 0.5)):
            common = {"sensor": "gyro", "axis": axis, "p_value": pv, "p_adjusted": pv}
            rows += [{**common, "scale": 1, "tau_s": 0.02}, {**common, "scale": "overall"}]
        return pd.DataFrame(rows)

    assert "; they agree (on all 2 sensor axes, the smallest overall p 0.016, Holm-Bonferroni over the " \
           "scales and the 2 sensor axes" in C.records_summary(table(0.008), 3)
    assert C.records_notes(table(0.008)) == []
    assert "they disagree on gyro x (p = 0.002)" in C.records_summary(table(0.001), 3)
    # an axis with no scale to test is named, and not counted among those adjusted over
    assert C.records_summary(table(np.nan), 3).endswith(
        "they agree (overall p = 0.5, Holm-Bonferroni over the scales, level 0.01); gyro x: no scale to test")
    only_x = table(np.nan)[lambda t: t.axis == "x"]
    assert C.records_summary(only_x, 3).endswith("no sensor axis had a scale to test")
    (note,) = C.records_notes(table(0.001))
    assert note.startswith("axis x: the records disagree (p = 0.002, Holm-Bonferroni over 1 scales and 2 "
                           "sensor axes) at tau 0.02 s"), note


def test_bias_repeatability_is_dersimonian_laird_against_statsmodels_with_q_profile_bounds():
    """Cochran's Q and the DerSimonian-Laird between-record variance as statsmodels' meta-analysis
    gives them; the interval's bounds are where Q(tau^2) meets the chi-square quantiles."""
    from statsmodels.stats.meta_analysis import combine_effects

    from gyroakf.common import chisquare

    rng = np.random.default_rng(3)
    v = np.array([1.0, 4.0, 0.25, 1.0, 2.25])
    m = rng.normal(0.0, 2.0, 5) + rng.normal(0.0, 1.0, 5) * np.sqrt(v)
    r = records.bias_repeatability(m, v)
    ref = combine_effects(m, v, method_re="dl")
    assert r["statistic"] == pytest.approx(ref.q, rel=1e-12) and r["dof"] == 4
    assert r["repeatability"] ** 2 == pytest.approx(ref.tau2, rel=1e-12)
    assert r["mean"] == pytest.approx(np.sum(m / v) / np.sum(1 / v))

    def q(tau2):
        w = 1 / (v + tau2)
        return np.sum(w * (m - np.sum(w * m) / np.sum(w)) ** 2)

    assert 0 < r["lo"] < r["repeatability"] < r["hi"]
    assert q(r["lo"] ** 2) == pytest.approx(chisquare.quantile(0.975, 4), rel=1e-9)
    assert q(r["hi"] ** 2) == pytest.approx(chisquare.quantile(0.025, 4), rel=1e-9)
    with pytest.raises(ValueError, match="two or more finite means"):
        records.bias_repeatability([1.0], [1.0])
    with pytest.raises(ValueError, match="positive in-run variance"):
        records.bias_repeatability([1.0, 2.0], [1.0, 0.0])


def test_mean_variance_is_what_the_simulator_gives_a_records_mean():
    """The variance of a record's mean under WN+QN+GM+RW+DR as 6000 records simulated by
    gmwm.simulate (each process started as it starts them) give it, within 3 sampling SEs;
    the drift's ramp adds none; a long GM holds nearly its whole variance through a record."""
    model = gmwm.parse_model("WN+QN+GM+RW+DR")
    x = np.log([WN, 1e-3, 2e-3, 0.995 / 0.005, RW, 1e-12])  # GM: phi 0.995, tau 2 s at 100 Hz
    rng = np.random.default_rng(1)
    means = np.array([gmwm.simulate(model, x, 2000, FS, rng).mean() for _ in range(6000)])
    v = records.mean_variance(gmwm.natural(model, x, FS), 2000, FS)
    assert means.var(ddof=1) / v == pytest.approx(1.0, abs=3 * np.sqrt(2 / 6000))
    no_drift = records.mean_variance(gmwm.natural(model[:-1], x[:-1], FS), 2000, FS)
    assert v == pytest.approx(no_drift, rel=1e-15)
    long_gm = records.mean_variance([("GM1", "sigma2", 1.0), ("GM1", "tau_s", 1e6)], 2000, FS)
    assert 0.999 < long_gm < 1.0  # a level held through the record: in-run noise, not a turn-on bias
    with pytest.raises(ValueError, match="no mean variance for process 'FN'"):
        records.mean_variance([("FN", "b", 1.0)], 10, FS)


def test_record_means_of_one_process_are_told_from_turn_on_offsets():
    """Four WN+RW nights of unequal lengths (2000 to 12000 samples), the RW restarted each
    night, over 300 sets: with the true model, Cochran's test rejects at about its level;
    with turn-on offsets of SD 0.015 deg/s (54 deg/h, about the nights' in-run SDs) added,
    the Q-profile interval covers that SD at about its level. Two records, and means closer
    than the in-run noise gives, have no interval."""
    rng = np.random.default_rng(12)
    g = {"fit": {"model": MODEL, "x": X}}
    names, sizes = ["a", "b", "c", "d"], [2000, 5000, 8000, 12000]
    rejected, covered, sets = 0, 0, 300
    for _ in range(sets):
        ys = [sim(n, rng) for n in sizes]
        rejected += R.bias_rows(ys, g, FS, names, "gyro")[-1]["p_value"] < 0.05
        shifted = R.bias_rows([y + rng.normal(0.0, 0.015) for y in ys], g, FS, names, "gyro")[-1]
        covered += shifted["lo"] <= 54.0 <= shifted["hi"]
    assert 0.02 < rejected / sets < 0.09, rejected
    assert 0.9 < covered / sets < 0.99, covered
    rows = R.bias_rows(ys, g, FS, names, "gyro")
    assert [r["record"] for r in rows] == [*names, R.ALL] and {r["unit"] for r in rows} == {"deg/h"}
    # the in-run SD of a 20 s night's mean: white noise's sigma^2 / n and the RW's about gamma^2 n / 3
    assert rows[0]["in_run_sd"] == pytest.approx(np.sqrt(WN / 2000 + RW * 2001 * 4001 / 12000) * 3600)
    close = R.bias_rows([np.full(2000, 1.0), np.full(3000, 1.0 + 1e-9)], g, FS, ["a", "b"], "accel")
    assert close[-1]["dof"] == 1 and np.isnan(close[-1]["hi"]) and close[-1]["unit"] == "m/s^2"
    assert close[0]["mean"] == pytest.approx(1.0)  # an accelerometer's mean in its own unit
    table = pd.DataFrame([{"sensor": "accel", "axis": "z", **r} for r in close])
    (note,) = R.bias_notes(table)
    assert note.startswith("accelerometer axis z: turn-on bias repeatability 0 m/s^2, no interval: the "
                           "means lie closer together than the in-run noise predicts, over 2 records; no "
                           "spread beyond the in-run noise is detected at 0.01"), note
    # the gyro records the dynamic Allan deviation found non-stationary are named beside
    gyro = pd.DataFrame([{"sensor": "gyro", "axis": "z", **r} for r in rows])
    st = pd.DataFrame({"axis": ["z"] * 4, "record": names, "change_s": [np.nan, 81.2, np.nan, np.nan],
                       "verdict": ["stationary", "non-stationary", "stationary", "stationary"]})
    assert R.bias_notes(gyro, stationarity=st)[0].endswith(
        "; not stationary, so their means hold the change: b (changes at 81.2 s)")
    assert "not stationary" not in R.bias_notes(gyro, stationarity=st.assign(verdict="stationary"))[0]
    assert "drift" not in R.bias_notes(gyro)[0] and np.isnan(rows[0]["drift_in_mean"])
    # a drift omega (deg/s per sample) is one ramp in every record: no variance, omega (n - 1) / 2 of a mean
    with_dr = {"fit": {"model": (*MODEL, "DR"), "x": np.r_[X, np.log(1e-8 ** 2)]}}
    dr = R.bias_rows(ys, with_dr, FS, names, "gyro")
    assert [r["in_run_sd"] for r in dr[:-1]] == pytest.approx([r["in_run_sd"] for r in rows[:-1]], rel=1e-12)
    assert dr[3]["drift_in_mean"] == pytest.approx(1e-8 * 11999 / 2 * 3600)
    table = pd.DataFrame([{"sensor": "gyro", "axis": "z", **r} for r in dr])
    assert R.bias_notes(table)[0].endswith(f"the model's drift, taken as one ramp in every record, is up to "
                                           f"{1e-8 * 11999 / 2 * 3600:.3g} deg/h of a mean")


# ---------------------------------------------------------------- the pipeline's IMU stage
def nights(tmp_path, name, ys, hold=(), accel=None):
    """A manifest of static long logs (nights of one sensor), one CSV each; the logs in
    ``hold`` held 3 samples (a sensor at a third of the logging rate); with ``accel`` (one
    series per log, m/s^2) an accelerometer column read too."""
    data = tmp_path / name
    data.mkdir()
    for k, y in enumerate(ys):
        y = np.repeat(y[: y.size // 3], 3) if k in hold else y
        table = pd.DataFrame({"t_s": np.arange(y.size) / FS, "rate_dps": y})
        if accel is not None:
            table["acc_ms2"] = accel[k]
        table.to_csv(data / f"night{k}.csv", index=False)
    reader = {"gyro_column": "rate_dps", "time_column": "t_s"}
    reader |= {"accel": True, "accel_column": ["acc_ms2"], "accel_unit": "ms2"} if accel is not None else {}
    return {"name": name, "sensor": "simulated static gyro", "sample_rate_hz": FS, "gyro_unit": "dps",
            "data_dir": str(data), "reader": reader,
            "long_logs": [{"rate_dps": 0, "file": f"night{k}.csv"} for k in range(len(ys))]}


def test_imu_stage_pools_the_static_logs_of_a_manifest_and_flags_a_noisier_one(tmp_path):
    """Three nights of one WN+RW gyro: one model, the records agree (p > 0.05), each night's
    stationarity its own; the same with the second night's white noise doubled: flagged at the
    short scales; a held night beside unheld ones (modelled at a third of the rate): one line
    naming the manifest and the logs."""
    from test_workflow import smk, workdir

    rng = np.random.default_rng(40)
    same = [sim(30_000, rng) for _ in range(3)]
    # and turn-on offsets of 0.2 deg/s between its nights, which neither WV nor ADEV sees
    doubled = [same[0] + 0.2, sim(30_000, rng, wn=2 * WN), same[2] - 0.2]
    acc = [9.81 + 0.1 * sim(30_000, rng) for _ in range(3)]  # one accelerometer process, m/s^2
    manifests = {"same": nights(tmp_path, "same", same),
                 "doubled": nights(tmp_path, "doubled", doubled, accel=acc),
                 "held": nights(tmp_path, "held", same[:2], hold=(1,))}
    cfg = {"datasets": [f"{m}.yaml" for m in manifests], "allan": {"bootstrap_replicas": 2},
           "gmwm": {"bootstrap_replicas": 20, "model": "WN+RW"}}
    d = workdir(tmp_path / "wf", manifests, cfg)
    p = smk(d, "--keep-going", *(f"results/{m}/tables/imu_records_agreement.csv" for m in manifests),
            check=False)
    r = d / "results"
    for ds, agree in (("same", True), ("doubled", False)):
        terms = pd.read_csv(r / ds / "tables/gmwm_terms.csv")
        assert list(terms.parameter) == ["sigma2", "gamma2"]  # one model of the three
        fits = pd.read_csv(r / ds / "tables/imu_gmwm_records.csv")
        assert list(fits.record.unique()) == ["pooled", "night0.csv", "night1.csv", "night2.csv"]
        assert set(fits.sensor) == ({"gyro"} if agree else {"gyro", "accel"})
        table = pd.read_csv(r / ds / "tables/imu_records_agreement.csv")
        overall, *acc_overall = table[table.scale == "overall"].itertuples()
        assert overall.records == 3 and overall.sensor == "gyro"
        if agree:
            assert overall.p_value > 0.05, table
            own = fits[fits.parameter == "sigma2"].set_index("record")
            assert ((own.lo <= WN) & (WN <= own.hi)).all(), own
        else:
            assert overall.p_value < 1e-6, table
            scales = table[table.scale != "overall"]
            assert scales.p_adjusted.iloc[0] < 0.01  # the shortest scale, where white noise dominates
            assert scales["record_night1.csv_ratio"].iloc[0] == pytest.approx(1.5, rel=0.1)  # 2 WN / (4/3 WN)
            # the accelerometer's nights are one process: they agree, beside the gyro's that do not
            assert [(a.sensor, a.axis) for a in acc_overall] == [("accel", "z")]
            assert acc_overall[0].p_value > 0.05
        st = pd.read_csv(r / ds / "tables/imu_stationarity.csv")  # each night its own time line
        assert st.record.tolist() == ["night0.csv", "night1.csv", "night2.csv"] and set(st.axis) == {"z"}
        assert (st.verdict == "stationary").all() and (st.stationary_to_s > 290).all()
        bias = pd.read_csv(r / ds / "tables/imu_bias_repeatability.csv")
        gyro = bias[bias.sensor == "gyro"]
        assert gyro.record.tolist() == ["night0.csv", "night1.csv", "night2.csv", R.ALL]
        if agree:  # the RW's in-run wander explains the nights' means
            assert gyro.p_value.iloc[-1] > 0.05 and gyro.lo.iloc[-1] == 0, gyro
        else:
            assert gyro.p_value.iloc[-1] < 1e-6 and gyro.lo.iloc[-1] > 0, gyro
            assert gyro["mean"].iloc[0] - gyro["mean"].iloc[2] == pytest.approx(0.4 * 3600, rel=0.3)
        log = (d / f"logs/{ds}/imu_noise.log").read_text()
        assert ("3 records of one sensor pooled into one model; they agree" in log) == agree, log
        assert "axis z: turn-on bias repeatability" in log
        assert f"(results/{ds}/tables/imu_bias_repeatability.csv)" in log  # the file a user opens
        assert (f"(results/{ds}/tables/imu_records_agreement.csv)" in log) != agree
        assert ("they disagree on gyro z (p = " in log) != agree  # the gyro named, not the accelerometer
    assert p.returncode != 0 and not (r / "held/tables/imu_records_agreement.csv").exists()
    data = tmp_path / "held"
    assert (f"held.yaml: the IMU stage's records: logs modelled at different rates cannot be combined: "
            f"{data / 'night0.csv'} 100 Hz, {data / 'night1.csv'} 33.3333 Hz") in p.stdout + p.stderr


def test_characterize_several_inputs_tests_the_accelerometer_records_too(tmp_path, capsys):
    """Two records, one gyro axis and one accelerometer axis (white noise on gravity): the gyros
    are one process, the second accelerometer has twice the first's noise variance: the
    agreement table has both sensors, the gyro's agreeing, the accelerometer's flagged."""
    rng = np.random.default_rng(8)
    paths = []
    for k, acc_sd in enumerate((2e-3, 2e-3 * np.sqrt(2))):
        p = tmp_path / f"r{k}.csv"
        pd.DataFrame({"gz": sim(20_000, rng), "az": 9.81 + acc_sd * rng.standard_normal(20_000)}).to_csv(
            p, index=False)
        paths.append(str(p))
    out = tmp_path / "out"
    assert main(["characterize", "--gyro-column", "gz", "--accel-column", "az", "--fs", "100", "--quiet",
                 "--gmwm-replicas", "0", "--bootstrap-replicas", "0", "--noise-model", "WN",
                 "--input", paths[0], "--input", paths[1], "--output-dir", str(out)]) == 0
    io = capsys.readouterr()
    agree = pd.read_csv(out / "records_agreement.csv")
    overall = agree[agree.scale == "overall"].set_index("sensor")
    assert set(agree.sensor) == {"gyro", "accel"} and list(overall.axis) == ["z", "z"]
    assert overall.loc["gyro", "p_value"] > 0.05 and overall.loc["accel", "p_value"] < 1e-6
    assert "2 records of one sensor pooled into one model; they disagree on accelerometer z" in io.out
    assert "accelerometer axis z: the records disagree" in io.err and "warning" in io.err
    fits = pd.read_csv(out / "gmwm_records.csv").set_index(["sensor", "record"])
    wn = fits.loc[("accel", paths[1]), "value"] / fits.loc[("accel", paths[0]), "value"]
    assert wn == pytest.approx(2.0, rel=0.1) and fits.loc[("accel", "pooled"), "unit"] == "(m/s^2)^2"


def test_records_summary_and_report_say_how_many_were_pooled_and_whether_they_agree():
    from gyroakf.report import sections

    table = pd.DataFrame({"sensor": ["gyro", "gyro", "accel"], "axis": ["z", "z", "x"],
                          "scale": [1, "overall", "overall"], "p_value": [0.3, 0.6, 1e-4]})
    assert C.records_summary(table, 3) == (
        "3 records of one sensor pooled into one model; they disagree on accelerometer x (p = 0.0002) "
        "(Holm-Bonferroni over the scales and the 2 sensor axes, level 0.01): the pooled model averages "
        "different noise there")
    assert C.records_summary(table[table.sensor == "gyro"], 2) == (
        "2 records of one sensor pooled into one model; they agree (overall p = 0.6, Holm-Bonferroni over "
        "the scales, level 0.01)")
    assert C.records_summary(table.iloc[:0], 1) == "one record: no pooling, no agreement test"
    log = {"id": "long_0", "kind": "long", "rate_dps": 0.0, "records": ["long_0", "long_1"]}
    text = sections.noise_model_section([], [], [], {}, log)[3]
    assert text.startswith("The IMU stage's logs (the 2 long logs at 0 deg/s, `long_0`, `long_1`, pooled")


def test_a_constant_record_among_several_is_named_by_its_place():
    from gyroakf.experiments import characterize

    live = 0.1 * np.random.default_rng(3).standard_normal(5000)
    with pytest.raises(ValueError, match=r"^record 2 of 2: axis z is constant \(0\.5 deg/s in all 5000"):
        characterize.characterize({"z": [live, np.full(5000, 0.5)]}, 100.0, {"bootstrap_replicas": 0})
    with pytest.raises(ValueError, match=r"^record 1 of 2: accelerometer axis constant"):
        characterize.accel_noise([np.full(5000, 9.8), 9.8 + live], 100.0, {"bootstrap_replicas": 0})
