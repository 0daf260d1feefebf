"""The forensic inversion recovers known filter parameters and metric definitions."""
import copy

import numpy as np
import pytest

from gyroakf.common import paper
from gyroakf.filters import kalman
from gyroakf.noise import timeseries, variance
from gyroakf.report import forensic, forensic_summary

PAPER = paper.numbers()
FS = 100


@pytest.fixture(scope="module")
def model():
    arima = {"paper": {"arima": timeseries.expand_arima(paper.AR, paper.D), "q": paper.Q_DPS2}}
    return kalman.filter_model(arima, {"floor_dps2": 1e-4}, "paper")


@pytest.fixture(scope="module")
def data():
    rng = np.random.default_rng(11)
    sd = np.sqrt(PAPER["constant_rate_40dps"]["raw_variance"])
    const = np.full(3000, 40.0)
    ramp = np.r_[np.linspace(3, 150, 1500), np.full(300, 150.0), np.linspace(150, 0, 1500),
                 np.zeros(500)]
    long = np.full(30000, 40.0)
    return {k: {"z": ref * 1.01 + 0.1 + sd * rng.standard_normal(ref.size), "ref": ref}
            for k, ref in (("constant", const), ("changing", ramp), ("long", long))}


CFG = {"fs_hz": FS, "burn_in": 100, "window": 1000, "max_lag": 100, "taus_per_decade": 10,
       "max_tau_fraction": 0.1, "tau_ranges_s": [[0.01, 1.0], [100.0, 1000.0]],
       "r_over_q": [0.01, 10000.0], "points": 13, "tolerance": 0.1}


def test_log_roots_finds_every_crossing():
    roots, lo, hi = forensic.log_roots(lambda x: np.log(x) ** 2, 1.0, 1e-3, 1e3, 9)
    np.testing.assert_allclose(np.sort(roots), [np.exp(-1), np.e], rtol=1e-3)
    assert lo == pytest.approx(0.0, abs=0.5) and hi == pytest.approx(np.log(1e3) ** 2)
    roots, lo, hi = forensic.log_roots(lambda x: 1 / (1 + x), 2.0, 1e-2, 1e2, 7)
    assert roots.size == 0 and lo < hi < 2.0  # the reachable range says why


def test_error_definitions_known_answers():
    rng = np.random.default_rng(2)
    ref = np.r_[np.linspace(0, 100, 2000), np.linspace(100, 0, 2000)]
    noise = 0.1 * rng.standard_normal(ref.size)
    d = forensic.error_definitions(1.02 * ref + noise, ref, 50)
    assert d["after removing a scale"] == pytest.approx(0.01, rel=0.1)
    assert d["about the mean"] > 10 * d["after removing a scale"]
    d = forensic.error_definitions(np.interp(np.arange(ref.size) - 7, np.arange(ref.size), ref)
                                   + noise, ref, 50)
    assert d["after lag alignment"] == pytest.approx(0.01, rel=0.1)
    d = forensic.error_definitions(ref + 0.5 + noise, ref, 50)  # a bias counts about the reference only
    assert d["about the reference"] == pytest.approx(0.26, rel=0.05)
    assert d["about the mean"] == pytest.approx(0.01, rel=0.1)


def printed_from(model, data, r_kf, a_akf):
    """A 'paper' whose filtered numbers are what R = r_kf and a = a_akf give on the data."""
    paper, b = copy.deepcopy(PAPER), CFG["burn_in"]
    for exp, sec in (("constant", "constant_rate_40dps"), ("changing", "continuous_changing_rate"),
                     ("long", "long_term_40dps_2h")):
        z, ref = data[exp]["z"], data[exp]["ref"]
        about = ref if exp == "changing" else 0.0  # error against the reference, or the output
        raw = np.var((z - about)[b:], ddof=1)
        kf = np.var((forensic.run_kf(z, model, r_kf)[0] - about)[b:], ddof=1)
        akf = np.var((forensic.run_akf(z, model, a_akf)[0] - about)[b:], ddof=1)
        kind = "_error_variance" if exp == "changing" else "_variance"
        raw_printed = paper[sec]["raw" + kind]
        paper[sec]["kf" + kind] = kf / raw * raw_printed
        paper[sec]["akf" + kind] = akf / raw * raw_printed
    z = data["long"]["z"]
    taus = forensic.allan.log_taus(z.size - b, FS, CFG["taus_per_decade"], CFG["max_tau_fraction"])
    taus = taus[taus <= 1.0]
    kf_dev = forensic.allan.oadev(forensic.run_kf(z, model, model["r_static"])[0][b:], FS, taus)[1]
    akf_dev = forensic.allan.oadev(forensic.run_akf(z, model, a_akf)[0][b:], FS, taus)[1]
    adev = paper["long_term_40dps_2h"]["adev_ratio_akf_over_kf"]
    adev["tau_0.01_to_1_s"] = float(np.mean(akf_dev / kf_dev))
    return paper


def test_inversion_recovers_known_parameters(model, data):
    r_kf, a_akf = 0.2, 3.0  # far from the method's R = V(0) and a = 1
    paper = printed_from(model, data, r_kf, a_akf)
    rows = forensic.forensics(data, model, paper, CFG)
    found = {}
    for r in rows:
        if r["kind"] == "parameter" and np.isfinite(r["theta"]):
            found.setdefault(r["number"], []).append(r["theta"])
    for t in forensic.printed_targets(paper):
        if t["number"].endswith("tau_100_to_1000_s"):
            continue  # the 300-s record has no tau of 100 s or more
        want = r_kf if t["filter"] == "kf" else a_akf
        assert np.min(np.abs(np.array(found[t["number"]]) / want - 1)) < 0.01, t["number"]
    # The A-KF's reported R is the mean R_k it gives: a V(40 deg/s) at the constant rate.
    row = next(r for r in rows if r["number"] == "constant_rate_40dps.akf_variance"
               and r["kind"] == "parameter")
    v40 = float(variance.evaluate(model["var_coef_rps"], 40.0, model["floor_dps2"]))
    assert row["r_mean_dps2"] == pytest.approx(a_akf * v40, rel=0.02)
    assert row["q_equiv_dps2"] == pytest.approx(model["q"] * v40 / row["r_mean_dps2"], rel=0.02)


def test_as_written_is_the_pipeline_filter(model, data):
    rows = forensic.forensics(data, model, PAPER, CFG)
    z, b = data["constant"]["z"], CFG["burn_in"]
    kf, akf, _ = kalman.kf_and_akf(z, model)
    raw = np.var(z[b:], ddof=1)
    aw = {r["number"]: r["value"] for r in rows if r["kind"] == "as written"}
    assert aw["constant_rate_40dps.kf_variance"] == pytest.approx(np.var(kf[b:], ddof=1) / raw, rel=1e-12)
    assert aw["constant_rate_40dps.akf_variance"] == pytest.approx(np.var(akf[b:], ddof=1) / raw, rel=1e-12)
    # Every printed filtered number has its as-written row, and nothing breaks on a record
    # too short for a tau range (NaN, no root).
    assert len(aw) == len(forensic.PRINTED)
    assert np.isnan(aw["long_term_40dps_2h.tau_100_to_1000_s"])


def test_verdicts_and_summary(model, data):
    paper = printed_from(model, data, model["r_static"], 1.0)  # the method as written
    rows = forensic.forensics(data, model, paper, CFG)
    vs = forensic.verdicts(rows)
    status = {v["number"]: v["status"] for v in vs}
    for number in ("constant_rate_40dps.kf_variance", "long_term_40dps_2h.akf_variance",
                   "continuous_changing_rate.kf_error_variance"):
        assert status[number] == "as written"
    assert status["long_term_40dps_2h.tau_100_to_1000_s"] == "none"
    table, sentences, md = forensic_summary.hypotheses({"toy": rows}, {"toy": "toy"}, paper, 0.1, [],
                                               {"toy": {"kf": model["r_static"]}})
    n_written = sum(s == "as written" for s in status.values())
    assert f"reproduces {n_written} of the {len(vs)}" in sentences[0]
    assert "Fig. 9 A-KF/KF ADEV, tau 100-1000 s" in sentences[1]
    assert len(table) == len(rows) and "## `toy`: toy" in md
    assert f"needs R = {model['r_static']:.3g} for the KF" in md


def test_a_number_no_parameter_moves_is_flagged():
    flat = {"reach": (0.9995, 1.0), "target": 0.99}
    assert "does not discriminate" in forensic_summary._flat_text(flat, 0.1)
    assert forensic_summary._flat_text(dict(flat, reach=(0.5, 1.0)), 0.1) == ""
    assert forensic_summary._flat_text(dict(flat, reach=None), 0.1) == ""
