# Stage 0: write the simulated dataset's raw logs (only datasets with a 'simulate' block).


rule simulate_calibration:
    input:
        code=code("scripts/simulate_calibration.py"),
    output:
        "results/{ds}/raw/simulation.json",
    params:
        sim=lambda wc: sim_params(wc.ds),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/simulate_calibration.log",
    localrule: True
    script:
        "../../scripts/simulate_calibration.py"


rule simulate_log:
    input:
        calibration="results/{ds}/raw/simulation.json",
        code=code("scripts/simulate_log.py"),
    output:
        "results/{ds}/raw/{file}",
    wildcard_constraints:
        file=r"[^/]+\.csv",
    params:
        sim=lambda wc: sim_params(wc.ds),
        log=sim_log,
    threads: 1
    resources:
        mem_mb=2000,
        runtime=10,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/simulate/{file}.log",
    script:
        "../../scripts/simulate_log.py"
