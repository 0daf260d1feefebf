# Stage 7: the notebooks a researcher opens, executed headless and saved with their outputs
# (results/<ds>/notebooks/). They recompute from the ingested logs and the models with the
# package's functions; the same files open by hand with `jupyter lab notebooks/`. Each rule
# lists what its notebook reads, so the executed copy depends on nothing else.


rule notebook_variance_model:
    input:
        logs=lambda wc: ingested(wc.ds, "constant"),
        table1="results/{ds}/tables/table1_variance.csv",
        model="results/{ds}/models/variance_model.json",
        orders="results/{ds}/tables/variance_order_selection.csv",
        code=code("notebooks/01_variance_model.ipynb"),
    output:
        touch("results/{ds}/notebooks/01_variance_model.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/01_variance_model.ipynb",
    notebook:
        "../../notebooks/01_variance_model.ipynb"


rule notebook_time_series_model:
    input:
        logs=lambda wc: ingested(wc.ds, "constant"),
        stationarity="results/{ds}/tables/stationarity.csv",
        orders="results/{ds}/tables/ar_order_selection.csv",
        arima="results/{ds}/models/arima_model.json",
        fig4="results/{ds}/figures/fig4_residual_variance.png",
        code=code("notebooks/02_time_series_model.ipynb"),
    output:
        touch("results/{ds}/notebooks/02_time_series_model.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/02_time_series_model.ipynb",
    notebook:
        "../../notebooks/02_time_series_model.ipynb"


rule notebook_filtering:
    input:
        unpack(filtering_notebook_inputs),
        code=code("notebooks/03_filtering_experiments.ipynb"),
    output:
        touch("results/{ds}/notebooks/03_filtering_experiments.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/03_filtering_experiments.ipynb",
    notebook:
        "../../notebooks/03_filtering_experiments.ipynb"


rule notebook_allan:
    input:
        unpack(allan_notebook_inputs),
        code=code("notebooks/04_allan_deviation.ipynb"),
    output:
        touch("results/{ds}/notebooks/04_allan_deviation.done"),
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    localrule: True
    conda:
        "../envs/gyroakf.yaml"
    log:
        notebook="results/{ds}/notebooks/04_allan_deviation.ipynb",
    notebook:
        "../../notebooks/04_allan_deviation.ipynb"
