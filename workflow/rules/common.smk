# What every stage needs: the config and manifests (checked up front, gyroakf.io.preflight), the
# logs and their paths, the experiments a dataset has, and the targets. An input function
# that one stage uses lives in that stage's rule file, beside its rule.
import math
import re
import sys
from datetime import datetime
from pathlib import Path

from snakemake.logging import logger

from gyroakf.common import paper
from gyroakf.io.manifest import table2_rate
from gyroakf.pipeline import jobserver
from gyroakf.pipeline.codedeps import code_inputs
from gyroakf.common.errors import DataError
from gyroakf.io.results import clear_incomplete, mark_incomplete, remove_orphaned_temporaries
from gyroakf.io.manifest import imu_log as manifest_imu_log
from gyroakf.io.manifest import imu_logs as manifest_imu_logs
from gyroakf.io.manifest import log_table
from gyroakf.io.preflight import FactCache, check_dataset
from gyroakf.io.readers import read_log
from gyroakf.io.preflight import cache_path as preflight_cache
from gyroakf.io.validation import check_no_shared_values, check_schema, load_dataset_manifest

SCHEMAS = Path(workflow.basedir) / "workflow" / "schemas"
CONFIG_SOURCE = ", ".join(map(str, workflow.configfiles)) or "config"

check_no_shared_values(config, CONFIG_SOURCE)
check_schema(config, SCHEMAS / "config.schema.yaml", CONFIG_SOURCE)


def _by_name(paths):
    out = {}
    for path in paths:
        m = load_dataset_manifest(path, config["data_roots"], SCHEMAS / "manifest.schema.yaml")
        if m["name"] in out:
            raise DataError(f"{path}: dataset name '{m['name']}' is also used by "
                            f"{out[m['name']]['manifest_path']}")
        out[m["name"]] = m
    return out


MANIFESTS = _by_name(config["datasets"])


def _preflight():
    """{dataset: {log id: sha256}} of the measured datasets, after the up-front check of
    every log (gyroakf.io.preflight): bad input stops here, before any job starts."""
    cache = FactCache(preflight_cache())
    try:
        return {ds: check_dataset(m, config, cache, read_log) for ds, m in MANIFESTS.items()
                if "simulate" not in m}
    finally:
        cache.save()


CHECKSUMS = _preflight()


JOB_SERVER = []  # the run's (onstart), stopped when it ends


onstart:
    for tmp in remove_orphaned_temporaries("results"):
        print(f"removed {tmp}: temporary of a killed run", file=sys.stderr)
    # Snakemake 9's job rate limiter (--max-jobs-per-timespan, default 100/1s, so also a
    # value given on the command line) is off for local runs: it ends every scheduling round
    # with a 1 s timer that starts another, and each finished job adds a chain of them (open
    # PR snakemake/snakemake#3744), about 1600 rounds and 4 s of CPU on a default run here.
    # It paces cluster submissions, which a local run has none of.
    if workflow.local_exec and getattr(workflow.scheduler, "job_rate_limiter", None) is not None:
        workflow.scheduler.job_rate_limiter = None
    # The script jobs forked from one process that imported their modules once
    # (gyroakf.pipeline.jobserver; GYROAKF_JOB_SERVER=0 turns it off).
    JOB_SERVER.append(server := jobserver.start(workflow))
    if server is not None:
        logger.info(f"job server: starting for {server.jobs} script jobs, forks of one process that "
                    "imports their modules once (GYROAKF_JOB_SERVER=0: a process each)")


def _stop_job_server():
    for server in filter(None, JOB_SERVER):
        server.stop()


def _complete(ds):
    return all(Path(p).exists() for p in dataset_outputs(ds))


# A run of some targets only says nothing of the rest: a marker goes when the dataset's every
# result exists after a successful run, and comes where one is missing after a failed one.
onsuccess:
    _stop_job_server()
    clear_incomplete(f"results/{ds}" for ds in MANIFESTS if _complete(ds))


onerror:
    _stop_job_server()
    for marker in mark_incomplete([f"results/{ds}" for ds in MANIFESTS if not _complete(ds)], log,
                                  datetime.now().isoformat(timespec="seconds")):
        print(f"{marker}: written: this dataset's results are incomplete", file=sys.stderr)


# Job priorities: Snakemake starts the ready jobs of higher priority first (a priority is not
# passed on to the jobs a job waits for), and among equals its greedy scheduler prefers the
# larger inputs, which put a 10 s characterisation of a long log ahead of the 0.3 s model
# jobs that the rest of the dataset waits for. So: the chain to the filters (simulate and
# ingest included) first, then the filters and the MLE, then the analyses that the notebooks
# and the report wait for (the IMU stage among them: the Allan stage reads it); short jobs
# (a second or two) and the leaves at 0.
PRIORITY = {"models": 3, "filters": 2, "analyses": 1}


LOGS = {ds: {log["id"]: log for log in log_table(m)} for ds, m in MANIFESTS.items()}
SIMULATED = [ds for ds, m in MANIFESTS.items() if "simulate" in m]


wildcard_constraints:
    ds="|".join(map(re.escape, MANIFESTS)),
    log="[A-Za-z0-9._+-]+",
    source="fitted|paper",
    run="constant|(changing|long)_[0-9]+",
    series="raw|(fitted|paper)_(kf|akf)",


def code(path):
    """The package files that the rule's script or notebook (``path`` under the workflow's base
    directory) imports, followed through the package: editing one reruns exactly the jobs that
    run it. Relative paths, so moving the project reruns nothing."""
    return code_inputs(Path(workflow.basedir) / path)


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
    """The constant-rate log of the Table 2 experiment (first file at the configured rate;
    a manifest may name its own rate under experiments.constant_rate_dps; without a log at
    the configured rate, the nearest rate stands in: gyroakf.io.manifest.table2_rate)."""
    ids = log_ids(ds, "constant")
    rate = table2_rate([LOGS[ds][i]["rate_dps"] for i in ids], MANIFESTS[ds].get("experiments", {}).get(
        "constant_rate_dps", config["experiments"]["constant_rate_dps"]))["rate_dps"]
    return next((i for i in ids if math.isclose(LOGS[ds][i]["rate_dps"], rate)), None)


def rate_table_logs(ds):
    """The logs at one known rate each: the constant-rate logs, else the long logs."""
    return log_ids(ds, "constant") or log_ids(ds, "long")


def model_logs(ds):
    """The logs the noise models are fitted to: :func:`rate_table_logs`, else the changing-rate
    logs through their aligned residual (rule aligned_residual)."""
    return rate_table_logs(ds) or log_ids(ds, "changing")


def variance_source(ds):
    """Where V(w) comes from: config variance_model.source, 'auto' resolved (a rate table
    when there are constant-rate logs, else the changing-rate logs' residual, else the long
    logs' rates)."""
    want = config["variance_model"]["source"]
    if want != "auto":
        return want
    return "rate_table" if log_ids(ds, "constant") or not log_ids(ds, "changing") else "residual"


def experiment_runs(ds, experiment):
    """Filter runs of an experiment: 'constant' (the Table 2 log), or every changing-rate or
    long log by its id (all of them are analysed, the first also in the paper's figures)."""
    if experiment == "constant":
        return ["constant"] if constant_rate_log(ds) else []
    return log_ids(ds, experiment)


def run_log(ds, run):
    return constant_rate_log(ds) if run == "constant" else run


def experiment_log(ds, experiment):
    runs = experiment_runs(ds, experiment)
    return run_log(ds, runs[0]) if runs else None


def available_experiments(ds):
    return [e for e in ("constant", "changing", "long") if experiment_log(ds, e)]


def output_of(rule, ds, key=None):
    """Outputs of the named rule (all, or the one called ``key``) for dataset ``ds``. Paths are
    written once, in each rule's output block; targets and input functions read them there."""
    files = getattr(rules, rule).output
    return expand(files[key] if key else list(files), ds=ds)


def experiment_output(ds, key):
    """One table or figure of the dataset's experiments job (filtering.smk), by its key."""
    return output_of(f"experiments_{rule_id(ds)}", ds, key)


def dataset_rules(ds):
    """The rules whose outputs are a dataset's results (the targets of `rule all`)."""
    exps = available_experiments(ds)
    names = ["table1", "variance_model", "fig1", "stationarity", "ar_order_selection",
             "arima_model", "fig4", "data_quality", "reproduction"]
    names += ["mle_noise"] if rate_table_logs(ds) else []  # the likelihood needs a rate per log
    names += ["residual_variance"] if "changing" in exps else []
    names += [f"allan_{rule_id(ds)}"] if "long" in exps else []
    names += [f"experiments_{rule_id(ds)}", "baselines"] if exps else []
    names += ["tradeoff"] if "constant" in exps else []
    names += ["monte_carlo"] if monte_carlo_on(ds) else []
    names += ["imu_noise"] if imu_log(ds) else []
    return names


def dataset_outputs(ds):
    return [p for r in dataset_rules(ds) for p in output_of(r, ds)] + notebook_outputs(ds)


def all_outputs():
    return [p for ds in MANIFESTS for p in dataset_outputs(ds)]


def monte_carlo_on(ds):
    """Monte Carlo replicates run on a simulated dataset unless its manifest turns them off."""
    return (ds in SIMULATED and config["monte_carlo"]["replicates"] > 1
            and MANIFESTS[ds]["simulate"]["monte_carlo"])


def sim_params(ds):
    m = MANIFESTS[ds]
    p = {k: v for k, v in m["simulate"].items() if k != "monte_carlo"}  # not a sensor term
    t1 = paper.numbers()["table1_variance"]
    p["sample_rate_hz"] = m["sample_rate_hz"]
    p["table_rate_dps"] = [r["rate_dps"] for r in t1]
    p["table_var_dps2"] = [r["variance"] for r in t1]
    p["target_changing_error_var_dps2"] = p["targets"]["changing_error_var_dps2"]
    p["target_long_var_dps2"] = p["targets"]["long_var_dps2"]
    return p


def rule_id(ds):
    """A dataset's name as part of a rule name (one rule per dataset where a job writes
    every log of it)."""
    return re.sub(r"\W", "_", ds)


def filtered_path(ds, source, run):
    return f"results/{ds}/filtered/{source}/{run}.npz"


def model_sources(ds):
    """The configured model sources a dataset runs: 'gmwm' needs the IMU stage's log
    (imu_log), which a rig with motion runs only does not have (said at start-up)."""
    return [s for s in config["filter"]["model_sources"] if s != "gmwm" or imu_log(ds)]


def filtered(ds, experiment):
    """Every run of the experiment, per model source (lists in log order)."""
    return {s: [filtered_path(ds, s, r) for r in experiment_runs(ds, experiment)]
            for s in model_sources(ds)}


def allan_series_names(ds):
    """raw once, then <source>_kf and <source>_akf for each model source."""
    return ["raw"] + [f"{s}_{f}" for s in model_sources(ds) for f in ("kf", "akf")]


def allan_path(ds, log, series):
    return f"results/{ds}/allan/{log}/{series}.json"


def notebook_outputs(ds):
    return [f"results/{ds}/notebooks/{n}.ipynb" for n in notebook_names(ds)]


def hypothesis_datasets():
    """Simulated datasets that have all three experiments: one sensor hypothesis each."""
    return [ds for ds in SIMULATED if len(available_experiments(ds)) == 3]


def hypotheses_outputs():
    """The cross-dataset table, when this run has a simulated hypothesis."""
    return list(rules.hypotheses.output) if hypothesis_datasets() else []


def imu_log(ds):
    """The id of the log the IMU stage characterises (gyroakf.io.manifest.imu_log; the report
    names it), None when the dataset has none."""
    log = manifest_imu_log(list(LOGS[ds].values()))
    return log["id"] if log else None


def imu_logs(ds):
    """The ids of the records the IMU stage characterises as one sensor's: every long log at
    the first's rate, else imu_log's one (gyroakf.io.manifest.imu_logs)."""
    return [log["id"] for log in manifest_imu_logs(list(LOGS[ds].values()))]


def imu_rate(ds):
    """The rate of the IMU stage's log (deg/s), None when there is none: the rate the gmwm
    source's white noise was measured at."""
    return LOGS[ds][imu_log(ds)]["rate_dps"] if imu_log(ds) else None


def _check_model_sources():
    """An ARIMA source is needed (the adaptive-R baselines, the R/q sweep and the Monte Carlo
    run with them); 'gmwm' is fitted on the IMU stage's log: a dataset without one runs the
    other sources, said here."""
    sources = config["filter"]["model_sources"]
    if not set(sources) & {"fitted", "paper"}:
        raise DataError(f"{CONFIG_SOURCE}: filter.model_sources {sources} has no ARIMA source (fitted or "
                        "paper), which the baselines, the R/q sweep and the Monte Carlo run with")
    for ds, m in MANIFESTS.items():
        if "gmwm" in sources and not imu_log(ds):
            print(f"{m['manifest_path']}: no long or constant-rate log to fit GMWM on: model source "
                  f"gmwm not run for {ds} (runs {', '.join(model_sources(ds))})", file=sys.stderr)


_check_model_sources()
