# Stage 3: differencing, stationarity tests, AR order selection, ARIMA state model, Fig. 4.


def model_inputs(ds):
    if rate_table_logs(ds):
        return [f"results/{ds}/ingest/{i}.npz" for i in rate_table_logs(ds)]
    return [f"results/{ds}/residual/{i}.npz" for i in log_ids(ds, "changing")]


def model_meta(ds):
    """Ids and rates of the :func:`model_logs` (NaN: an aligned residual, at every rate)."""
    ids = model_logs(ds)
    return {"ids": ids, "rates": [LOGS[ds][i]["rate_dps"] if LOGS[ds][i]["kind"] != "changing"
                                  else float("nan") for i in ids]}


rule stationarity:
    input:
        logs=lambda wc: model_inputs(wc.ds),
        code=code("scripts/stationarity.py"),
    output:
        report("results/{ds}/tables/stationarity.csv", caption="../report/stationarity.rst", category="2. Time-series model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "stationarity"}),
    params:
        logs=lambda wc: model_meta(wc.ds),
        alpha=config["timeseries"]["alpha"],
        max_samples=config["timeseries"]["max_test_samples"],
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=2000,
        runtime=30,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/stationarity.log",
    benchmark:
        "benchmarks/results/{ds}/stationarity.tsv"
    script:
        "../../scripts/stationarity.py"


rule ar_order_selection:
    input:
        logs=lambda wc: model_inputs(wc.ds),
        stationarity=rules.stationarity.output[0],
        code=code("scripts/ar_order_selection.py"),
    output:
        report("results/{ds}/tables/ar_order_selection.csv", caption="../report/ar_orders.rst", category="2. Time-series model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "AR order selection"}),
    params:
        logs=lambda wc: model_meta(wc.ds),
        sources=lambda wc: [raw_path(wc.ds, i) for i in model_logs(wc.ds)],  # for messages
        cfg=config["timeseries"],
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/ar_order_selection.log",
    benchmark:
        "benchmarks/results/{ds}/ar_order_selection.tsv"
    script:
        "../../scripts/ar_order_selection.py"


rule arima_model:
    input:
        logs=lambda wc: model_inputs(wc.ds),
        stationarity=rules.stationarity.output[0],
        orders=rules.ar_order_selection.output[0],
        code=code("scripts/arima_model.py"),
    output:
        model="results/{ds}/models/arima_model.json",
        coefficients=report("results/{ds}/tables/ar_coefficients.csv", caption="../report/ar_coefficients.rst", category="2. Time-series model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "AR coefficients"}),
    params:
        logs=lambda wc: model_meta(wc.ds),
        cfg=config["timeseries"],
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=4000,
        runtime=30,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/arima_model.log",
    benchmark:
        "benchmarks/results/{ds}/arima_model.tsv"
    script:
        "../../scripts/arima_model.py"


rule fig4:
    input:
        model=rules.arima_model.output.model,
        table1=rules.table1.output.csv,
        code=code("scripts/fig4.py"),
    output:
        report("results/{ds}/figures/fig4_residual_variance.png", caption="../report/fig4.rst", category="2. Time-series model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 4"}),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/fig4.log",
    benchmark:
        "benchmarks/results/{ds}/fig4.tsv"
    script:
        "../../scripts/fig4.py"
