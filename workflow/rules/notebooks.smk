# Stage 7: the notebooks a researcher opens, executed headless and saved with their outputs.
# They read pipeline outputs only; the executed copies are under results/<ds>/notebooks/.


rule notebook_variance_model:
    input:
        table1="results/{ds}/tables/table1_variance.csv",
        model="results/{ds}/models/variance_model.json",
        orders="results/{ds}/tables/variance_order_selection.csv",
        fig1="results/{ds}/figures/fig1_variance_model.png",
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
        terms="results/{ds}/tables/allan_noise_terms.csv",
        ratios="results/{ds}/tables/allan_ratios.csv",
        fig9="results/{ds}/figures/fig9_allan_deviation.png",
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
