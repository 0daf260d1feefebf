"""GMWM on simulated composites with known processes: every parameter within its bootstrap
interval, and the model selection picks the true sum. The Allan joint fit of the same
records is printed beside it (``pytest -s``): it documents that fit's bias, it asserts
nothing (a GM is not an IEEE 952 term)."""
import numpy as np
import pytest

from gyroakf.experiments import characterize
from gyroakf.noise import gmwm, gmwm_search, wavelet

FS, N = 100.0, 200_000
N_LONG = 720_000  # 2 h, the default dataset's long log: a 50 s GM needs it


def _x(model, params):
    """Transformed parameters from natural ones, in the order of the model."""
    x = []
    for p, v in zip(model, params):
        if p == "GM":
            var, tau_s = v
            x += [np.log(var), -np.log(np.expm1(1.0 / (FS * tau_s)))]
        else:
            x.append(np.log(v**2) if p == "DR" else np.log(v))
    return np.array(x)


CASES = {  # model: natural parameters in order (GM: (sigma2, tau_s))
    "WN+GM+RW": (("WN", "GM", "RW"), (2.5e-3, (1e-4, 2.0), 4e-7)),
    "WN+QN+DR": (("WN", "QN", "DR"), (2.5e-3, 2e-3, 6e-7)),
    "WN+GM+GM": (("WN", "GM", "GM"), (2.5e-3, (4e-4, 0.5), (1e-4, 50.0))),
}


def _record(name, seed, n=N):
    model, params = CASES[name]
    x = _x(model, params)
    return model, x, gmwm.simulate(model, x, n, FS, np.random.default_rng(seed))


def test_parse_model_and_candidates():
    assert gmwm.parse_model("rw + WN+2GM") == ("WN", "GM", "GM", "RW")
    assert gmwm.model_name(("RW", "GM", "WN")) == "WN+GM+RW"
    with pytest.raises(ValueError, match="'XX'"):
        gmwm.parse_model("WN+XX")
    with pytest.raises(ValueError, match="more than once"):
        gmwm.parse_model("WN+WN")
    c = gmwm.candidates()
    assert len(c) == 32 and len(set(c)) == 32 and all("WN" in m for m in c)


def test_simulated_record_has_the_model_wv():
    # the simulator and the closed forms agree (mean WV over records; RW and GM scatter)
    model, x, _ = _record("WN+GM+RW", 0)
    rng = np.random.default_rng(5)
    wvs = [wavelet.haar_wv(gmwm.simulate(model, x, 50_000, FS, rng), 10)["wv"] for _ in range(60)]
    mean = np.mean(wvs, axis=0)
    np.testing.assert_allclose(mean, gmwm.model_wv(model, x, 2 ** np.arange(1, 11)), rtol=0.08)


def test_jacobian_against_finite_differences():
    model, x, _ = _record("WN+GM+GM", 0)
    tau = 2.0 ** np.arange(1, 17)
    a = gmwm.jacobian(model, x, tau)
    for i in range(x.size):
        h = np.zeros(x.size)
        h[i] = 1e-5
        fd = (gmwm.model_wv(model, x + h, tau) - gmwm.model_wv(model, x - h, tau)) / 2e-5
        np.testing.assert_allclose(a[:, i], fd, rtol=1e-5, atol=1e-12 * np.abs(fd).max())


@pytest.mark.parametrize("name", [pytest.param("WN+GM+RW", marks=pytest.mark.slow),
                                  pytest.param("WN+QN+DR", marks=pytest.mark.slow),
                                  pytest.param("WN+GM+GM", marks=pytest.mark.slow)])
def test_gmwm_recovers_every_parameter_within_its_interval(name, capsys):
    # one record each; benchmarks/gmwm_coverage.py counts the coverage over many (docs/gmwm.md)
    model, x, y = _record(name, 12, N_LONG)
    r = gmwm.series_gmwm(y, FS, model=name, replicas=50, seed=1)
    truth = gmwm.natural(model, x, FS)
    for (p, k, true), row in zip(truth, r["terms"]):
        assert (row["process"], row["parameter"]) == (p, k)
        assert row["lo"] <= true <= row["hi"], (p, k, true, row)
    allan = characterize.series_noise(y, FS, {"bootstrap_replicas": 5})["fit"]
    with capsys.disabled():
        print(f"\n{name}: truth {[(p, k, f'{v:.3g}') for p, k, v in truth]}\n"
              f"  GMWM IEEE 952 equivalents {({k: round(v['value'], 4) for k, v in r['ieee952'].items()})}\n"
              f"  Allan joint fit {({k: round(v['value'], 4) for k, v in allan.items() if v['value']})}")


@pytest.mark.parametrize("name", list(CASES))
def test_selection_picks_the_true_sum_on_one_record(name):
    _, _, y = _record(name, 3)
    sel = gmwm.select(wavelet.haar_wv(y), gmwm.candidates(max_gm=2), starts=4)
    chosen = [r["model"] for r in sel["table"] if r["selected"]]
    assert chosen == [name], sel["table"][:3]


@pytest.mark.slow
@pytest.mark.parametrize("name", list(CASES))
def test_selection_picks_the_true_sum_in_most_seeds(name):
    hits, picked = 0, []
    for seed in range(5):
        _, _, y = _record(name, 100 + seed, N_LONG)  # 2 h: 200,000 samples pick WN+GM+GM in 3 of 5
        sel = gmwm.select(wavelet.haar_wv(y))
        picked += [r["model"] for r in sel["table"] if r["selected"]]
        hits += picked[-1] == name
    assert hits >= 4, picked


def test_a_gm_faster_than_the_sampling_counts_as_white_noise_in_n():
    # at scales >> tau an AR(1) is white of per-sample variance sigma2 (1 + phi) / (1 - phi)
    sigma2, tau_s = 0.12, 0.0055
    phi = np.exp(-1 / (FS * tau_s))
    long_run = sigma2 * (1 + phi) / (1 - phi)
    tau = np.array([2.0**12])
    gm = wavelet.gm_wv(sigma2, 1 / (FS * tau_s), tau)[0]
    assert gm == pytest.approx(wavelet.wn_wv(long_run, tau)[0], rel=1e-3)
    fast = [("WN", "sigma2", 0.0), ("GM1", "sigma2", sigma2), ("GM1", "tau_s", tau_s)]
    assert gmwm.ieee952_equivalents(fast, FS)["N"] == pytest.approx(np.sqrt(long_run / FS) * 60)
    slow = [("WN", "sigma2", 0.0025), ("GM1", "sigma2", sigma2), ("GM1", "tau_s", 5.0)]
    slow = gmwm.ieee952_equivalents(slow, FS)
    assert slow["N"] == pytest.approx(np.sqrt(0.0025 / FS) * 60)  # a slow GM is not white noise


def test_bootstrapped_optimism_is_below_the_asymptotic_two_per_parameter():
    # the fast weights' chi-square intervals are wider than the WV's scatter, so under the WV's
    # own covariance each resolved parameter costs less than 2 (the asymptotic value assumes V =
    # Omega^-1); both are computed by the same trace
    model, x, y = _record("WN+GM+RW", 3)
    wv = wavelet.haar_wv(y)
    f = gmwm.fit(wv, model, starts=2)
    v = gmwm.wv_covariance(gmwm.replicate_wv(model, f["x"], y.size, int(wv["level"][-1]), FS, 40, 1))
    assert gmwm.optimism(f, wv) == pytest.approx(2 * x.size, rel=1e-6)
    assert 0 < gmwm.optimism(f, wv, v) < 2 * x.size
    assert gmwm.delta_sd(f, f, wv, v) == 0.0


def test_a_fit_under_the_bootstrap_weights_runs_the_diagonal_weights_compiled_search():
    # a full V's whitener is a transposed Cholesky factor: in that (Fortran) order the search
    # would compile once more, seconds in each process that fits so
    model, x, y = _record("WN+GM+RW", 3)
    wv = wavelet.haar_wv(y)
    f = gmwm.fit(wv, model, starts=1)
    compiled = set(gmwm_search.levenberg_marquardt.signatures)  # whatever this worker ran before
    v = gmwm.wv_covariance(gmwm.replicate_wv(model, f["x"], y.size, int(wv["level"][-1]), FS, 20, 1))
    g = gmwm.fit(wv, model, starts=1, cov=v)
    assert g["white"].flags.c_contiguous and np.isfinite(g["objective"])
    assert set(gmwm_search.levenberg_marquardt.signatures) == compiled


def test_near_ties_are_reported_and_a_resolved_process_is_kept_or_named():
    model, x, y = _record("WN+GM+RW", 4)
    wv = wavelet.haar_wv(y)
    models = [("WN", "GM"), ("WN", "GM", "RW"), ("WN", "GM", "DR")]
    plain = gmwm.select(wv, models, starts=2, fs_hz=FS)
    cols = {"delta_sd", "tie", "values", "selected"}
    assert all(cols <= set(r) for r in plain["table"])
    kept = gmwm.select(wv, models, starts=2, fs_hz=FS, prefer=("RW",))
    tied_rw = [r for r in plain["table"] if r["tie"] and "RW" in r["model"]]
    if tied_rw:  # among near ties the process the ADEV shows wins
        assert "RW" in kept["best"]["model"]
    missing = gmwm.missing_processes(kept, ("WN", "RW", "QN"))
    assert [m["process"] for m in missing] == ([] if "RW" in kept["best"]["model"] else ["RW"]) + ["QN"]
    assert missing[-1]["model"] is None  # no candidate has QN


@pytest.mark.slow
def test_composite_of_the_issue_keeps_its_random_walk():
    # issue 40: WN 0.12 deg/s, GM 0.02 deg/s of 25 s, RW 4e-5 deg/s per sample, 2^21 samples at
    # 100 Hz; on this record the ADEV shows the +1/2 slope (2 taus) and the fast-weight
    # asymptotic optimism selected WN+GM+DR (benchmarks/gmwm_coverage.py --composite: rates)
    model = ("WN", "GM", "RW")
    x = _x(model, (0.12**2, (0.02**2, 25.0), (4e-5) ** 2))
    y = gmwm.simulate(model, x, 2**21, FS, np.random.default_rng(5))
    r = characterize.series_noise(y, FS, {"bootstrap_replicas": 0})
    g = characterize.series_gmwm(y, FS, {}, r["ieee952"])
    assert "RW" in characterize.resolved_processes(r["ieee952"])
    assert g["model"] == "WN+GM+RW"
    for (p, k, true), row in zip(gmwm.natural(model, x, FS), g["terms"]):
        assert row["lo"] <= true <= row["hi"], (p, k, true, row)


def test_a_fit_whose_process_vanished_is_ranked_as_the_smaller_model():
    """A WN+RW record (2^18 samples) on which the WN+QN+RW fit drives its QN to the search's
    bound: that candidate is the WN+RW model with an objective lower by a numerical accident,
    and it won the ranking before the vanished process was read (the asymptotic optimism)."""
    from gyroakf.noise import gmwm_nested

    model, n = ("WN", "RW"), 2**18
    y = gmwm.simulate(model, np.log([1.44e-2, 1.6e-9]), n, FS, np.random.default_rng([7, n, 3]))
    wv = wavelet.haar_wv(y)
    fits = {m: gmwm.fit(wv, m, 4, 3) for m in [("WN",), ("WN", "RW"), ("WN", "QN", "RW"), ("WN", "QN")]}
    qn = gmwm.components(("WN", "QN", "RW"), fits["WN", "QN", "RW"]["x"], wv["tau"])[1]
    assert np.all(qn < 1e-3 * gmwm.fast_weights(wv))  # the QN vanished at every scale
    ignored = {m: gmwm.optimism(f, wv) + f["objective"] for m, f in fits.items()}
    assert ignored["WN", "QN", "RW"] <= ignored["WN", "RW"]  # so it would have won
    sel = gmwm.rank(fits, wv)
    row = {r["model"]: r for r in sel["table"]}
    assert row["WN+QN+RW"]["nested"] == "WN+RW" and not row["WN+QN+RW"]["tie"]
    assert gmwm.model_name(sel["best"]["model"]) == "WN+RW" and row["WN+RW"]["nested"] == ""
    # the smaller model's own search stuck in a worse minimum gets the restriction, searched on
    # from: the WN and RW of the larger fit, never a worse objective, and that model's own optimum
    bad = {**fits, ("WN", "RW"): {**fits["WN", "RW"], "x": fits["WN", "RW"]["x"] + [0.0, 3.0],
                                  "objective": np.inf}}
    starts = []
    got, nested = gmwm_nested.nested_fits(bad, wv["tau"], wv["wv"], gmwm.fast_weights(wv),
                                          lambda m, x: starts.append(x) or gmwm.fit(wv, m, 1, 0, x0=x))
    assert nested[("WN", "QN", "RW")] == ("WN", "RW")
    assert starts[0] == pytest.approx(fits["WN", "QN", "RW"]["x"][[0, 2]])
    assert got["WN", "RW"]["objective"] <= fits["WN", "QN", "RW"]["objective"] + 0.05
    assert got["WN", "RW"]["objective"] == pytest.approx(fits["WN", "RW"]["objective"], abs=1e-6)
    # a refit that ends above the restriction (here: one that keeps the bad fit) is asked once,
    # not again without end
    calls = []
    gmwm_nested.nested_fits(bad, wv["tau"], wv["wv"], gmwm.fast_weights(wv),
                            lambda m, x: calls.append(m) or bad[m])
    assert calls.count(("WN", "RW")) == 1 and len(calls) == len(set(calls)), calls
