# Stage 5: Allan deviation of raw, KF and A-KF on the long log, IEEE 952 terms, Fig. 9.
# One job per dataset for all series: each series takes about a second, less than a start-up.


rule allan:
    input:
        unpack(allan_inputs),
    output:
        series=expand("results/{{ds}}/allan/{series}.json", series=allan_series_names()),
        adev="results/{ds}/tables/allan_deviation.csv",
        terms=report("results/{ds}/tables/allan_noise_terms.csv", caption="../report/allan_terms.rst", category="4. Allan deviation", subcategory="{ds}", labels={"dataset": "{ds}", "item": "noise terms"}),
        ratios=report("results/{ds}/tables/allan_ratios.csv", caption="../report/allan_ratios.rst", category="4. Allan deviation", subcategory="{ds}", labels={"dataset": "{ds}", "item": "ADEV ratios"}),
        fig=report("results/{ds}/figures/fig9_allan_deviation.png", caption="../report/fig9.rst", category="4. Allan deviation", subcategory="{ds}", labels={"dataset": "{ds}", "item": "Fig. 9"}),
    params:
        allan=config["allan"],
        fs_hz=lambda wc: fs(wc.ds),
        burn_in_s=config["experiments"]["burn_in_s"],
        series={s: allan_series_source(s) for s in allan_series_names()},
    threads: 1
    resources:
        mem_mb=4000,
        runtime=60,
    conda:
        "../envs/gyroakf.yaml"
    log:
        "logs/{ds}/allan.log",
    benchmark:
        "benchmarks/results/{ds}/allan.tsv"
    script:
        "../../scripts/allan.py"
