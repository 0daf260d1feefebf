# Stage 5: Allan deviation of raw, KF and A-KF on the long log, IEEE 952 terms, Fig. 9.


rule allan_series:
    input:
        unpack(lambda wc: allan_input(wc.ds, wc.log, wc.series)),
        code=code("scripts/allan_series.py"),
    output:
        "results/{ds}/allan/{log}/{series}.json",
    params:
        allan=config["allan"],
        fs_hz=lambda wc: fs(wc.ds),
        burn_in_s=config["experiments"]["burn_in_s"],
        column=lambda wc: "raw" if wc.series == "raw" else wc.series.split("_", 1)[1],
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/allan/{log}/{series}.log",
    benchmark:
        "benchmarks/results/{ds}/allan_{log}_{series}.tsv"
    script:
        "../../scripts/allan_series.py"


rule allan_report:
    input:
        unpack(allan_report_inputs),
        code=code("scripts/allan_report.py"),
    output:
        adev="results/{ds}/tables/allan_deviation.csv",
        terms=report("results/{ds}/tables/allan_noise_terms.csv", caption="../report/allan_terms.rst", category="4. Allan deviation", subcategory="{ds}", labels={"dataset": "{ds}", "item": "noise terms"}),
        ratios=report("results/{ds}/tables/allan_ratios.csv", caption="../report/allan_ratios.rst", category="4. Allan deviation", subcategory="{ds}", labels={"dataset": "{ds}", "item": "ADEV ratios"}),
        fig=report("results/{ds}/figures/fig9_allan_deviation.png", caption="../report/fig9.rst", category="4. Allan deviation", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 9"}),
    params:
        allan=config["allan"],
        series=allan_series_names(),
        logs=lambda wc: log_ids(wc.ds, "long"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/allan_report.log",
    script:
        "../../scripts/allan_report.py"
