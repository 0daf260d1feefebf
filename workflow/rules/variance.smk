# Stage 2: per-rate variance (Table 1), the dynamic variance model (Eq. 1), Fig. 1.


def table1_inputs(wc):
    """The rate-table logs (:func:`rate_table_logs`), or without any the binned residual."""
    if rate_table_logs(wc.ds):
        return {"logs": [f"results/{wc.ds}/ingest/{i}.npz" for i in rate_table_logs(wc.ds)]}
    return {"residual": output_of("residual_variance", wc.ds, "csv")[0]}


rule table1:
    input:
        unpack(table1_inputs),
        code=code("scripts/table1.py"),
    output:
        csv=report("results/{ds}/tables/table1_variance.csv", caption="../report/table1.rst", category="1. Variance model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Table 1"}),
        md="results/{ds}/tables/table1_variance.md",
    params:
        rates=lambda wc: [LOGS[wc.ds][i]["rate_dps"] for i in rate_table_logs(wc.ds)],
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/table1.log",
    benchmark:
        "benchmarks/results/{ds}/table1.tsv"
    script:
        "../../scripts/table1.py"


def variance_table(wc):
    """Table 1 of :func:`variance_source`: the rate table's, or the binned residual's."""
    if variance_source(wc.ds) == "residual":
        if not log_ids(wc.ds, "changing"):
            raise DataError(f"{MANIFESTS[wc.ds]['manifest_path']}: variance_model.source is residual, "
                            "but the dataset has no changing-rate log")
        return output_of("residual_variance", wc.ds, "csv")[0]
    return output_of("table1", wc.ds, "csv")[0]


rule variance_model:
    input:
        table=variance_table,
        code=code("scripts/variance_model.py"),
    output:
        model="results/{ds}/models/variance_model.json",
        orders=report("results/{ds}/tables/variance_order_selection.csv", caption="../report/variance_orders.rst", category="1. Variance model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "order check"}),
    params:
        cfg=config["variance_model"],
        fs_hz=lambda wc: fs(wc.ds),
        source=lambda wc: variance_source(wc.ds),
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/variance_model.log",
    benchmark:
        "benchmarks/results/{ds}/variance_model.tsv"
    localrule: True
    script:
        "../../scripts/variance_model.py"


rule fig1:
    input:
        table=rules.table1.output.csv,
        model=rules.variance_model.output.model,
        code=code("scripts/fig1.py"),
    output:
        report("results/{ds}/figures/fig1_variance_model.png", caption="../report/fig1.rst", category="1. Variance model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 1"}),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/fig1.log",
    benchmark:
        "benchmarks/results/{ds}/fig1.tsv"
    script:
        "../../scripts/fig1.py"


def residual_variance_inputs(wc):
    """The changing-rate logs, and the rate table's Table 1 to compare with (if any)."""
    inp = {"logs": ingested(wc.ds, "changing")}
    return inp | ({"table1": output_of("table1", wc.ds, "csv")[0]} if rate_table_logs(wc.ds) else {})


rule residual_variance:
    input:
        unpack(residual_variance_inputs),
        code=code("scripts/residual_variance.py"),
    output:
        csv=report("results/{ds}/tables/table1_residual.csv", caption="../report/table1_residual.rst", category="1. Variance model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Table 1 from residuals"}),
    params:
        cfg=lambda wc: MANIFESTS[wc.ds]["residual_variance"],
        logs=lambda wc: log_ids(wc.ds, "changing"),
        max_delay_ms=lambda wc: MANIFESTS[wc.ds]["calibration"]["max_delay_ms"],
    threads: 1
    resources:
        mem_mb=2000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/residual_variance.log",
    benchmark:
        "benchmarks/results/{ds}/residual_variance.tsv"
    script:
        "../../scripts/residual_variance.py"


rule aligned_residual:
    input:
        log="results/{ds}/ingest/{log}.npz",
        code=code("scripts/aligned_residual.py"),
    output:
        "results/{ds}/residual/{log}.npz",
    params:
        max_delay_ms=lambda wc: MANIFESTS[wc.ds]["calibration"]["max_delay_ms"],
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=2000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/aligned_residual_{log}.log",
    benchmark:
        "benchmarks/results/{ds}/aligned_residual_{log}.tsv"
    script:
        "../../scripts/aligned_residual.py"
