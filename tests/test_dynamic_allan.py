"""The dynamic Allan deviation and the stationarity test: each window's ADEV is the Allan
deviation of its samples, the CUSUM's p-value holds its level, a simulated warm-up is found
where its decay ends, 20 stationary coloured records give at most one false alarm, and
``characterize`` writes the tables, the heat map and the warning."""
import numpy as np
import pandas as pd
import pytest
from scipy.signal import lfilter

from gyroakf.cli.main import main
from gyroakf.experiments import characterize
from gyroakf.experiments import dynamic_allan as dyn_exp
from gyroakf.noise import allan
from gyroakf.noise import dynamic_allan as da

FS = 100.0


def coloured(n: int, rng, wn=0.12, gm=0.02, tc_s=25.0, rw=4e-5) -> np.ndarray:
    """White + Gauss-Markov (sigma gm, correlation time tc_s) + random walk, deg/s."""
    phi = np.exp(-1.0 / (FS * tc_s))
    g = lfilter([1.0], [1.0, -phi], gm * np.sqrt(1 - phi**2) * rng.standard_normal(n))
    return wn * rng.standard_normal(n) + g + np.cumsum(rw * rng.standard_normal(n))


def warm_up(n: int, rng, end_fraction: float = 0.25) -> tuple[np.ndarray, float]:
    """White noise 3x at the start decaying linearly to 1x (0.12 deg/s) at end_fraction of the
    record, plus a small random walk; and the truth, where the decay ends (s)."""
    t = np.arange(n) / FS
    end_s = end_fraction * n / FS
    sd = 0.12 * np.where(t < end_s, 3.0 - 2.0 * t / end_s, 1.0)
    return sd * rng.standard_normal(n) + np.cumsum(4e-5 * rng.standard_normal(n)), end_s


def test_each_window_is_the_allan_deviation_of_its_samples():
    y = coloured(8_000, np.random.default_rng(0))
    d = da.dynamic_adev(y, FS, n_windows=4, overlap=2)
    assert d["window_samples"] == 2_000 and d["disjoint"].tolist() == [0, 2, 4, 6]
    assert np.allclose(d["window_start_s"], np.arange(7) * 10.0) and np.allclose(d["window_end_s"] - 20.0,
                                                                                 d["window_start_s"])
    for i, s in enumerate((0, 1000, 6000)):
        ref = allan.adev(y[s:s + 2000], FS, d["tau_s"])
        row = [0, 1, 6][i]
        for k in ("adev_dps", "lo_dps", "hi_dps", "edf"):
            assert np.array_equal(d[k][row], ref[k]), k
    assert np.allclose(d["whole_adev_dps"], allan.oadev(y, FS, d["tau_s"])[1])


@pytest.mark.parametrize("n,overlap", [(16 * 44_937 + 5, 2), (16 * 1001, 3)])
def test_disjoint_windows_tile_the_record_whatever_its_length(n, overlap):
    # a window of an odd number of samples once left one "disjoint" window of 16 (a 2 h log)
    starts, length, step = da.windows(n, 16, overlap)
    disjoint = starts[starts % length == 0]
    assert disjoint.size == 16 and step * overlap == length and starts[-1] + length <= n


def test_kolmogorov_bound_and_cusum_on_gaussian_sequences():
    # Kolmogorov's distribution at its tabulated points (Smirnov 1948: 1.2238 -> 0.10, 1.6276 -> 0.01)
    assert da.kolmogorov_sf(1.2238) == pytest.approx(0.10, abs=2e-4)
    assert da.kolmogorov_sf(1.6276) == pytest.approx(0.01, abs=2e-4)
    # iid Gaussian log variances of known variance: the max over 15 splits stays under the bound
    rng = np.random.default_rng(1)
    p = np.array([da.kolmogorov_sf(da.cusum_split(rng.normal(0, 0.1, 16), np.full(16, 0.01))[0])
                  for _ in range(4000)])
    for level in (0.01, 0.05, 0.1):
        assert (p < level).mean() <= level + 3 * np.sqrt(level / 4000)
    assert (p < 0.1).mean() > 0.04  # conservative, not blind
    # a step of the level at window 12 of 16 is split there
    lv = np.r_[np.zeros(12), np.ones(4)] + rng.normal(0, 0.01, 16)
    assert da.cusum_split(lv, np.full(16, 1e-4))[1] == 12


def test_warm_up_is_non_stationary_with_its_change_where_the_decay_ends():
    for seed, end_fraction in ((0, 0.25), (1, 0.3)):
        y, end_s = warm_up(60_000, np.random.default_rng(seed), end_fraction)
        r = dyn_exp.series_dynamic(y, FS)
        s = r["stationarity"]
        assert s["verdict"] == "non-stationary" and s["p_value"] < s["level"]
        assert abs(s["change_s"] - end_s) <= 0.2 * end_s, (s["change_s"], end_s)
        assert abs(s["stationary_from_s"] - end_s) <= 0.2 * end_s and s["stationary_to_s"] == 600.0
        assert s["avar_ratio"] < 0.5
        (note,) = dyn_exp.notes(r)
        assert f"the part from {s['stationary_from_s']:.6g} s to the end (600 s) is stationary" in note


def test_a_stationary_coloured_record_and_one_too_short():
    r = dyn_exp.series_dynamic(coloured(60_000, np.random.default_rng(3)), FS)
    assert r["stationarity"]["verdict"] == "stationary" and dyn_exp.notes(r) == []
    assert r["stationarity"]["stationary_from_s"] == 0.0
    short = dyn_exp.series_dynamic(coloured(1_000, np.random.default_rng(3)), FS)
    assert "skipped" in short and "every window of 62 samples" in dyn_exp.notes(short)[0]
    one = dyn_exp.series_dynamic([coloured(60_000, np.random.default_rng(3))], FS)["stationarity"]
    keys = ("statistic", "change_s")
    assert [one[k] for k in keys] == [r["stationarity"][k] for k in keys]
    files = dyn_exp.outputs({"x": r, "y": short})
    assert files["stationarity.csv"]["axis"].tolist() == ["x"]
    assert list(files["dynamic_allan.csv"].columns) == list(dyn_exp.TABLE_COLUMNS)


def test_several_records_of_one_sensor_get_each_its_own_verdict():
    """A calm night and a night with a warm-up: each record tested alone (as it would be
    characterised alone), the tables with a record column, the warning naming the record."""
    calm = coloured(60_000, np.random.default_rng(3))
    warm, end_s = warm_up(60_000, np.random.default_rng(0))
    r = dyn_exp.series_dynamic([calm, warm], FS)
    names = ["calm.csv", "warm.csv"]
    files = dyn_exp.outputs({"z": r}, names=names)
    st = files["stationarity.csv"]
    assert list(st.columns[:2]) == ["axis", "record"] and st.record.tolist() == names
    assert st.verdict.tolist() == ["stationary", "non-stationary"]
    assert abs(st.change_s[1] - end_s) <= 0.2 * end_s
    alone = dyn_exp.series_dynamic(warm, FS)["stationarity"]
    assert st.statistic[1] == alone["statistic"] and st.p_value[1] == alone["p_value"]
    (note,) = dyn_exp.notes(r, names)
    assert note.startswith("record warm.csv: the noise terms are read from a non-stationary record")
    dyn = files["dynamic_allan.csv"]
    assert list(dyn.columns) == ["axis", "record", *dyn_exp.TABLE_COLUMNS[1:]]
    assert set(dyn.record) == set(names)
    fig = files["dynamic_allan.png"]
    assert len([a for a in fig.axes if a.get_title()]) == 2  # a panel per record


def test_twenty_stationary_coloured_records_give_at_most_one_false_alarm():
    """At level 0.01 and without the materiality floor (min_change 0), on white + GM + random
    walk (benchmarks/stationarity_bench.py prints the rate over more records)."""
    rng = np.random.default_rng(40)
    p = [dyn_exp.series_dynamic(coloured(60_000, rng), FS, {"min_change": 0.0})["stationarity"]["p_value"]
         for _ in range(20)]
    alarms = [v < 0.01 for v in p]
    assert sum(alarms) <= 1


def test_white_noise_shows_no_quantisation_slope():
    """The IEEE 952 Q region is read at the short-tau end only: 40 records of 60 s of white
    noise (8 of them showed a 'QN' slope of two taus or more before), and QN + WN is read."""
    false = [("QN" in characterize.resolved_processes(characterize.series_noise(
        0.1 * np.random.default_rng(s).standard_normal(6_000), FS, {"bootstrap_replicas": 0})["ieee952"]))
        for s in range(40)]
    assert sum(false) <= 1
    for s in range(3):
        rng = np.random.default_rng(s)
        y = 0.02 * rng.standard_normal(6_000) + 0.3 * np.diff(rng.standard_normal(6_001))  # white phase: QN
        assert "QN" in characterize.resolved_processes(
            characterize.series_noise(y, FS, {"bootstrap_replicas": 0})["ieee952"])


def test_characterize_writes_the_dynamic_allan_and_warns_of_a_warm_up(tmp_path, capsys):
    y, end_s = warm_up(40_000, np.random.default_rng(5))
    p = tmp_path / "warm.npy"
    np.save(p, y[:, None])
    out = tmp_path / "out"
    assert main(["characterize", "--input", str(p), "--format", "npy", "--gyro-column", "0", "--fs", "100",
                 "--output-dir", str(out), "--noise-model", "WN", "--bootstrap-replicas", "0",
                 "--gmwm-replicas", "0", "--quiet"]) == 0
    st = pd.read_csv(out / "stationarity.csv")
    assert list(st.columns[:6]) == ["axis", "verdict", "change_s", "statistic", "p_value", "level"]
    assert st["verdict"].tolist() == ["non-stationary"] and abs(st["change_s"][0] - end_s) <= 0.2 * end_s
    d = pd.read_csv(out / "dynamic_allan.csv")
    assert list(d.columns) == ["axis", "window_start_s", "window_end_s", "tau_s", "adev", "lo", "hi"]
    assert ((d["lo"] <= d["adev"]) & (d["adev"] <= d["hi"])).all()
    assert (out / "dynamic_allan.png").stat().st_size > 0
    err = capsys.readouterr().err
    assert "noise terms are read from a non-stationary record" in err
    assert f"the part from {st['stationary_from_s'][0]:.6g} s to the end (400 s) is stationary" in err
