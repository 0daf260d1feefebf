"""The paper-versus-ours table: printed values, ratios, computed reasons, missing parts."""
import pytest

from gyroakf import paper, variance
from gyroakf import reproduction as rep


@pytest.fixture()
def reported():
    return paper.numbers()


def minimal_results(reported):
    t1 = {float(e["rate_dps"]): e["variance"] * 1.1 for e in reported["table1_variance"]}
    v = {"coef_rps": list(paper.EQ1_RPS), "v0": 0.0267,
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
                ("Long term (2 h)", "akf variance"), ("Fig. 9", "mean A-KF/KF ADEV, tau 0.01-1 s")]:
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
    assert "| variance at 40 deg/s | 0.0267 |" in md
    for needle in ("rad/s", "-0.022", "4x4 companion", "H X_k", "1.0040", "rule graph"):
        assert needle in md


def test_baselines_section_compares_with_lowpass_at_equal_lag():
    rows = [{"model_source": "paper", "filter": f, "constant_var_ratio": v, "changing_lag_ms": lag,
             "changing_err_var_ratio": 0.9}
            for f, v, lag in (("kf", 0.05, 28.0), ("akf", 0.05, 31.0), ("lowpass_iir", 0.04, 30.0))]
    text = "\n".join(rep.baselines_section(rows))
    assert "| paper | IIR low-pass at the A-KF's lag | 0.04 | 0.9 | 30 |" in text
    assert "a first-order low-pass leaves 0.04" in text and "the A-KF is worse" in text


def test_replication_section_says_whether_akf_differs():
    summary = [{"quantity": "constant_paper_akf_over_kf", "replicates": 50, "mean": 0.996,
                "lo": 0.995, "hi": 0.997, "akf_differs_from_kf": True},
               {"quantity": "constant_fitted_akf_over_kf", "replicates": 50, "mean": 0.997,
                "lo": 0.98, "hi": 1.01, "akf_differs_from_kf": False}]
    text = "\n".join(rep.replication_section(summary))
    assert "| constant rate (Table 2) | paper | 0.996000 | 0.995000 - 0.997000 | yes |" in text
    assert "| constant rate (Table 2) | fitted | 0.997000 | 0.980000 - 1.010000 | no |" in text
    assert "50 replicates" in text
