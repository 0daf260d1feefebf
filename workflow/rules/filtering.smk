# Stage 4: KF and A-KF on the three experiments (Table 2, Figs. 5-8) and the R/q sweep.
# One filtering job per dataset runs every model source on every experiment: each run
# takes well under a second once compiled, less than a start-up.


for _ds in [ds for ds in MANIFESTS if available_experiments(ds)]:

    rule:
        name:
            f"filter_{rule_id(_ds)}"
        input:
            **filter_inputs(_ds),
        output:
            [filtered_path(_ds, s, r) for s, r in filter_runs(_ds)],
        params:
            filter=config["filter"],
            runs=[{"source": s, "run": r, "rate_dps": LOGS[_ds][run_log(_ds, r)]["rate_dps"]}
                  for s, r in filter_runs(_ds)],
        threads: 1
        resources:
            mem_mb=4000,
            runtime=30,
        conda:
            "../envs/gyroakf.yaml"
        log:
            f"logs/{_ds}/filter.log",
        benchmark:
            f"benchmarks/results/{_ds}/filter.tsv"
        script:
            "../../scripts/filter_run.py"


rule table2_constant_rate:
    input:
        unpack(lambda wc: filtered(wc.ds, "constant")),
        code=code("scripts/constant_rate.py"),
    output:
        table=report("results/{ds}/tables/table2_constant_rate.csv", caption="../report/table2.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Table 2"}),
        fig=report("results/{ds}/figures/fig5_constant_rate.png", caption="../report/fig5.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 5"}),
    params:
        exp=lambda wc: experiment_params(wc.ds, "constant"),
        kind="constant",
        sources=config["filter"]["model_sources"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/table2_constant_rate.log",
    script:
        "../../scripts/constant_rate.py"


rule long_term:
    input:
        unpack(lambda wc: filtered(wc.ds, "long")),
        code=code("scripts/constant_rate.py"),
    output:
        table=report("results/{ds}/tables/long_term.csv", caption="../report/long_term.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "long-term table"}),
        fig=report("results/{ds}/figures/fig8_long_term.png", caption="../report/fig8.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 8"}),
        summary=report("results/{ds}/tables/long_term_summary.csv", caption="../report/across_logs.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "long-term logs summary"}),
        per_log=report("results/{ds}/figures/long_term_logs.png", caption="../report/per_log.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "every long log"}),
    params:
        exp=lambda wc: experiment_params(wc.ds, "long"),
        kind="long",
        sources=config["filter"]["model_sources"],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/long_term.log",
    script:
        "../../scripts/constant_rate.py"


rule changing_rate:
    input:
        unpack(lambda wc: filtered(wc.ds, "changing")),
        code=code("scripts/changing_rate.py"),
    output:
        table=report("results/{ds}/tables/changing_rate.csv", caption="../report/changing_rate.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "changing-rate table"}),
        fig6=report("results/{ds}/figures/fig6_changing_rate.png", caption="../report/fig6.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 6"}),
        fig7=report("results/{ds}/figures/fig7_changing_rate_error.png", caption="../report/fig7.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 7"}),
        summary=report("results/{ds}/tables/changing_rate_summary.csv", caption="../report/across_logs.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "changing-rate logs summary"}),
        per_log=report("results/{ds}/figures/changing_rate_logs.png", caption="../report/per_log.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "every changing-rate log"}),
    params:
        exp=lambda wc: experiment_params(wc.ds, "changing"),
        sources=config["filter"]["model_sources"],
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/changing_rate.log",
    script:
        "../../scripts/changing_rate.py"


rule sensitivity:
    input:
        log=lambda wc: f"results/{wc.ds}/ingest/{constant_rate_log(wc.ds)}.npz",
        arima=rules.arima_model.output.model,
        code=code("scripts/sensitivity.py"),
    output:
        table=report("results/{ds}/tables/sensitivity.csv", caption="../report/sensitivity_table.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "R/q sweep"}),
        needed=report("results/{ds}/tables/sensitivity_needed.csv", caption="../report/sensitivity_needed.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "R/q needed"}),
        fig=report("results/{ds}/figures/sensitivity.png", caption="../report/sensitivity.rst", category="3. Filtering", subcategory="{ds}", labels={"dataset": "{ds}", "item": "R/q sweep figure"}),
    params:
        exp=lambda wc: experiment_params(wc.ds, "constant"),
        sources=config["filter"]["model_sources"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=20,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/sensitivity.log",
    benchmark:
        "benchmarks/results/{ds}/sensitivity.tsv"
    script:
        "../../scripts/sensitivity.py"
