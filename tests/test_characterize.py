"""Kalibr unit conversions, imu.yaml, and the characterize command on three-axis logs."""
import numpy as np
import pandas as pd
import pytest
import yaml
from test_io import write_imu_bag

from gyroakf.cli.main import main
from gyroakf.common.errors import DataError
from gyroakf.experiments import characterize
from gyroakf.noise import kalibr


@pytest.mark.parametrize("n_deg_rth,expected", [
    (60.0, np.pi / 180),                # 1 deg/sqrt(s) = pi/180 rad/sqrt(s)
    (0.26, 0.26 / 60 * np.pi / 180),    # ADIS16488 datasheet ARW: 7.5631e-5
    (2.3, 6.6904e-4),                   # ADIS16405 class, by hand: 2.3 / 60 * 0.0174533
])
def test_noise_density_by_hand(n_deg_rth, expected):
    assert kalibr.noise_density_rps_rthz(n_deg_rth) == pytest.approx(expected, rel=1e-4)


@pytest.mark.parametrize("k_dph_rth,expected", [
    (216000.0, np.pi / 180),  # 3600 * 60 deg/h/sqrt(h) = 1 deg/s/sqrt(s)
    (1.0, 8.0802e-8),         # by hand: 1 / 216000 * 0.0174533
])
def test_random_walk_by_hand(k_dph_rth, expected):
    assert kalibr.random_walk_rps2_rthz(k_dph_rth) == pytest.approx(expected, rel=1e-4)


def test_noise_density_is_the_discrete_std_over_sqrt_fs():
    # Kalibr: sigma_gd = sigma_g * sqrt(fs); white noise of std 0.05 deg/s at 200 Hz.
    fs, sd = 200.0, 0.05
    y = np.random.default_rng(3).standard_normal(60_000) * sd
    r = characterize.series_noise(y, fs, {"bootstrap_replicas": 20})
    method, n = kalibr.pick_term(r, "N")
    assert method == "ieee952"  # white noise: the -1/2 line is seen
    truth = np.deg2rad(sd) / np.sqrt(fs)
    got = [kalibr.noise_density_rps_rthz(n[k]) for k in ("lo", "value", "hi")]
    assert got[0] <= truth <= got[2]
    assert got[1] == pytest.approx(truth, rel=0.03)


def fake_terms(n, k):
    """N read on its slope line; K not seen by the reading, from the fit."""
    nan = {"value": np.nan, "lo": np.nan, "hi": np.nan, "unit": "deg/h/sqrt(h)"}
    return {"ieee952": {"N": {"value": n, "lo": 0.9 * n, "hi": 1.1 * n, "unit": "deg/sqrt(h)"}, "K": nan},
            "fit": {"N": {"value": 2 * n, "lo": n, "hi": 3 * n, "unit": "deg/sqrt(h)"},
                    "K": {"value": k, "lo": 0.5 * k, "hi": 2 * k, "unit": "deg/h/sqrt(h)"}}}


def test_imu_yaml_writes_the_worst_axis_and_no_accelerometer():
    table = kalibr.kalibr_table({"x": fake_terms(0.2, 3.0), "y": fake_terms(0.3, 1.0),
                                 "z": fake_terms(0.1, 2.0)})
    doc = yaml.safe_load(kalibr.imu_yaml(table, 200, "test imu", "/imu0"))
    assert doc["gyroscope_noise_density"] == pytest.approx(kalibr.noise_density_rps_rthz(0.3), rel=1e-6)
    assert doc["gyroscope_random_walk"] == pytest.approx(kalibr.random_walk_rps2_rthz(3.0), rel=1e-6)
    assert doc["update_rate"] == 200.0 and doc["rostopic"] == "/imu0"
    assert not any(k.startswith("accelerometer") for k in doc)
    written = dict(table[table.written][["key", "axis"]].values)
    assert written == {"gyroscope_noise_density": "y", "gyroscope_random_walk": "x"}
    assert list(table[table.axis == "x"].method) == ["ieee952", "fit"]
    assert len(table) == 6


def noisy_axes(n, fs, sd_dps, seed):
    rng = np.random.default_rng(seed)
    return np.column_stack([rng.standard_normal(n) * s for s in sd_dps]) + [0.1, -0.2, 0.3]


SD_DPS = (0.02, 0.05, 0.1)  # a different white noise per axis


def check_recovered(out, fs):
    iv = pd.read_csv(out / "imu_intervals.csv")
    terms = pd.read_csv(out / "noise_terms.csv").query("term == 'N'").set_index(["axis", "method"])
    for axis, sd in zip("xyz", SD_DPS):
        truth = sd / np.sqrt(fs) * 60  # deg/sqrt(h)
        row = iv[(iv.axis == axis) & (iv.key == "gyroscope_noise_density")].iloc[0]
        lo, hi = terms.loc[(axis, row.method), ["lo", "hi"]]
        assert lo <= truth <= hi, (axis, truth, lo, hi)
        assert row.lo <= kalibr.noise_density_rps_rthz(truth) <= row.hi
    doc = yaml.safe_load((out / "imu.yaml").read_text())
    written = iv[iv.written & (iv.key == "gyroscope_noise_density")].iloc[0]
    assert written.axis == "z"  # the noisiest axis
    assert doc["gyroscope_noise_density"] == pytest.approx(
        kalibr.noise_density_rps_rthz(terms.loc[("z", written.method), "value"]), rel=1e-5)
    assert doc["update_rate"] == fs
    assert (out / "allan_deviation.png").stat().st_size > 0
    # GMWM beside it: the white noise's per-sample variance within its interval on every axis
    gm = pd.read_csv(out / "gmwm_terms.csv").query("process == 'WN'").set_index("axis")
    for axis, sd in zip("xyz", SD_DPS):
        assert gm.loc[axis, "lo"] <= sd**2 <= gm.loc[axis, "hi"], (axis, sd**2, gm.loc[axis].to_dict())
    wv = pd.read_csv(out / "wavelet_variance.csv")
    assert list(wv.columns) == ["axis", "scale", "tau_s", "wv_dps2", "lo_dps2", "hi_dps2", "n_coef"]
    assert set(pd.read_csv(out / "gmwm_selection.csv").query("selected").axis) == set("xyz")
    assert "# gyroscope_noise_density:" in (out / "imu.yaml").read_text()  # the GMWM option


def test_characterize_ros2_bag_three_axes(tmp_path, capsys):
    fs = 100.0
    w = np.deg2rad(noisy_axes(12_000, fs, SD_DPS, 1))
    write_imu_bag(tmp_path / "bag", ros1=False, fs=fs, w_rps=w, topic="/imu0")
    out = tmp_path / "out"
    assert main(["characterize", "--input", str(tmp_path / "bag"), "--format", "rosbag",
                 "--topic", "/imu0", "--fs", "100", "--output-dir", str(out), "--noise-model", "WN"]) == 0
    check_recovered(out, fs)
    assert yaml.safe_load((out / "imu.yaml").read_text())["rostopic"] == "/imu0"


def write_euroc(path, w_rps, step_ns=5_000_000, jitter_ns=None):
    t0 = 1403636579758555392
    ns = t0 + np.arange(len(w_rps)) * step_ns + (0 if jitter_ns is None else jitter_ns)
    head = ("#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
            "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]")
    rows = [f"{t},{a:.9f},{b:.9f},{c:.9f},0,0,9.81" for t, (a, b, c) in zip(ns, w_rps)]
    path.write_text(head + "\n" + "\n".join(rows) + "\n")
    return path


def test_characterize_euroc_three_axes_rate_from_the_stamps(tmp_path, capsys):
    fs = 200.0
    w = np.deg2rad(noisy_axes(24_000, fs, SD_DPS, 2))
    out = tmp_path / "out"
    assert main(["characterize", "--input", str(write_euroc(tmp_path / "data.csv", w)), "--format", "euroc",
                 "--output-dir", str(out), "--noise-model", "WN+RW", "--gmwm-replicas", "10"]) == 0  # no --fs
    assert "data.csv: 200 Hz from the time stamps (median step 5 ms; jitter " in capsys.readouterr().out
    check_recovered(out, fs)
    assert "rostopic" not in yaml.safe_load((out / "imu.yaml").read_text())


def test_stamp_rate_is_the_median_step_with_its_jitter():
    from gyroakf.io.readers import stamp_rate

    # 100 Hz, 20 steps 1 ms off and one 30 ms gap: the median step ignores both
    dt = np.r_[np.full(80, 0.010), np.full(10, 0.009), np.full(10, 0.011), 0.030]
    r = stamp_rate(np.r_[0, np.cumsum(dt)], "log.csv")
    assert r["fs_hz"] == pytest.approx(100.0) and r["time_step_s"] == pytest.approx(0.01)
    assert r["max_jitter_s"] == pytest.approx(0.020)
    assert r["jitter_s"] == pytest.approx(np.sqrt((20 * 0.001**2 + 0.02**2) / 101))
    with pytest.raises(DataError, match="log.csv: the time stamps do not advance"):
        stamp_rate(np.zeros(10), "log.csv")


@pytest.mark.slow
def test_characterize_rate_from_jittery_bag_and_column_stamps(tmp_path, capsys):
    fs = 100.0
    w = np.deg2rad(noisy_axes(12_000, fs, SD_DPS, 1))
    jitter = np.random.default_rng(7).integers(-20_000, 20_001, len(w))  # +-20 us
    write_euroc(tmp_path / "data.csv", w, step_ns=10_000_000, jitter_ns=jitter)
    assert main(["characterize", "--input", str(tmp_path / "data.csv"), "--format", "euroc",
                 "--axis", "z", "--output-dir", str(tmp_path / "o1"), "--bootstrap-replicas", "5"]) == 0
    line = capsys.readouterr().out.splitlines()[0]
    assert line.startswith(f"{tmp_path / 'data.csv'}: 100 Hz from the time stamps (median step ")
    step_ms = float(line.split("median step ")[1].split(" ms")[0])
    rms = float(line.split("jitter ")[1].split(" us")[0])
    assert step_ms == pytest.approx(10.0, abs=1e-3)  # the median of the jittered steps
    assert 15 < rms < 18  # a step is the difference of two uniform +-20 us: RMS 16.3 us
    rate = yaml.safe_load((tmp_path / "o1" / "imu.yaml").read_text())["update_rate"]
    assert rate == pytest.approx(1e3 / step_ms, rel=1e-5)
    write_imu_bag(tmp_path / "imu.bag", ros1=True, fs=fs, w_rps=w[:2000], topic="/imu0")
    assert main(["characterize", "--input", str(tmp_path / "imu.bag"), "--format", "rosbag",
                 "--topic", "/imu0", "--output-dir", str(tmp_path / "o2"), "--bootstrap-replicas", "5"]) == 0
    assert "100 Hz from the time stamps" in capsys.readouterr().out
    p = tmp_path / "log.csv"
    p.write_text("t_ms,gz\n" + "\n".join(f"{4 * k},{x:.5f}" for k, x in enumerate(w[:3000, 2])) + "\n")
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--time-column", "t_ms",
                 "--time-tick", "0.001", "--output-dir", str(tmp_path / "o3"),
                 "--bootstrap-replicas", "5"]) == 0
    assert "250 Hz from the time stamps (median step 4 ms" in capsys.readouterr().out


def test_characterize_fs_given_is_checked_and_required_without_stamps(tmp_path, capsys):
    w = np.deg2rad(noisy_axes(3000, 200.0, SD_DPS, 2))
    src = write_euroc(tmp_path / "data.csv", w)
    out = tmp_path / "out"
    assert main(["characterize", "--input", str(src), "--format", "euroc", "--fs", "100",
                 "--output-dir", str(out)]) == 1
    assert f"{src}: time steps are 0.005 s (200 Hz) but the sample rate is 100 Hz" in capsys.readouterr().err
    p = tmp_path / "static.csv"
    p.write_text("gz\n" + "\n".join(f"{x:.5f}" for x in w[:, 2]) + "\n")
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--output-dir", str(out)]) == 1
    assert capsys.readouterr().err.strip() == (
        f"error: {p}: --fs is required (the sample rate; checked against the time stamps)")
    assert not out.exists()


def test_characterize_bad_log_one_line_and_nothing_written(tmp_path, capsys):
    p = tmp_path / "log.csv"
    p.write_text("t,gz\n" + "\n".join(f"{k / 100:.2f},{'x' if k == 50 else 0.1}" for k in range(500)) + "\n")
    out = tmp_path / "out"
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--time-column", "t",
                 "--fs", "100", "--output-dir", str(out)]) == 1
    err = capsys.readouterr().err.strip()
    assert err == f"error: {p}: line 52: non-numeric value 'x' in gyro column (1 bad cell in all)"
    assert not out.exists()
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--axes", "x,y",
                 "--fs", "100", "--output-dir", str(out)]) == 1
    assert f"error: {p}: 1 gyro column(s) for 2 axes (x, y)" in capsys.readouterr().err


def test_characterize_bad_noise_model_one_line(tmp_path, capsys):
    p = tmp_path / "log.csv"
    p.write_text("gz\n" + "\n".join("0.1" for _ in range(500)) + "\n")
    assert main(["characterize", "--input", str(p), "--gyro-column", "gz", "--fs", "100",
                 "--output-dir", str(tmp_path / "out"), "--noise-model", "WN+XX"]) == 1
    err = capsys.readouterr().err.strip()
    assert err == "error: --noise-model: 'XX' in noise model 'WN+XX' is not one of WN, QN, RW, DR, GM"


def test_upper_bound_of_an_unresolved_term_by_hand():
    # K line K sqrt(tau / 3) under hi(tau) at each tau: K <= min hi sqrt(3 / tau), in deg/s/sqrt(s)
    result = {"tau_s": [1.0, 4.0], "hi_dps": [1.0, 1.0]}
    assert kalibr.upper_bound(result, "K") == pytest.approx(np.sqrt(3 / 4) * 3600 * 60)


def test_white_noise_gives_a_random_walk_bound_not_zero():
    y = np.random.default_rng(5).standard_normal(30_000) * 0.05
    r = characterize.series_noise(y, 100.0, {"bootstrap_replicas": 5})
    method, k = kalibr.pick_term(r, "K")
    assert method == "upper_bound" and r["fit"]["K"]["value"] == 0
    assert k["value"] > 0
    # the bound is a bound: a random walk of that size would have shown at the longest tau
    tau, hi = np.asarray(r["tau_s"]), np.asarray(r["hi_dps"])
    assert np.all(k["value"] / (3600 * 60) * np.sqrt(tau / 3) <= hi * (1 + 1e-9))
