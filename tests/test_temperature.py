"""The bias against temperature (noise.temperature, experiments.thermal) and the record plan
(noise.record_plan, experiments.planning): simulated truths, analytic cases, and the
characterize command's files and errors."""
import numpy as np
import pandas as pd
import pytest
from test_io import write_imu_bag

from gyroakf.cli.main import main
from gyroakf.common.units import DPH_PER_DPS
from gyroakf.experiments import characterize, planning
from gyroakf.io.readers import read_log
from gyroakf.noise import allan, record_plan, temperature
from gyroakf.noise.allan_fit import synthesize

FS = 100.0
B1, B2 = 2e-3, 2e-4  # deg/s per degC, per degC^2


def thermal_log(n: int, seed: int, swing: bool = True):
    """A static gyro (N 0.3 deg/sqrt(h), B 5 deg/h flicker) whose bias is B1 T + B2 T^2, T a
    slow 15 degC swing (up and back) or ramp over the record; returns (y, T, noise alone)."""
    rng = np.random.default_rng(seed)
    s = np.arange(n) / (n - 1)
    temp = 20.0 + 15.0 * ((1 - np.cos(2 * np.pi * s)) / 2 if swing else s)
    noise = synthesize(n, FS, {"N": 0.3, "B": 5.0}, rng)
    return noise + B1 * temp + B2 * temp**2, temp, noise


def test_unit_is_read_from_the_values():
    assert temperature.temperature_unit(np.array([295.0, 305.0])) == "K"
    assert temperature.temperature_unit(np.array([22.0, 35.0])) == "degC"
    with pytest.raises(ValueError, match="look like K"):
        temperature.temperature_unit(np.array([295.0, 305.0]), "degC")
    with pytest.raises(ValueError, match="constant"):
        temperature.temperature_unit(np.full(10, 25.0))
    with pytest.raises(ValueError, match="no sensor temperature"):
        temperature.temperature_unit(np.array([1000.0, 1200.0]))
    np.testing.assert_allclose(temperature.to_degc(np.array([300.0]), "K"), [26.85])


def test_the_draws_give_the_least_squares_covariance_of_white_noise():
    """For white noise of variance s^2 the errors' covariance is s^2 (X'X)^-1 exactly."""
    x = np.linspace(-1, 1, 500)
    X = temperature.design(x, 0.0, 2)
    sd = 0.3 * np.sqrt(FS) / 60  # N = 0.3 deg/sqrt(h) at 100 Hz, deg/s
    e = temperature.noise_draws(x.size, FS, {"N": 0.3}, 4000, np.random.default_rng(0))
    cov = np.cov(temperature.coefficient_draws(X, e), rowvar=False)
    np.testing.assert_allclose(np.sqrt(np.diag(cov)), np.sqrt(np.diag(sd**2 * np.linalg.inv(X.T @ X))),
                               rtol=0.05)


def test_coefficients_are_recovered_within_their_intervals():
    y, temp, _ = thermal_log(180_000, 3)
    f = temperature.fit_bias_temperature(y, temp, FS, draws=500)
    assert f["order"] == 2
    truth = [B1 + 2 * B2 * f["t_ref_degc"], B2]  # b1 T + b2 T^2 about T_ref
    for j, c in zip((1, 2), truth):
        assert f["lo"][j] < c < f["hi"][j]
        assert f["lo"][j] > 0  # and resolved: the interval excludes 0
    change = B1 * (35 - 20) + B2 * (35**2 - 20**2)
    assert f["change_lo"] < change < f["change_hi"]


def test_white_least_squares_intervals_would_be_too_narrow():
    """The noise model's intervals are wider than the white-noise ones (which take the
    flicker's slow wander for information) by a large factor."""
    y, temp, _ = thermal_log(180_000, 4)
    f = temperature.fit_bias_temperature(y, temp, FS, max_order=1, draws=300)
    X = temperature.design(temp, f["t_ref_degc"], 1)
    r = y - X @ np.linalg.lstsq(X, y, rcond=None)[0]
    white_sd = np.sqrt(np.var(r) * np.linalg.inv(X.T @ X)[1, 1])
    assert f["sd"][1] > 5 * white_sd


def test_compensation_moves_the_bias_instability_to_the_truth():
    """Truth: the B reading of the same record without the thermal term; raw is inflated by
    the thermal drift, compensated is near the truth."""
    y, temp, noise = thermal_log(180_000, 2, swing=False)
    f = temperature.fit_bias_temperature(y, temp, FS, draws=300)

    def b(x):
        r = characterize.characterize({"z": x}, FS, {"bootstrap_replicas": 0})["z"]
        return r["ieee952"]["B"]["value"]

    truth, raw, comp = b(noise), b(y), b(temperature.compensate(y, temp, f))
    assert raw > 1.3 * truth
    assert abs(comp / truth - 1) < 0.2
    assert abs(comp - truth) < 0.3 * (raw - truth)


def test_plan_edf_and_record_meet_the_target():
    """edf_needed inverts the chi-square half width; the planned record's edf reaches it."""
    h = record_plan.relative_half_width(record_plan.edf_needed(0.05))
    assert h == pytest.approx(0.05, rel=1e-6)
    p = record_plan.plan_term({"N": 0.3, "B": 5.0, "K": 10.0}, "K", FS)
    n = int(round(p["record_s"] * FS))
    m = int(round(p["tau_s"] * FS))
    assert allan.edf_greenhall(-2, m, n + 1) >= p["edf"] > allan.edf_greenhall(-2, m, int(n * 0.99) + 1)
    assert p["share"] >= record_plan.SHARE and p["tau_s"] > 3 * 0.664**2 * 5.0**2 / 10.0**2 * 3600


def test_planned_record_gives_the_planned_precision():
    """Records of the planned length read the ADEV at the planned tau to the planned half
    width: the half spread (68 %) of 300 simulated readings of B's ADEV within 20 % of it."""
    terms, fs, precision = {"N": 0.3, "B": 5.0, "K": 0.0}, 2.0, 0.3
    p = record_plan.plan_term(terms, "B", fs, precision)
    n = int(round(p["record_s"] * fs))
    rng = np.random.default_rng(0)
    dev = [allan.oadev(synthesize(n, fs, terms, rng), fs, np.array([p["tau_s"]]))[1][0] for _ in range(300)]
    q = np.quantile(dev, [0.1587, 0.8413])
    achieved = (q[1] - q[0]) / 2 / np.median(dev)
    assert achieved == pytest.approx(precision * p["share"], rel=0.2)


def _csv(tmp_path, n=60_000, kelvin=False, seed=0):
    y, temp, _ = thermal_log(n, seed)
    path = tmp_path / "log.csv"
    pd.DataFrame({"t": np.arange(n) / FS, "gz": y, "temp": temp + (273.15 if kelvin else 0.0)}).to_csv(
        path, index=False)
    return path


def _run(path, out, *extra):
    return main(["characterize", "--input", str(path), "--gyro-column", "gz", "--time-column", "t",
                 "--output-dir", str(out), "--bootstrap-replicas", "0", "--gmwm-replicas", "0",
                 "--quiet", *extra])


def test_characterize_writes_the_thermal_model_compensation_and_plan(tmp_path, capsys):
    path = _csv(tmp_path, n=30_000, kelvin=True)
    out = tmp_path / "out"
    assert _run(path, out, "--temperature-column", "temp", "--temperature-compensate", "--plan") == 0
    text = capsys.readouterr().out
    assert "temperature column temp: K, 20 to 35 degC" in text
    model = pd.read_csv(out / "temperature_model.csv")
    assert model["power"].tolist()[:2] == [0, 1] and (model["unit"].iloc[1] == "deg/s/degC")
    lo, hi = model["t_min_degc"].iloc[0], model["t_max_degc"].iloc[0]
    change = (B1 * (hi - lo) + B2 * (hi**2 - lo**2)) * DPH_PER_DPS
    assert model["change_lo"].iloc[0] < change < model["change_hi"].iloc[0]
    comp = pd.read_csv(out / "temperature_compensation.csv")
    b = comp[(comp["quantity"] == "B") & (comp["method"] == "ieee952")].iloc[0]
    assert b["value_after"] < b["value_before"]  # the drift the thermal term added is gone
    assert {"gyroscope_noise_density", "gyroscope_random_walk"} <= set(comp["quantity"])
    plan = pd.read_csv(out / "record_plan.csv")
    assert plan["term"].tolist() == ["N", "B", "K"]
    assert plan.loc[plan["term"] == "N", "resolved_now"].item()
    assert (out / "temperature_model.png").stat().st_size > 0
    assert "plan: gyro axis z: noise density (N) is read to +-10%" in text
    assert "plan: record at least" in text


def test_a_kelvin_column_declared_degc_is_named(tmp_path, capsys):
    path = _csv(tmp_path, n=2000, kelvin=True)
    assert _run(path, tmp_path / "out", "--temperature-column", "temp", "--temperature-unit", "degC") == 1
    err = capsys.readouterr().err
    assert f"{path}: temperature column temp: declared degC" in err and "look like K" in err
    assert not (tmp_path / "out").exists()


def test_compensation_needs_a_temperature(tmp_path, capsys):
    path = _csv(tmp_path, n=2000)
    assert _run(path, tmp_path / "out", "--temperature-compensate") == 1
    assert "--temperature-compensate needs --temperature-column" in capsys.readouterr().err


@pytest.mark.parametrize("ros1", [True, False])
def test_bag_temperature_topic_is_interpolated_onto_the_imu_stamps(tmp_path, ros1):
    bag = tmp_path / ("imu.bag" if ros1 else "imu_ros2")
    write_imu_bag(bag, ros1, temperature=[(0.0, 20.0), (1.0, 21.0), (2.0, 23.0)])
    reader = {"format": "rosbag", "topic": "/imu/data", "temperature_topic": "/imu/temperature"}
    log = read_log(bag, reader, 100.0, "rps", 10)
    t = log["t_s"]
    np.testing.assert_allclose(log["temperature"], np.interp(t, [0, 1, 2], [20, 21, 23]), atol=1e-9)
    with pytest.raises(Exception, match="no temperature topic '/temp'"):
        read_log(bag, {**reader, "temperature_topic": "/temp"}, 100.0, "rps", 10)


def test_plan_lines_say_how_long_to_record():
    rng = np.random.default_rng(1)
    y = synthesize(60_000, FS, {"N": 0.3, "B": 5.0, "K": 10.0}, rng)
    r = characterize.characterize({"z": y}, FS, {"bootstrap_replicas": 0})["z"]
    table = planning.plan_table({("gyro", "z"): r}, FS, 0.1)
    k = table[table["term"] == "K"].iloc[0]
    assert not k["resolved_now"] and k["record_needed_s"] > 10 * k["tau_s"]
    lines = planning.plan_lines(table)
    assert any(line.startswith("record at least") and "random walk (K) of gyro axis z to +-10%" in line
               for line in lines)
