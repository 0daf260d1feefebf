# Stage 0: write each simulated dataset's raw logs (datasets with a 'simulate' block). One
# job per dataset writes the calibration and every log: a log takes less than a start-up.

def sim_log(ds, log_id):
    log = LOGS[ds][log_id]
    return {"id": log_id, "kind": log["kind"], "rate_dps": log["rate_dps"],
            "seed_key": list(LOGS[ds]).index(log_id)}


for _ds in SIMULATED:

    rule:
        name:
            f"simulate_{rule_id(_ds)}"
        input:
            code=code("scripts/simulate.py"),
        output:
            calibration=f"results/{_ds}/raw/simulation.json",
            logs=[raw_path(_ds, i) for i in LOGS[_ds]],
        params:
            sim=sim_params(_ds),
            logs=[sim_log(_ds, i) for i in LOGS[_ds]],
        threads: 1
        priority: PRIORITY["models"]
        resources:
            mem_mb=2000,
            runtime=10,
        conda:
            "../envs/gyroakf.yaml"
        log:
            f"logs/{_ds}/simulate.log",
        benchmark:
            f"benchmarks/results/{_ds}/simulate.tsv"
        script:
            "../../scripts/simulate.py"
