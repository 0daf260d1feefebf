"""The noise-versus-lag trade-off (gyroakf.experiments.tradeoff) and its bootstrap intervals
(gyroakf.experiments.bootstrap): known answers on white noise, monotone curves, the frontier, the lag
budgets, a dataset without a changing-rate run, and the bootstrap's coverage."""
import numpy as np
import pytest

from gyroakf.common import paper, schemas
from gyroakf.experiments import bootstrap, tradeoff
from gyroakf.filters import lowpass
from gyroakf.noise import timeseries as ts

FS = 100.0
SIGMA = 0.2


def config(**kw):
    """The schema's defaults (no bootstrap unless asked), with the experiments' burn-in and lag search."""
    return schemas.defaults("tradeoff") | {"burn_in_s": 1.0, "max_lag_s": 2.0, "vb_iterations": 3,
                                           "bootstrap_replicas": 0} | kw


def model():
    return {"coeffs": np.asarray(ts.expand_arima(paper.AR, 1)), "q": 0.0019, "var_coef_rps": paper.EQ1_RPS,
            "floor_dps2": 1e-4, "r_static": SIGMA**2}


def white_runs(n=200_000, seed=0, changing=True):
    """White noise at a constant rate, and on a train of trapezoids whose 10 s ramps are long
    against every lag here (so the lag is that of a ramp: the known answers). A single ramp
    would not do: its delay is a constant offset, which the error variance does not see."""
    rng = np.random.default_rng(seed)
    runs = {"constant": 40.0 + rng.normal(0, SIGMA, n), "changing": None, "long": None}
    if changing:
        t = np.arange(20_000) / FS
        ref = np.interp(t % 26.0, [0, 10, 13, 23, 26], [0, 100, 100, 0, 0])  # 10 deg/s^2
        runs["changing"] = (ref + rng.normal(0, SIGMA, ref.size), ref)
    return runs


@pytest.fixture(scope="module")
def rows():
    cfg = config(lowpass_tau_s=[0.01, 0.2], movmean_window_s=[0.03, 0.4])
    return tradeoff.sweep(white_runs(), {"fitted": model(), "paper": model()}, FS, cfg)


def family(rows, f, source=tradeoff.NO_MODEL):
    g = [r for r in rows if r["filter"] == f and r["model_source"] == source and not r["paper_point"]]
    return sorted(g, key=lambda r: r["value"])


def test_first_order_lowpass_keeps_one_over_one_plus_2L(rows):
    g = family(rows, "lowpass1")
    assert len(g) == 8
    for r in g:
        lag = r["value"] * FS  # L = a / (1 - a) samples, a = 1 - alpha
        a = 1.0 - lowpass.lowpass_alpha_for_lag(lag)
        assert lag == pytest.approx(a / (1 - a))
        assert r["var_ratio"] == pytest.approx(1.0 / (1.0 + 2.0 * lag), rel=0.08)
        assert r["var_ratio"] == pytest.approx((1 - a) / (1 + a), rel=0.08)
        assert r["lag_ms"] == pytest.approx(1000.0 * r["value"], rel=0.01, abs=1.0)
        assert r["status"] == "ok"


def test_moving_average_keeps_one_over_M(rows):
    g = family(rows, "movmean")
    assert len(g) == 8 and len({r["value"] for r in g}) == 8
    for r in g:
        m = r["value"]
        assert r["var_ratio"] == pytest.approx(1.0 / m, rel=0.08)
        assert r["lag_ms"] == pytest.approx(1000.0 * (m - 1) / 2 / FS, rel=0.01, abs=1.0)


def test_second_order_lowpass_known_answer(rows):
    for r in family(rows, "lowpass2"):
        alpha = lowpass.lowpass_alpha_for_lag(r["value"] * FS)
        a = 1.0 - alpha
        assert r["var_ratio"] == pytest.approx(alpha**4 * (1 + a * a) / (1 - a * a) ** 3, rel=0.08)
        assert r["lag_ms"] == pytest.approx(2000.0 * r["value"], rel=0.01, abs=1.0)  # corners: 0.4 %


@pytest.mark.parametrize("f, source", [("lowpass1", "none"), ("lowpass2", "none"), ("movmean", "none"),
                                       ("kf", "fitted"), ("kf", "paper"), ("akf", "fitted"),
                                       ("rts", "fitted")])
def test_curves_are_monotone(rows, f, source):
    """More smoothing (a larger time constant, window, R/q or scale of V) keeps less noise; a
    causal filter lags more for it, the offline smoother does not lag."""
    g = family(rows, f, source)
    v = np.array([r["var_ratio"] for r in g])
    lag = np.array([r["lag_ms"] for r in g])
    assert np.all(np.diff(v) < 0)
    if f == "rts":
        assert np.all(np.abs(lag) < 1000.0 / FS)
    else:
        assert np.all(np.diff(lag) > 0)


def test_paper_points_and_frontier(rows):
    pts = tradeoff.paper_points(rows)
    assert [(p["filter"], p["model_source"]) for p in pts] == [("kf", "fitted"), ("akf", "fitted"),
                                                               ("kf", "paper"), ("akf", "paper")]
    assert pts[0]["value"] == pytest.approx(SIGMA**2 / 0.0019) and pts[1]["value"] == 1.0
    front = [r for r in rows if r["on_frontier"]]
    assert front and not any(r["filter"] == "rts" for r in front)
    for r in front:  # no candidate setting both lags less and keeps less noise
        assert not any(abs(o["added_lag_ms"]) <= abs(r["added_lag_ms"])
                       and o["var_ratio"] < r["var_ratio"] * (1 - 1e-9)
                       for o in rows if tradeoff.eligible(o))
    for v in tradeoff.verdicts(rows):
        assert v["over_frontier"] >= 1 - 1e-9 or v["on_frontier"]
        # On white noise a first-order low-pass is the frontier at small lags: a KF keeps no less.
        assert v["over_lowpass1"] > 0.95


def test_lag_budget(rows):
    budgets = [5, 10, 20, 50, 100]
    table = tradeoff.lag_budget(rows, budgets)
    assert len(table) == len(budgets) * 4
    best = [t["best_var_ratio"] for t in table[::4]]
    assert np.all(np.diff(best) <= 0)  # a longer budget never does worse
    for t in table:
        assert abs(t["best_added_lag_ms"]) <= t["budget_ms"] and t["status"] == "ok"
        assert t["paper_within_budget"] == (abs(t["paper_added_lag_ms"]) <= t["budget_ms"])
        if t["paper_within_budget"]:
            assert t["paper_over_best"] >= 1 - 1e-12


def test_without_changing_rate_run():
    cfg = config(settings=8, bootstrap_replicas=20)
    rows = tradeoff.sweep(white_runs(20_000, changing=False), {"fitted": model()}, FS, cfg)
    assert all(np.isnan(r["lag_ms"]) and np.isnan(r["added_lag_ms"]) and tradeoff.NOT_AVAILABLE in r["status"]
               for r in rows)
    assert all(np.isfinite(r["var_ratio"]) and r["var_ratio_lo"] <= r["var_ratio_hi"] for r in rows)
    assert not any(r["on_frontier"] for r in rows)
    table = tradeoff.lag_budget(rows, [10.0])
    assert [t["status"] for t in table] == [tradeoff.NOT_AVAILABLE] * 2
    assert all(np.isnan(v["over_lowpass1"]) for v in tradeoff.verdicts(rows))


def test_knob_grid_keeps_its_settings_at_a_low_sample_rate():
    cfg = config()
    for f in tradeoff.FAMILIES:
        g = tradeoff.knob_grid(f, cfg, 10.0)
        assert g.size == cfg["settings"] and np.all(np.diff(g) > 0), f


def test_block_length():
    rng = np.random.default_rng(1)
    assert bootstrap.block_length(rng.normal(size=20_000)) <= 3
    a, n = 0.9, 20_000
    x = lowpass.first_order_lowpass(rng.normal(size=n), 1 - a)  # AR(1) of coefficient a
    b = bootstrap.block_length(x)
    expected = (3 * a**2 / (1 - a**2) ** 2) ** (1 / 3) * n ** (1 / 3)  # Politis-White for AR(1)
    assert 0.5 * expected < b < 2 * expected


def test_bootstrap_covers_an_ar1_variance_ratio():
    """A first-order low-pass of white noise keeps (1 - a)/(1 + a) of its variance: the 90 %
    interval of the ratio covers it in about 90 % of records (binomial sd 2 % for 200)."""
    a, n, records = 0.8, 3000, 200
    truth = (1 - a) / (1 + a)
    rng = np.random.default_rng(2)
    hits = 0
    for i in range(records):
        x = rng.normal(size=n)
        iv = bootstrap.ratio_intervals({"y": lowpass.first_order_lowpass(x, 1 - a)}, x, 200, 0.9, seed=i)
        hits += iv["y"][0] <= truth <= iv["y"][1]
    assert 0.82 <= hits / records <= 0.97


def test_bootstrap_variances_of_one_block_per_sample():
    """Blocks of one sample: the replicas' mean variance is the sample's (n-1)/n times n*/(n*-1)."""
    x = np.random.default_rng(4).normal(size=500)
    v = bootstrap.variances(x, 1, 4000, seed=1)[:, 0]
    assert v.mean() == pytest.approx(np.var(x, ddof=0), rel=0.02)


def test_experiment_intervals_difference():
    rng = np.random.default_rng(5)
    raw = rng.normal(size=5000)
    kf = lowpass.first_order_lowpass(raw, 0.3)
    same = tradeoff.experiment_intervals({"raw": raw, "kf": kf, "akf": kf.copy()}, "constant", FS, 0.0,
                                         100, 0.9, 1)
    diff = {r["ratio"]: r for r in same}["akf_minus_kf_over_raw"]
    assert diff["estimate"] == 0 and diff["identical"] and not diff["exceeds_interval"]
    other = tradeoff.experiment_intervals({"raw": raw, "kf": kf, "akf": 0.5 * kf}, "constant", FS, 0.0,
                                          100, 0.9, 1)
    by = {r["ratio"]: r for r in other}
    assert by["akf_over_kf"]["estimate"] == pytest.approx(0.25)
    assert by["akf_minus_kf_over_raw"]["exceeds_interval"] and not by["akf_over_kf"]["identical"]
    for r in other:
        assert r["lo"] <= r["estimate"] <= r["hi"]
