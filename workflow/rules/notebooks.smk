# Stage 7: the notebooks a researcher opens, executed headless and saved with their outputs
# (results/<ds>/notebooks/). They recompute from the ingested logs and the models with the
# package's functions; the same files open by hand with `jupyter lab notebooks/`. One job
# per dataset runs its notebooks one after another in one kernel: a kernel start and its
# imports cost more than most notebooks (two jobs per dataset, the models' notebooks apart
# from the experiments', took 2.6 s more CPU per dataset: measured). The price: the models'
# notebooks wait for the filters too, a filter setting reruns all of a dataset's notebooks
# (about 6 s), and with one dataset the job may be a run's last, on one core. Each input
# function lists what its notebook reads, so the executed copies depend on nothing else.


def variance_notebook_inputs(ds):
    return {"logs": ingested(ds, "constant"), "table1": output_of("table1", ds, "csv"),
            "model": output_of("variance_model", ds, "model"),
            "orders": output_of("variance_model", ds, "orders")}


def time_series_notebook_inputs(ds):
    return {"logs": ingested(ds, "constant"), "stationarity": output_of("stationarity", ds),
            "orders": output_of("ar_order_selection", ds), "arima": output_of("arima_model", ds, "model"),
            "fig4": output_of("fig4", ds)}


def filtering_notebook_inputs(ds):
    exps = available_experiments(ds)
    inp = {"constant": f"results/{ds}/ingest/{constant_rate_log(ds)}.npz",
           "table1": output_of("table1", ds, "csv"), "arima": output_of("arima_model", ds, "model"),
           "variance": output_of("variance_model", ds, "model"),
           "table2": experiment_output(ds, "table2"), "needed": experiment_output(ds, "sensitivity_needed"),
           "baselines": output_of("baselines", ds, "table"),
           "tradeoff": output_of("tradeoff", ds, "table"), "lag_budget": output_of("tradeoff", ds, "budget"),
           "tradeoff_verdicts": output_of("tradeoff", ds, "verdicts")}
    if "changing" in exps:
        inp |= {"changing_log": f"results/{ds}/ingest/{experiment_log(ds, 'changing')}.npz",
                "changing": experiment_output(ds, "changing")}
    if "long" in exps:
        inp["long"] = experiment_output(ds, "long")
    if "gmwm" in model_sources(ds):
        inp["gmwm_terms"] = output_of("imu_noise", ds, "gmwm_terms")
    return inp


def allan_notebook_inputs(ds):
    inp = {k: output_of("imu_noise", ds, k) for k in rules.imu_noise.output.keys()
           if k not in ("fig", "primary")}
    if "long" in available_experiments(ds):
        inp |= {s: allan_path(ds, experiment_log(ds, "long"), s) for s in allan_series_names(ds)}
        inp["ratios"] = output_of(f"allan_{rule_id(ds)}", ds, "ratios")
    return inp


NOTEBOOKS = {"01_variance_model": variance_notebook_inputs,
             "02_time_series_model": time_series_notebook_inputs,
             "03_filtering_experiments": filtering_notebook_inputs,
             "04_allan_deviation": allan_notebook_inputs}


def notebook_names(ds):
    """The dataset's notebooks: the models' and the filtering one need constant-rate logs (they
    recompute Table 1 and the ARIMA model from them), the Allan one a characterised log."""
    names = ["01_variance_model", "02_time_series_model"] if log_ids(ds, "constant") else []
    names += ["03_filtering_experiments"] if "constant" in available_experiments(ds) else []
    return names + (["04_allan_deviation"] if imu_log(ds) else [])


def notebook_job_inputs(ds):
    """What each notebook reads, its imports and the notebook itself, by <notebook>__<key>."""
    names = notebook_names(ds)
    inp = {f"{n}__{k}": v for n in names for k, v in NOTEBOOKS[n](ds).items()}
    return inp | {f"{n}__code": code(f"notebooks/{n}.ipynb") for n in names} | {
        f"{n}__notebook": f"notebooks/{n}.ipynb" for n in names}


for _ds in MANIFESTS:

    rule:
        name:
            f"notebooks_{rule_id(_ds)}"
        input:
            **notebook_job_inputs(_ds),
            code=code("scripts/notebooks.py"),
        output:
            notebook_outputs(_ds),
        params:
            dataset=_ds,
            notebooks=[f"notebooks/{n}.ipynb" for n in notebook_names(_ds)],
        threads: 1
        resources:
            mem_mb=2000,
            runtime=10,
        conda:
            "../envs/gyroakf.yaml"
        log:
            f"logs/{_ds}/notebooks.log",
        benchmark:
            f"benchmarks/results/{_ds}/notebooks.tsv"
        script:
            "../../scripts/notebooks.py"
