"""End to end on the measured datasets in ../shared/data/real (skipped when absent)."""
from pathlib import Path

import pandas as pd
import pytest
import yaml
from test_workflow import copy_workflow, smk

ROOT = Path(__file__).resolve().parents[1]
REAL = ROOT.parent / "shared" / "data" / "real"
pytestmark = [pytest.mark.skipif(not REAL.is_dir(), reason=f"real datasets not present at {REAL}"),
              pytest.mark.slow]  # both measured datasets in full: `make test-slow`


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    d = copy_workflow(tmp_path_factory.mktemp("real"), "config")
    cfg = yaml.safe_load((ROOT / "config/real.yaml").read_text())
    cfg["data_roots"] = {"real": str(REAL)}
    cfg["allan"] = {"bootstrap_replicas": 3}
    (d / "config.yaml").write_text(yaml.safe_dump(cfg))
    smk(d)
    return d / "results"


def test_turntable_variance_grows_with_rate(run):
    t1 = pd.read_csv(run / "turntable-xinli/tables/table1_variance.csv").set_index("rate_dps")
    assert len(t1) == 10 and (t1.n > 500).all()
    for r in (10, 30):  # the paper's claim, measured on another sensor
        assert t1.var_dps2[120] > 2 * t1.var_dps2[r] and t1.var_dps2[-120] > 2 * t1.var_dps2[-r]
    t2 = pd.read_csv(run / "turntable-xinli/tables/table2_constant_rate.csv")
    assert (t2.rate_dps == 30).all()
    assert (run / "turntable-xinli/figures/fig6_changing_rate.png").exists()


def test_adis16405_allan_matches_datasheet_class(run):
    terms = pd.read_csv(run / "adis16405-static/tables/allan_noise_terms.csv")
    raw = terms[(terms.series == "raw")].set_index(["method", "term"]).value
    assert 2.0 < raw["fit", "N"] < 2.7          # SOURCE.md: ARW ~2.3 deg/sqrt(h)
    assert 25 < raw["ieee952", "ADEV_min"] < 35  # SOURCE.md: minimum ~29 deg/h near 100 s
    md = (run / "adis16405-static/reproduction.md").read_text()
    assert "not available for this dataset" in md  # no changing-rate run


def test_adis16405_imu_yaml_three_axes_agrees_with_its_noise_terms(run):
    from gyroakf.noise import kalibr

    r = run / "adis16405-static"
    doc = yaml.safe_load((r / "models/imu.yaml").read_text())
    iv = pd.read_csv(r / "models/imu_intervals.csv")
    terms = pd.read_csv(r / "tables/imu_noise_terms.csv").set_index(["axis", "method", "term"])
    assert set(iv.axis) == {"x", "y", "z"} and doc["update_rate"] == 100.0
    for key, term, conv in (("gyroscope_noise_density", "N", kalibr.noise_density_rps_rthz),
                            ("gyroscope_random_walk", "K", kalibr.random_walk_rps2_rthz)):
        rows = iv[(iv.key == key) & ~iv.method.str.startswith(("gmwm", "bound"))]  # offered, not written
        written = rows[rows.written].iloc[0]
        assert written.value == rows.value.max()  # the worst axis
        assert doc[key] == pytest.approx(written.value, rel=1e-5)
        for row in rows.itertuples():
            if row.method != "upper_bound":
                assert row.value == pytest.approx(conv(terms.loc[(row.axis, row.method, term), "value"]),
                                                  rel=1e-5)
    # the readings, not the Kalibr bounds (inflated on purpose: z's ADEV bound reads 3.3)
    n = iv[(iv.key == "gyroscope_noise_density") & ~iv.method.str.startswith("bound")].term_value
    assert ((n > 2.0) & (n < 3.0)).all()  # SOURCE.md: ARW ~2.3 deg/sqrt(h), datasheet class
