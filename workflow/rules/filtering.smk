# Stage 4: KF and A-KF on the three experiments (Table 2, Figs. 5-8) and the R/q sweep.
# Two jobs per dataset: one runs every model source on every experiment (each run takes well
# under a second once compiled, less than a start-up), one makes the experiments' tables and
# figures and the R/q sweep (each alone is mostly the start-up of its process).


def filter_runs(ds):
    """(model source, run) of every filtering run of a dataset: every run of every experiment."""
    return [(s, r) for s in model_sources(ds) for e in available_experiments(ds)
            for r in experiment_runs(ds, e)]


def filter_inputs(ds):
    inp = {r: f"results/{ds}/ingest/{run_log(ds, r)}.npz" for _, r in filter_runs(ds)}
    inp |= {"arima": output_of("arima_model", ds, "model")[0],
            "variance": output_of("variance_model", ds, "model")[0],
            "code": code("scripts/filter_run.py")}
    if "gmwm" in model_sources(ds):
        inp["gmwm_terms"] = output_of("imu_noise", ds, "gmwm_terms")[0]
    return inp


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
            axis=MANIFESTS[_ds]["axis"],
            imu_rate_dps=imu_rate(_ds),
            runs=[{"source": s, "run": r, "rate_dps": LOGS[_ds][run_log(_ds, r)]["rate_dps"]}
                  for s, r in filter_runs(_ds)],
        threads: 1
        priority: PRIORITY["filters"]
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


def _report(ds, path, caption, item):
    return report(f"results/{ds}/{path}", caption=f"../report/{caption}", category="3. Filtering",
                  subcategory=ds, labels={"dataset": ds, "item": item})


def experiment_outputs(ds):
    """The tables and figures of each experiment the dataset has, by key."""
    exps, out = available_experiments(ds), {}
    if "constant" in exps:
        out |= {"table2": _report(ds, "tables/table2_constant_rate.csv", "table2.rst", "Table 2"),
                "fig5": _report(ds, "figures/fig5_constant_rate.png", "fig5.rst", "Fig. 5"),
                "sensitivity": _report(ds, "tables/sensitivity.csv", "sensitivity_table.rst", "R/q sweep"),
                "sensitivity_needed": _report(ds, "tables/sensitivity_needed.csv", "sensitivity_needed.rst", "R/q needed"),
                "sensitivity_fig": _report(ds, "figures/sensitivity.png", "sensitivity.rst", "R/q sweep figure")}
    if "changing" in exps:
        out |= {"changing": _report(ds, "tables/changing_rate.csv", "changing_rate.rst", "changing-rate table"),
                "fig6": _report(ds, "figures/fig6_changing_rate.png", "fig6.rst", "Fig. 6"),
                "fig7": _report(ds, "figures/fig7_changing_rate_error.png", "fig7.rst", "Fig. 7"),
                "changing_summary": _report(ds, "tables/changing_rate_summary.csv", "across_logs.rst", "changing-rate logs summary"),
                "changing_per_log": _report(ds, "figures/changing_rate_logs.png", "per_log.rst", "every changing-rate log")}
    if "long" in exps:
        out |= {"long": _report(ds, "tables/long_term.csv", "long_term.rst", "long-term table"),
                "fig8": _report(ds, "figures/fig8_long_term.png", "fig8.rst", "Fig. 8"),
                "long_summary": _report(ds, "tables/long_term_summary.csv", "across_logs.rst", "long-term logs summary"),
                "long_per_log": _report(ds, "figures/long_term_logs.png", "per_log.rst", "every long log")}
    return out


def experiment_inputs(ds):
    """Every filtered run, as <experiment>__<source> (lists in log order), and for the R/q
    sweep the Table 2 log and the ARIMA model."""
    inp = {f"{e}__{s}": paths for e in available_experiments(ds) for s, paths in filtered(ds, e).items()}
    if "constant" in available_experiments(ds):
        inp |= {"constant_log": f"results/{ds}/ingest/{constant_rate_log(ds)}.npz",
                "arima": output_of("arima_model", ds, "model")[0]}
    return inp


def experiment_params(ds, experiment):
    runs = experiment_runs(ds, experiment)
    logs = [run_log(ds, r) for r in runs]
    return {"rate_dps": LOGS[ds][logs[0]]["rate_dps"], "logs": logs,
            "rates_dps": [LOGS[ds][i]["rate_dps"] for i in logs], **config["experiments"]}


for _ds in [ds for ds in MANIFESTS if available_experiments(ds)]:

    rule:
        name:
            f"experiments_{rule_id(_ds)}"
        input:
            **experiment_inputs(_ds),
            code=code("scripts/experiments.py"),
        output:
            **experiment_outputs(_ds),
        params:
            exp={e: experiment_params(_ds, e) for e in available_experiments(_ds)},
            sources=model_sources(_ds),
        threads: 1
        priority: PRIORITY["analyses"]
        resources:
            mem_mb=4000,
            runtime=40,
        conda:
            "../envs/gyroakf.yaml"
        log:
            f"logs/{_ds}/experiments.log",
        benchmark:
            f"benchmarks/results/{_ds}/experiments.tsv"
        script:
            "../../scripts/experiments.py"
