# Stage 0: write the simulated dataset's raw logs (only datasets with a 'simulate' block).


def sim_params(ds):
    from gyroakf.io import paper_numbers

    m = MANIFESTS[ds]
    p = dict(m["simulate"])
    t1 = paper_numbers()["table1_variance"]
    p["sample_rate_hz"] = m["sample_rate_hz"]
    p["table_rate_dps"] = [r["rate_dps"] for r in t1]
    p["table_var_dps2"] = [r["variance"] for r in t1]
    p["target_changing_error_var_dps2"] = p["targets"]["changing_error_var_dps2"]
    p["target_long_var_dps2"] = p["targets"]["long_var_dps2"]
    return p


rule simulate_calibration:
    output:
        "results/{ds}/raw/simulation.json",
    params:
        sim=lambda wc: sim_params(wc.ds),
    log:
        "logs/{ds}/simulate_calibration.log",
    localrule: True
    script:
        "../../scripts/simulate_calibration.py"


def sim_log(wc):
    for i, log in LOGS[wc.ds].items():
        if log["file"] == wc.file:
            return {"id": i, "kind": log["kind"], "rate_dps": log["rate_dps"],
                    "seed_key": list(LOGS[wc.ds]).index(i)}
    raise DataError(f"{config['datasets'][wc.ds]}: no log file '{wc.file}' in the manifest")


rule simulate_log:
    input:
        calibration="results/{ds}/raw/simulation.json",
    output:
        "results/{ds}/raw/{file}",
    wildcard_constraints:
        file=r"[^/]+\.csv",
    params:
        sim=lambda wc: sim_params(wc.ds),
        log=sim_log,
    log:
        "logs/{ds}/simulate/{file}.log",
    script:
        "../../scripts/simulate_log.py"
