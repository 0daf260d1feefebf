# Stage 7: the notebooks a researcher opens, executed headless and saved with their outputs
# (results/<ds>/notebooks/). They recompute from the ingested logs and the models with the
# package's functions; the same files open by hand with `jupyter lab notebooks/`. Two jobs
# per dataset, each running its notebooks one after another in one kernel (a kernel start
# costs more than most notebooks): the models' notebooks as soon as the models exist, the
# experiments' after the filters. Each input function lists what its notebook reads, so the
# executed copies depend on nothing else.


def variance_notebook_inputs(ds):
    r = f"results/{ds}"
    return {"logs": ingested(ds, "constant"), "table1": f"{r}/tables/table1_variance.csv",
            "model": f"{r}/models/variance_model.json",
            "orders": f"{r}/tables/variance_order_selection.csv"}


def time_series_notebook_inputs(ds):
    r = f"results/{ds}"
    return {"logs": ingested(ds, "constant"), "stationarity": f"{r}/tables/stationarity.csv",
            "orders": f"{r}/tables/ar_order_selection.csv", "arima": f"{r}/models/arima_model.json",
            "fig4": f"{r}/figures/fig4_residual_variance.png"}


def filtering_notebook_inputs(ds):
    r, exps = f"results/{ds}", available_experiments(ds)
    inp = {"constant": f"{r}/ingest/{constant_rate_log(ds)}.npz",
           "table1": f"{r}/tables/table1_variance.csv", "arima": f"{r}/models/arima_model.json",
           "variance": f"{r}/models/variance_model.json",
           "table2": f"{r}/tables/table2_constant_rate.csv", "needed": f"{r}/tables/sensitivity_needed.csv",
           "baselines": f"{r}/tables/baselines.csv"}
    if "changing" in exps:
        inp |= {"changing_log": f"{r}/ingest/{experiment_log(ds, 'changing')}.npz",
                "changing": f"{r}/tables/changing_rate.csv"}
    if "long" in exps:
        inp["long"] = f"{r}/tables/long_term.csv"
    return inp


def allan_notebook_inputs(ds):
    r = f"results/{ds}"
    inp = {k: v.format(ds=ds) for k, v in rules.imu_noise.output.items() if k != "fig"}
    if "long" in available_experiments(ds):
        inp |= {s: allan_path(ds, experiment_log(ds, "long"), s) for s in allan_series_names()}
        inp["ratios"] = f"{r}/tables/allan_ratios.csv"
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
