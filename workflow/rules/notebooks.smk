# Stage 7: the notebooks a researcher opens, executed headless and saved with their outputs
# (results/<ds>/notebooks/). They recompute from the ingested logs and the models with the
# package's functions; the same files open by hand with `jupyter lab notebooks/`. Two jobs
# per dataset, each running its notebooks one after another in one kernel (a kernel start
# costs more than most notebooks): the models' notebooks as soon as the models exist, the
# experiments' after the filters. One job of all four would save a kernel start, but as a
# run's last job it leaves a core idle for about as long (measured), and a filter setting
# would rerun all four. Each input function lists what its notebook reads, so the executed
# copies depend on nothing else.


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
           "baselines": output_of("baselines", ds, "table")}
    if "changing" in exps:
        inp |= {"changing_log": f"results/{ds}/ingest/{experiment_log(ds, 'changing')}.npz",
                "changing": experiment_output(ds, "changing")}
    if "long" in exps:
        inp["long"] = experiment_output(ds, "long")
    return inp


def allan_notebook_inputs(ds):
    inp = {k: output_of("imu_noise", ds, k) for k in rules.imu_noise.output.keys()
           if k not in ("fig", "primary")}
    if "long" in available_experiments(ds):
        inp |= {s: allan_path(ds, experiment_log(ds, "long"), s) for s in allan_series_names()}
        inp["ratios"] = output_of(f"allan_{rule_id(ds)}", ds, "ratios")
    return inp


NOTEBOOKS = {"01_variance_model": variance_notebook_inputs,
             "02_time_series_model": time_series_notebook_inputs,
             "03_filtering_experiments": filtering_notebook_inputs,
             "04_allan_deviation": allan_notebook_inputs}


def notebook_parts(ds):
    """The notebooks of each job: the filtering one needs the constant-rate experiment, the
    Allan one a characterised log."""
    experiments = ["03_filtering_experiments"] if "constant" in available_experiments(ds) else []
    experiments += ["04_allan_deviation"] if imu_log(ds) else []
    parts = {"models": ["01_variance_model", "02_time_series_model"], "experiments": experiments}
    return {k: v for k, v in parts.items() if v}


def notebook_job_inputs(ds, names):
    """What each notebook reads, its imports and the notebook itself, by <notebook>__<key>."""
    inp = {f"{n}__{k}": v for n in names for k, v in NOTEBOOKS[n](ds).items()}
    return inp | {f"{n}__code": code(f"notebooks/{n}.ipynb") for n in names} | {
        f"{n}__notebook": f"notebooks/{n}.ipynb" for n in names}


for _ds in MANIFESTS:
    for _part, _names in notebook_parts(_ds).items():

        rule:
            name:
                f"notebooks_{_part}_{rule_id(_ds)}"
            input:
                **notebook_job_inputs(_ds, _names),
                code=code("scripts/notebooks.py"),
            output:
                [f"results/{_ds}/notebooks/{n}.ipynb" for n in _names],
            params:
                dataset=_ds,
                notebooks=[f"notebooks/{n}.ipynb" for n in _names],
            threads: 1
            resources:
                mem_mb=2000,
                runtime=10,
            conda:
                "../envs/gyroakf.yaml"
            log:
                f"logs/{_ds}/notebooks_{_part}.log",
            script:
                "../../scripts/notebooks.py"
