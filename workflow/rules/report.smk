# Stage 6: the reproduction report (paper versus this dataset, with computed reasons).


def reproduction_inputs(wc):
    ds, exps = wc.ds, available_experiments(wc.ds)
    inp = {"table1": output_of("table1", ds, "csv"), "variance": output_of("variance_model", ds, "model"),
           "arima": output_of("arima_model", ds, "model"),
           "data_quality": output_of("data_quality", ds, "quality"),
           "calibration": output_of("data_quality", ds, "calibration")}
    if "constant" in exps:
        inp |= {"table2": experiment_output(ds, "table2"),
                "needed": experiment_output(ds, "sensitivity_needed")}
    if "changing" in exps:
        inp |= {"changing": experiment_output(ds, "changing"),
                "residual": output_of("residual_variance", ds, "csv"),
                "changing_summary": experiment_output(ds, "changing_summary")}
    if "long" in exps:
        allan = f"allan_{rule_id(ds)}"
        inp |= {"long": experiment_output(ds, "long"),
                "long_summary": experiment_output(ds, "long_summary"),
                "allan_ratios": output_of(allan, ds, "ratios"), "allan_terms": output_of(allan, ds, "terms")}
    if exps:
        inp["baselines"] = output_of("baselines", ds, "table")
    if "constant" in exps:
        inp |= {"tradeoff_verdicts": output_of("tradeoff", ds, "verdicts"),
                "lag_budget": output_of("tradeoff", ds, "budget"),
                "intervals": output_of("tradeoff", ds, "intervals")}
    if imu_log(ds):  # the noise models side by side, the noise terms and imu.yaml
        inp |= {k: output_of("imu_noise", ds, k)
                for k in ("noise_model_comparison", "gmwm_terms", "gmwm_selection", "wavelet_variance",
                          "terms", "yaml", "records_agreement", "bias_repeatability",
                          "stationarity")}
    if ds in SIMULATED:
        inp["simulation"] = f"results/{ds}/raw/simulation.json"
        if monte_carlo_on(ds):
            inp["monte_carlo"] = output_of("monte_carlo", ds, "summary")
    if ds in hypothesis_datasets():
        inp["hypotheses"] = rules.hypotheses.output.summary
    inp |= {f"caption_{k}": f"workflow/report/{c}" for k, c in PAGE_CAPTIONS.items()}
    return {k: v[0] if isinstance(v, list) else v for k, v in inp.items()}


# The tables shown in the report as pages (scripts/reproduction.py), with their captions.
PAGE_CAPTIONS = {"table1": "table1.rst", "table2": "table2.rst", "reproduction": "reproduction.rst",
                 "noise_terms": "imu_terms.rst", "lag_budget": "lag_budget.rst", "imu_yaml": "imu_yaml.rst"}


rule reproduction:
    input:
        unpack(reproduction_inputs),
        code=code("scripts/reproduction.py"),
    output:
        md="results/{ds}/reproduction.md",
        csv=report("results/{ds}/tables/reproduction.csv", caption="../report/reproduction.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "paper vs ours (CSV)"}),
        findings=report("results/{ds}/findings.html", caption="../report/findings.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "0. what the run found"}),
        figure=report("results/{ds}/figures/paper_against_ours.png", caption="../report/paper_against_ours.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "0. paper against ours (figure)"}),
        table1=report("results/{ds}/pages/table1.html", caption="../report/table1.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "1. Table 1"}),
        table2=report("results/{ds}/pages/table2.html", caption="../report/table2.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "2. Table 2"}),
        reproduction=report("results/{ds}/pages/reproduction.html", caption="../report/reproduction.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "3. every number, paper vs ours"}),
        noise_terms=report("results/{ds}/pages/noise_terms.html", caption="../report/imu_terms.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "4. noise terms"}),
        lag_budget=report("results/{ds}/pages/lag_budget.html", caption="../report/lag_budget.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "5. lag budgets"}),
        imu_yaml=report("results/{ds}/pages/imu_yaml.html", caption="../report/imu_yaml.rst", category="0. Reproduction", subcategory="{ds}", labels={"dataset": "{ds}", "item": "6. imu.yaml"}),
    params:
        max_ar_order=config["timeseries"]["max_ar_order"],
        variance_source=config["variance_model"]["source"],
        table2_want_dps=lambda wc: MANIFESTS[wc.ds].get("experiments", {}).get(
            "constant_rate_dps", config["experiments"]["constant_rate_dps"]),
        max_lag_s=config["experiments"]["max_lag_s"],
        scale_tolerance=lambda wc: MANIFESTS[wc.ds]["calibration"]["scale_tolerance"],
        logs=lambda wc: {k: log_ids(wc.ds, k) for k in ("constant", "changing", "long")},
        movmean_window_s=config["experiments"]["movmean_window_s"],
        tradeoff_level=config["tradeoff"]["level"],
        tolerance=config["hypotheses"]["tolerance"],
        imu_log=lambda wc: ({"id": imu_log(wc.ds), "kind": LOGS[wc.ds][imu_log(wc.ds)]["kind"],
                             "rate_dps": LOGS[wc.ds][imu_log(wc.ds)]["rate_dps"], "records": imu_logs(wc.ds)}
                            if imu_log(wc.ds) else {}),
        monte_carlo_off=lambda wc: ("manifest simulate.monte_carlo: false"
                                    if wc.ds in SIMULATED and not MANIFESTS[wc.ds]["simulate"]["monte_carlo"]
                                    else f"config monte_carlo.replicates: {config['monte_carlo']['replicates']}"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/reproduction.log",
    benchmark:
        "benchmarks/results/{ds}/reproduction.tsv"
    localrule: True
    script:
        "../../scripts/reproduction.py"
