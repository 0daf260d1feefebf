"""Experiments: the paper's (Table 2, Figs. 5-9), the trade-off, Monte Carlo, the figures.

The paper's experiments as stage functions (Table 2, Figs. 5-9), the measures shared by raw
and filtered series, the noise-versus-lag trade-off, bootstrap intervals, Monte Carlo
replicates, the noise characterisation of a static log, and the figures.

Start here:

- :func:`gyroakf.experiments.characterize.characterize`: the noise terms and Kalibr values of a
  static log, every axis.
- :func:`gyroakf.experiments.metrics.estimate_lag`: the delay of a filtered series behind its
  reference.
- :func:`gyroakf.experiments.plotting.paper_against_ours`: the paper's ratios beside the run's,
  with intervals.

Modules, each with its public functions:

bootstrap
    Moving-block bootstrap intervals for variance ratios of measured series.
    Public: flat_top, autocovariance, block_length, variances, ratio_intervals, percentile
characterize
    Noise characterisation of a static (or constant-rate) log, one or three axes, as
    allan_variance_ros / imu_utils do it: overlapping ADEV with EDF intervals, the IEEE 952
    graphical reading, the joint fit with bootstrap intervals, and Kalibr's numbers; beside
    them the Haar wavelet variance and the GMWM noise model (:mod:`gyroakf.noise.gmwm`).
    Public: series_noise, characterize, accel_noise, accel_gmwm, warm_up, imu_noise, short_record_notes,
    resolved_processes, series_gmwm, robust_comparison, records_fits, records_tables,
    records_notes, records_summary, gmwm_notes, robust_table, terms_table,
    adev_table, wavelet_table, gmwm_terms_table, gmwm_selection_table, comparison_table,
    slope_line, outputs
dynamic_allan
    The dynamic Allan deviation of each axis of a static log and its stationarity verdict
    (:mod:`gyroakf.noise.dynamic_allan`), as ``gyroakf characterize`` and the IMU stage write
    them.
    Public: series_dynamic, by_record, tested, dynamic_table, stationarity_table, stationary_part, notes,
    outputs
kernels
    The compiled kernels every run needs compiled (or loaded) into numba's cache ahead of
    use, as ``gyroakf compile`` and ``make``'s install step run it.
    Public: compile_kernels
metrics
    Metrics shared by raw and filtered series, so both are measured the same way.
    Public: error_variance, variance_variants, estimate_lag, lag_costs, shift,
    error_decomposition, filter_status, across_logs
montecarlo
    Monte Carlo replicates of the simulated dataset: are the reported ratios more than
    noise?
    Public: replicate, summarise
paper_runs
    The paper's experiments as stage functions: constant rate and long term (Table 2, Figs.
    5 and 8), changing rate (Figs. 6-7) and the Allan analysis of the long runs (Fig. 9).
    Public: ratios, constant_rate, changing_rate, summary, adev_ratios,
    allan_analysis
planning
    How long to record, from a short log: for each axis the record length at which its noise
    density N, bias instability B and random walk K (Kalibr's two keys among them) are read
    to a stated precision (:mod:`gyroakf.noise.record_plan`), planned from the terms the log
    shows.
    Public: model_terms, plan_table, plan_lines
plotting
    One figure style for every figure, and the paper's figures as functions.
    Public: figure, fig1_variance_model, fig4_residual_variance, envelope, filtered_series,
    changing_rate, changing_rate_error, per_log, sensitivity, fig9_allan, baselines,
    tradeoff, monte_carlo, paper_against_ours, allan_slopes, wavelet_variance,
    dynamic_allan
repeatability
    The turn-on bias repeatability of several records of one sensor (nights of static logs):
    each record's mean against what the in-run noise alone gives it, as a table and a
    sentence.
    Public: bias_rows, bias_notes
thermal
    The thermal bias of a static log: each axis's bias against the sensor's temperature
    (:mod:`gyroakf.noise.temperature`), its table and figure, and how removing it changes
    the noise terms and Kalibr's values.
    Public: fit_axes, compensated, temperature_table, temperature_figure, compensation_table
tradeoff
    The noise-versus-lag trade-off: every filter family swept over its own knob.
    Public: log_grid, knob_grid, setting_label, apply, prepare_runs, measure, sweep,
    eligible, delay, curves, at_equal_lag, frontier_at, mark_frontier, best_within,
    paper_points, lag_budget, verdicts, experiment_intervals, stage
"""
