"""The paper-versus-ours table: printed values, ratios, computed reasons, missing parts."""
import mdtable
import pytest
from mdtable import has_cells

from gyroakf.common import paper
from gyroakf.experiments import metrics
from gyroakf.noise import variance
from gyroakf.report import markdown, sections
from gyroakf.report import reproduction as rep


@pytest.fixture()
def reported():
    return paper.numbers()


def minimal_results(reported):
    t1 = {float(e["rate_dps"]): e["variance"] * 1.1 for e in reported["table1_variance"]}
    v = {"var_coef_rps": list(paper.EQ1_RPS), "v0": 0.0267,
         "v40": float(variance.evaluate(paper.EQ1_RPS, 40.0))}
    return {"table1": t1, "variance": v, "paper_variance": dict(v)}


def test_printed_as_in_the_paper():
    assert rep.printed(0.0084) == "0.0084" and rep.printed(0.0040) == "0.004"
    assert rep.printed(3) == "3"
    assert rep.printed(paper.numbers()["constant_rate_40dps"]["akf_variance"]) == "0.0040"


def test_missing_experiments_say_not_available(reported):
    rows = rep.comparison(reported, minimal_results(reported))
    by = {(r["section"], r["quantity"]): r for r in rows}
    assert by[("Table 1", "variance at 40 deg/s")]["ratio"] == pytest.approx(1.1)
    for key in [("Table 2 (40 deg/s)", "kf variance"), ("Changing rate", "raw error_variance"),
                ("Long term (paper 2 h)", "akf variance"), ("Fig. 9", "mean A-KF/KF ADEV, tau 0.01-1 s")]:
        assert by[key]["explanation"] == rep.NA and by[key]["ours"] is None
    # every reported number has a row
    assert sum(r["section"] == "Table 1" for r in rows) == 18


def test_reasons_are_computed_from_the_results(reported):
    r = minimal_results(reported)
    r["table2"] = {"paper": {"raw": 0.0267, "kf": 0.00134, "akf": 0.00134},
                   "fitted": {"raw": 0.0267, "kf": 0.009, "akf": 0.009}}
    r["needed"] = {"paper": {"kf": 1.2, "akf": 3.77}}
    r["q"] = {"paper": 0.0019}
    r["r_static"] = {"paper": 0.0267}
    rows = {(x["section"], x["quantity"]): x for x in rep.comparison(reported, r)}
    kf = rows[("Table 2 (40 deg/s)", "KF / raw")]
    assert kf["paper"] == "31.5%" and kf["percent"]
    assert kf["ours_paper_model"] == pytest.approx(0.00134 / 0.0267)
    assert "R/q = 14.1" in kf["explanation"] and "needs R/q = 1.20" in kf["explanation"]
    ratio = rows[("Eq. 1", "V(40 deg/s) / V(0)")]
    assert ratio["ours_paper_model"] == pytest.approx(1.004, abs=5e-4)
    assert "0.4 %" in ratio["explanation"]
    akf = rows[("Table 2 (40 deg/s)", "A-KF / KF")]
    assert "R_A-KF/R_KF = 3.1" in akf["explanation"] and "1.0040" in akf["explanation"]


def test_markdown_lists_the_inconsistencies(reported):
    md = rep.render_markdown(rep.comparison(reported, minimal_results(reported)), "t",
                             rep.inconsistencies(1.004, reported))
    assert has_cells(md, "variance at 40 deg/s", "0.0267")
    for needle in ("rad/s", "-0.022", "4x4 companion", "H X_k", "1.0040", "rule graph"):
        assert needle in md


def test_baselines_section_compares_with_lowpass_at_equal_lag():
    rows = [{"model_source": "paper", "filter": f, "constant_var_ratio": v, "changing_lag_ms": lag,
             "changing_err_var_ratio": 0.9}
            for f, v, lag in (("kf", 0.05, 28.0), ("akf", 0.05, 31.0), ("lowpass_iir", 0.04, 30.0))]
    text = "\n".join(sections.baselines_section(rows))
    assert has_cells(text, "paper", "IIR low-pass at the A-KF's lag", "0.04", "0.9", "30")
    assert "a first-order low-pass leaves 0.04" in text and "the A-KF is worse" in text


def test_replication_section_says_whether_akf_differs():
    summary = [{"quantity": "constant_paper_akf_over_kf", "replicates": 50, "mean": 0.996,
                "lo": 0.995, "hi": 0.997, "akf_differs_from_kf": True},
               {"quantity": "constant_fitted_akf_over_kf", "replicates": 50, "mean": 0.997,
                "lo": 0.98, "hi": 1.01, "akf_differs_from_kf": False}]
    text = "\n".join(sections.replication_section(summary))
    assert has_cells(text, "constant rate (Table 2)", "paper", "0.996000", "0.995000 - 0.997000", "yes")
    assert has_cells(text, "constant rate (Table 2)", "fitted", "0.997000", "0.980000 - 1.010000", "no")
    assert "50 replicates" in text


def test_table1_lists_every_rate_of_the_dataset(reported):
    """A dataset's own rates (here 200 and a single 0) appear, with the paper's value where
    it has one."""
    r = minimal_results(reported)
    r["table1"] = {0.0: 0.03, 200.0: 0.05, 40.0: 0.03}
    rows = [x for x in rep.comparison(reported, r) if x["section"] == "Table 1"]
    by = {x["quantity"]: x for x in rows}
    assert len(rows) == 18 + 2  # the paper's 18 rates (40 among them) + 0 and 200
    assert by["variance at 200 deg/s"]["paper"] == "(not in the paper)"
    assert by["variance at 200 deg/s"]["ours"] == 0.05
    assert by["variance at 40 deg/s"]["ratio"] == pytest.approx(0.03 / 0.0267)


def test_counts_durations_and_drift_are_computed(reported):
    r = minimal_results(reported)
    r["variance"] |= {"max_curve_diff": 0.001, "fit_rmse": 0.001, "n_rates": 8}
    r["long"] = {"fitted": {"raw": 0.1, "kf": 0.05, "akf": 0.05}}
    r["long_movmean"] = {"fitted": {"raw": 0.1, "kf": 0.05, "akf": 0.05}}
    r["movmean_window_s"] = 10.0
    r["long_duration_s"] = 1800.0
    rows = rep.comparison(reported, r)
    c1 = next(x for x in rows if x["quantity"] == "c1 (w in rad/s)")
    assert "8 noisy variances" in c1["explanation"]
    raw = next(x for x in rows if x["section"].startswith("Long term") and x["quantity"] == "raw variance")
    assert raw["section"] == "Long term (paper 2 h, here 30 min)"
    assert raw["explanation"].startswith("slow drift is negligible")
    assert rep.drift_statement(0.1, 0.01, 10).startswith("slow drift dominates: ")
    assert "this dataset has 1 rate." in " ".join(rep.inconsistencies(1.0, reported, 1))


def test_diverged_and_lag_limited_filters_are_flagged():
    assert metrics.filter_status(1e4) == "diverged"
    assert metrics.filter_status(0.9, 2000.0, 2000.0) == "lag at search limit"
    assert metrics.filter_status(0.9, 30.0, 2000.0) == "ok"
    rows = [{"model_source": "fitted", "filter": f, "constant_var_ratio": v, "changing_lag_ms": lag,
             "changing_err_var_ratio": e}
            for f, v, lag, e in (("akf", 0.05, 31.0, 0.9), ("sage_husa", 0.5, 2000.0, 9.7e3))]
    text = "\n".join(sections.baselines_section(rows, 2000.0))
    assert "9.7e+03" not in text and "9700" not in text
    assert has_cells(text, "**diverged**")
    assert "Sage-Husa" in text.split("Not given as ratios:")[1]


def test_markdown_tables_keep_the_cells_as_formatted():
    lines = markdown.table([["q", "0.0040", ""], ["ratio", "1e-05", "**diverged**"]],
                           ["quantity", "paper", "ours"], "lrr")
    assert mdtable.rows("\n".join(lines)) == [["quantity", "paper", "ours"], ["q", "0.0040", ""],
                                      ["ratio", "1e-05", "**diverged**"]]
    assert lines[1].startswith("|:-") and lines[1].endswith("-:|")
    assert len({len(line) for line in lines}) == 1  # padded into columns


def test_findings_when_each_ratio_has_another_model_source():
    """The front page's sentences when no model source has every ratio of Table 2: each ratio
    with its own source (it raised IndexError)."""
    from gyroakf.report import pages

    rows = [{"section": "Table 1", "quantity": "v", "ratio": 1.01, "paper_value": 1.0, "ours": 1.0,
             "ours_paper_model": None},
            {"section": "Table 2 (40 deg/s)", "quantity": "KF / raw", "paper_value": 0.315, "ours": 0.34,
             "ours_paper_model": None, "ratio": None},
            {"section": "Table 2 (40 deg/s)", "quantity": "A-KF / raw", "paper_value": 0.15, "ours": None,
             "ours_paper_model": 0.05, "ratio": None}]
    first, second, third = pages.findings(rows, 0.1)
    assert "34 % (KF / raw, fitted model) and 5 % (A-KF / raw, paper model)" in second
    assert third.startswith("1 of the 2 filtered ratios the paper prints (the figure's rows)")
