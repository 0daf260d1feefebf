"""The whole IMU: accelerometer units from gravity, its terms in its units, the four Kalibr keys,
the inflated pair that bounds the ADEV, and a known-answer six-axis IMU (issue 43)."""
import numpy as np
import pandas as pd
import pytest
import yaml

from gyroakf.cli.main import main
from gyroakf.common.errors import DataError
from gyroakf.common.units import STANDARD_GRAVITY_MS2
from gyroakf.experiments import characterize
from gyroakf.io import checks
from gyroakf.noise import allan, kalibr

# allan_variance_ros's simulator (its README): density and random walk of each sensor
AVR = {"gyro": (1.89e-4, 2.56e-6), "accel": (2.50e-3, 6.97e-5)}


def white_plus_walk(n, fs, density, walk, rng):
    """Kalibr's model: white noise of density sigma (sd sigma sqrt(fs)) plus a bias random walk
    of sigma_b (steps sigma_b / sqrt(fs))."""
    return (density * np.sqrt(fs) * rng.standard_normal(n)
            + np.cumsum(rng.standard_normal(n)) * walk / np.sqrt(fs))


@pytest.mark.parametrize("means,declared,want", [
    ({"x": 0.1, "y": -0.2, "z": 9.79}, "auto", "ms2"),
    ({"x": 0.01, "y": 0.7, "z": -0.71}, "auto", "g"),
    ({"x": 0.01, "y": 0.02, "z": 0.0}, "auto", "ms2"),   # gravity removed: nothing to decide
    ({"x": 0.01, "y": 0.02, "z": 0.0}, "g", "g"),
    ({"z": 1.0}, "ms2", "ms2"),                        # one axis: only a lower bound of g
])
def test_accel_unit_from_the_static_magnitude(means, declared, want):
    assert checks.accel_unit("f.csv", means, declared, {a: f"a{a}" for a in means}) == want


def test_a_declared_accel_unit_the_data_contradict_names_file_and_column():
    with pytest.raises(DataError, match=r"f\.csv: accelerometer column\(s\) ax, ay, az declared m/s\^2"):
        checks.accel_unit("f.csv", {"x": 0.0, "y": 0.0, "z": 1.0}, "ms2", {a: f"a{a}" for a in "xyz"})


def test_accel_terms_in_accel_units_and_gravity_changes_nothing():
    fs, sd = 100.0, 0.02  # m/s^2 per sample: density sd / sqrt(fs) = 2e-3 m/s^2/sqrt(Hz)
    y = sd * np.random.default_rng(4).standard_normal(60_000)
    r = characterize.accel_noise(y, fs, {"bootstrap_replicas": 0})
    g = characterize.accel_noise(y + STANDARD_GRAVITY_MS2, fs, {"bootstrap_replicas": 0})
    np.testing.assert_allclose(g["adev_ms2"], r["adev_ms2"], rtol=1e-9)
    n = r["ieee952"]["N"]
    assert n["unit"] == "m/s/sqrt(h)" and n["alt_unit"] == "m/s^2/sqrt(Hz)"
    assert n["alt_value"] == pytest.approx(sd / np.sqrt(fs), rel=0.03)
    assert n["value"] == pytest.approx(60 * n["alt_value"])
    assert r["ieee952"]["B"]["alt_unit"] == "micro-g"
    b = r["ieee952"]["B"]
    assert b["alt_value"] == pytest.approx(b["value"] / STANDARD_GRAVITY_MS2 * 1e6)
    assert kalibr.to_kalibr(n["value"], "N", "accel") == pytest.approx(n["alt_value"])


def test_bounding_model_is_one_on_the_kalibr_model_and_bounds_a_bump():
    tau = np.geomspace(0.01, 100, 40)
    n, k = 2e-3, 5e-5
    model = np.sqrt(n**2 / tau + k**2 * tau / 3)
    assert kalibr.bounding_model(tau, model, n, k) == pytest.approx((1.0, 1.0), abs=1e-3)
    bump = np.sqrt(model**2 + (1e-3 * np.exp(-np.log(tau / 3.0) ** 2)) ** 2)  # a bias-instability hump
    fn, fk = kalibr.bounding_model(tau, bump, n, k)
    assert fn >= 1 and fk >= 1 and (fn > 1.01 or fk > 1.01)
    assert np.all((fn * n) ** 2 / tau + (fk * k) ** 2 * tau / 3 >= bump**2 * (1 - 1e-6))


def _gm_logit(tau_s, fs):
    return -np.log(np.expm1(1.0 / (fs * tau_s)))  # logit phi, phi = exp(-1 / (fs tau))


def test_gmwm_bound_is_one_on_white_plus_walk_and_the_long_run_white_of_a_fast_gm():
    fs, sigma2, gamma2 = 100.0, 1e-4, 1e-12
    n, k = np.sqrt(sigma2 / fs), np.sqrt(gamma2 * fs)  # N^2 = sigma2 / fs, K^2 = gamma2 fs
    wn_rw = {"fit": {"model": ("WN", "RW"), "x": np.log([sigma2, gamma2])}, "fs_hz": fs}
    factors = kalibr.gmwm_bound(wn_rw, np.geomspace(0.01, 100.0, 40), n, k)
    assert factors == pytest.approx((1.0, 1.0), abs=1e-6)
    # a GM of 2 samples is white noise of variance sigma2 (1 + phi) / (1 - phi) at taus of 5000
    # samples and more: the density grows by sqrt of the total white over the WN's. (Its ADEV
    # approaches that white from below, short by a share of order tau_gm / tau, which the
    # bound's least mean excess meets partly with the random walk: its factor just above 1.)
    phi = np.exp(-1.0 / 2.0)
    fast = {"fit": {"model": ("WN", "GM", "RW"),
                    "x": np.array([np.log(sigma2), np.log(sigma2), _gm_logit(0.02, fs), np.log(gamma2)])},
            "fs_hz": fs}
    fn, fk = kalibr.gmwm_bound(fast, np.geomspace(50.0, 100.0, 30), n, k)
    assert fn == pytest.approx(np.sqrt(1 + (1 + phi) / (1 - phi)), rel=1e-3)
    assert fk == pytest.approx(1, abs=0.01)


def test_gmwm_bound_of_a_gm_inside_the_band_bounds_the_fitted_adev_tightly():
    from gyroakf.noise import gmwm

    fs, tau = 200.0, np.geomspace(0.005, 100.0, 60)
    model, x = ("WN", "GM", "RW"), np.array([np.log(1e-4), np.log(4e-6), _gm_logit(3.0, fs), np.log(1e-13)])
    n, k = np.sqrt(1e-4 / fs), np.sqrt(1e-13 * fs)
    fn, fk = kalibr.gmwm_bound({"fit": {"model": model, "x": x}, "fs_hz": fs}, tau, n, k)
    fitted = gmwm.model_adev(model, x, tau, fs) ** 2
    kalibr_avar = (fn * n) ** 2 / tau + (fk * k) ** 2 * tau / 3
    assert fn > 1.05 and fk > 1.05  # the GM's hump needs both
    assert np.all(kalibr_avar >= fitted * (1 - 1e-6))
    assert np.min(kalibr_avar / fitted) == pytest.approx(1.0, abs=1e-6)  # the least such pair touches it


def euroc(path, n, fs, rng, accel_g=(0.0, 0.0, STANDARD_GRAVITY_MS2)):
    t = 1_403_636_579_758_555_392 + np.arange(n, dtype=np.int64) * int(1e9 / fs)
    cols = {"#timestamp [ns]": t}
    cols |= {f"w_RS_S_{a} [rad s^-1]": white_plus_walk(n, fs, *AVR["gyro"], rng) for a in "xyz"}
    cols |= {f"a_RS_S_{a} [m s^-2]": g + white_plus_walk(n, fs, *AVR["accel"], rng)
             for a, g in zip("xyz", accel_g)}
    pd.DataFrame(cols).to_csv(path, index=False, float_format="%.9g")


def test_characterize_euroc_writes_all_four_kalibr_keys_and_the_inflated_set(tmp_path, capsys):
    p = tmp_path / "data.csv"
    euroc(p, 12_000, 200.0, np.random.default_rng(5))
    out = tmp_path / "out"
    assert main(["characterize", "--input", str(p), "--format", "euroc", "--output-dir", str(out),
                 "--bootstrap-replicas", "20", "--gmwm-replicas", "0",
                 "--noise-model", "WN+RW", "--quiet"]) == 0
    doc = yaml.safe_load((out / "imu.yaml").read_text())
    assert set(doc) == {"gyroscope_noise_density", "gyroscope_random_walk", "update_rate",
                        "accelerometer_noise_density", "accelerometer_random_walk"}
    assert doc["update_rate"] == 200.0
    assert doc["accelerometer_noise_density"] == pytest.approx(AVR["accel"][0], rel=0.1)
    iv = pd.read_csv(out / "imu_intervals.csv")
    bound = iv[iv.method == "bound"]
    assert len(bound) == 12 and (bound.factor >= 1).all() and (bound.band_lo_s == 1 / 200).all()
    assert "# Option: inflated" in (out / "imu.yaml").read_text()
    gm_bound = iv[iv.method == "bound gmwm WN+RW"]
    assert len(gm_bound) == 12 and (gm_bound.factor >= 1).all() and (gm_bound.band_hi_s == 100).all()
    assert "# Option: inflated from the GMWM model" in (out / "imu.yaml").read_text()
    assert not iv[iv.method.str.startswith("bound")].written.any()
    assert set(pd.read_csv(out / "accel_noise_terms.csv").axis) == set("xyz")
    # a narrower band: still a bound, never below the reading
    assert main(["characterize", "--input", str(p), "--format", "euroc", "--output-dir", str(out),
                 "--bootstrap-replicas", "0", "--gmwm-replicas", "0",
                 "--noise-model", "WN", "--quiet", "--sensors", "gyro",
                 "--kalibr-band-s", "0.1:10"]) == 0
    iv = pd.read_csv(out / "imu_intervals.csv")
    assert set(iv.sensor) == {"gyro"} and (iv[iv.method == "bound"].band_hi_s == 10).all()


def test_characterize_csv_accel_in_g_is_found_and_a_wrong_declaration_refused(tmp_path, capsys):
    rng = np.random.default_rng(6)
    n, fs = 20_000, 100.0
    df = pd.DataFrame({"gz": 0.01 * rng.standard_normal(n)} | {
        f"a{a}": g + 2e-4 * rng.standard_normal(n) for a, g in zip("xyz", (0.0, 0.6, 0.8))})
    p = tmp_path / "log.csv"
    df.to_csv(p, index=False)
    args = ["characterize", "--input", str(p), "--gyro-column", "gz", "--accel-column", "ax,ay,az",
            "--fs", "100", "--bootstrap-replicas", "0", "--gmwm-replicas", "0", "--noise-model", "WN",
            "--quiet"]
    assert main(args + ["--output-dir", str(tmp_path / "o")]) == 0
    terms = pd.read_csv(tmp_path / "o" / "accel_noise_terms.csv")
    terms = terms.query("term == 'N' and method == 'ieee952'")
    want = 2e-4 * STANDARD_GRAVITY_MS2 / np.sqrt(fs) * 60  # the g column read as m/s^2
    assert terms.value.to_numpy() == pytest.approx(want, rel=0.1)
    capsys.readouterr()
    assert main(args + ["--output-dir", str(tmp_path / "o2"), "--accel-unit", "ms2"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and str(p) in err and "ax, ay, az" in err


def six_axis_known_answer(n, fs, seed):
    """Kalibr's four values (the written, largest axis) of a simulated six-axis IMU with
    allan_variance_ros's parameters, with their intervals: {key: (value, lo, hi, truth)}."""
    rng = np.random.default_rng(seed)
    cfg = {"bootstrap_replicas": 200}
    gyro = {a: characterize.series_noise(np.rad2deg(white_plus_walk(n, fs, *AVR["gyro"], rng)), fs, cfg)
            for a in "xyz"}
    acc = {a: characterize.accel_noise(white_plus_walk(n, fs, *AVR["accel"], rng), fs, cfg) for a in "xyz"}
    table = pd.concat([kalibr.kalibr_table(gyro), kalibr.kalibr_table(acc, sensor="accel")])
    truth = dict(zip(["gyroscope_noise_density", "gyroscope_random_walk",
                      "accelerometer_noise_density", "accelerometer_random_walk"],
                     [*AVR["gyro"], *AVR["accel"]]))
    return {r.key: (r.value, r.lo, r.hi, truth[r.key]) for r in table[table.written].itertuples()}


def test_six_axis_imu_known_answer_short_record():
    # 1000 s at 100 Hz (1/11 of the record): the densities as tight, the random walks looser
    # (K is read past the ADEV minimum at ~130 s: a tenth of the record holds few of its taus)
    for key, (v, lo, hi, truth) in six_axis_known_answer(100_000, 100.0, 7).items():
        assert lo <= truth <= hi, (key, v, lo, hi, truth)
        assert v == pytest.approx(truth, rel=0.03 if "density" in key else 1.0), key


@pytest.mark.slow
def test_six_axis_imu_known_answer_allan_variance_ros_size():
    # allan_variance_ros's simulated bag: 400 Hz, 11,000 s
    for key, (v, lo, hi, truth) in six_axis_known_answer(4_400_000, 400.0, 8).items():
        assert lo <= truth <= hi, (key, v, lo, hi, truth)
        assert v == pytest.approx(truth, rel=0.03 if "density" in key else 0.2), key


def test_allan_taus_reach_the_kalibr_band():
    taus = allan.log_taus(100_000, 100.0, 15, 0.1)
    t, _ = kalibr.band_taus({"tau_s": taus, "adev_ms2": taus}, (0.01, 100.0), "accel")
    assert t[0] == pytest.approx(0.01) and t[-1] <= 100.0


def test_a_kalibr_band_without_taus_is_named(tmp_path, capsys):
    """A --kalibr-band-s that holds no Allan tau stops with one line naming the option."""
    from gyroakf.cli.main import main

    rng = np.random.default_rng(0)
    p = tmp_path / "g.csv"
    np.savetxt(p, np.c_[np.arange(20000) / 100.0, rng.normal(0.0, 0.1, 20000)], delimiter=",",
               header="t,gz", comments="")
    rc = main(["characterize", "--input", str(p), "--gyro-column", "gz", "--time-column", "t",
               "--output-dir", str(tmp_path / "out"), "--quiet", "--bootstrap-replicas", "0",
               "--gmwm-replicas", "0", "--kalibr-band-s", "5000:9000"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc != 0 and "--kalibr-band-s 5000:9000: no Allan tau of axis z in the band" in err[-1]
