# Stage 2: per-rate variance (Table 1), the dynamic variance model (Eq. 1), Fig. 1.


rule table1:
    input:
        logs=lambda wc: ingested(wc.ds, "constant"),
        code=code("scripts/table1.py"),
    output:
        csv=report("results/{ds}/tables/table1_variance.csv", caption="../report/table1.rst", category="1. Variance model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Table 1"}),
        md="results/{ds}/tables/table1_variance.md",
    params:
        rates=lambda wc: [LOGS[wc.ds][i]["rate_dps"] for i in log_ids(wc.ds, "constant")],
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=4000,
        runtime=10,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/table1.log",
    script:
        "../../scripts/table1.py"


rule variance_model:
    input:
        table=rules.table1.output.csv,
        code=code("scripts/variance_model.py"),
    output:
        model="results/{ds}/models/variance_model.json",
        orders=report("results/{ds}/tables/variance_order_selection.csv", caption="../report/variance_orders.rst", category="1. Variance model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "order check"}),
    params:
        cfg=config["variance_model"],
        fs_hz=lambda wc: fs(wc.ds),
    threads: 1
    priority: PRIORITY["models"]
    resources:
        mem_mb=1000,
        runtime=5,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/variance_model.log",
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
    script:
        "../../scripts/fig1.py"


rule residual_variance:
    input:
        logs=lambda wc: ingested(wc.ds, "changing"),
        table1=rules.table1.output.csv,
        code=code("scripts/residual_variance.py"),
    output:
        csv=report("results/{ds}/tables/table1_residual.csv", caption="../report/table1_residual.rst", category="1. Variance model", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Table 1 from residuals"}),
    params:
        cfg=lambda wc: MANIFESTS[wc.ds]["residual_variance"],
        logs=lambda wc: log_ids(wc.ds, "changing"),
        fs_hz=lambda wc: fs(wc.ds),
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
    script:
        "../../scripts/residual_variance.py"
