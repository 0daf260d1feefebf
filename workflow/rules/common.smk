import math
import re
from pathlib import Path

import yaml
from snakemake.utils import validate

from gyroakf.io import DataError, check_manifest, log_table


validate(config, "../schemas/config.schema.yaml", set_default=True)


def _load_manifest(name, path):
    if not Path(path).is_file():
        raise DataError(f"{path}: manifest of dataset '{name}' not found")
    with open(path) as f:
        m = yaml.safe_load(f)
    if not isinstance(m, dict):
        raise DataError(f"{path}: manifest is not a YAML mapping")
    validate(m, "../schemas/manifest.schema.yaml", set_default=True)
    check_manifest(m, path)
    if "simulate" not in m:
        if "data_dir" not in m:
            raise DataError(f"{path}: 'data_dir' is required for a measured dataset")
        m["data_dir"] = m["data_dir"].format(**config["data_roots"])
    return m


MANIFESTS = {ds: _load_manifest(ds, p) for ds, p in config["datasets"].items()}
LOGS = {ds: {log["id"]: log for log in log_table(m)} for ds, m in MANIFESTS.items()}
SIMULATED = [ds for ds, m in MANIFESTS.items() if "simulate" in m]


wildcard_constraints:
    ds="|".join(map(re.escape, MANIFESTS)),
    log="[A-Za-z0-9._+-]+",
    source="fitted|paper",
    experiment="constant|changing|long",


def fs(ds):
    return MANIFESTS[ds]["sample_rate_hz"]


def raw_path(ds, log_id):
    """Simulated logs are written under results/<ds>/raw; measured ones are read in place."""
    m, f = MANIFESTS[ds], LOGS[ds][log_id]["file"]
    return f"results/{ds}/raw/{f}" if "simulate" in m else str(Path(m["data_dir"]) / f)


def log_ids(ds, kind):
    return [i for i, log in LOGS[ds].items() if log["kind"] == kind]


def ingested(ds, kind):
    return [f"results/{ds}/ingest/{i}.npz" for i in log_ids(ds, kind)]


def constant_rate_log(ds):
    """The constant-rate log of the Table 2 experiment (first file at the configured rate)."""
    want = config["experiments"]["constant_rate_dps"]
    for i in log_ids(ds, "constant"):
        if math.isclose(LOGS[ds][i]["rate_dps"], want):
            return i
    return None


def experiment_log(ds, experiment):
    if experiment == "constant":
        return constant_rate_log(ds)
    ids = log_ids(ds, experiment)
    return ids[0] if ids else None


def available_experiments(ds):
    return [e for e in ("constant", "changing", "long") if experiment_log(ds, e)]


EXPERIMENT_OUTPUTS = {
    "constant": ["tables/table2_constant_rate.csv", "figures/fig5_constant_rate.png",
                 "tables/sensitivity.csv", "tables/sensitivity_needed.csv",
                 "figures/sensitivity.png"],
    "changing": ["tables/changing_rate.csv", "figures/fig6_changing_rate.png",
                 "figures/fig7_changing_rate_error.png"],
    "long": ["tables/long_term.csv", "figures/fig8_long_term.png"],
}


def all_outputs():
    out = []
    for ds in MANIFESTS:
        out += [f"results/{ds}/{p}" for p in (
            "tables/table1_variance.csv", "tables/table1_variance.md",
            "tables/variance_order_selection.csv", "models/variance_model.json",
            "figures/fig1_variance_model.png",
            "tables/stationarity.csv", "tables/ar_order_selection.csv",
            "tables/ar_coefficients.csv", "models/arima_model.json",
            "figures/fig4_residual_variance.png")]
        for e in available_experiments(ds):
            out += [f"results/{ds}/{p}" for p in EXPERIMENT_OUTPUTS[e]]
    return out

