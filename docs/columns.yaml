# The columns of every table the pipeline writes, by file name (results/<dataset>/tables/
# and results/hypotheses.csv). docs/outputs.md lists them with the units their names carry;
# tests/test_docs.py checks them against the headers of the tiny workflow run's tables.
allan_deviation.csv: [log, series, tau_s, adev_dph, lo_dph, hi_dph, edf]
allan_noise_terms.csv: [log, series, method, term, value, lo, hi, points, unit, tau_lo_s, tau_hi_s,
  status, fitted]
allan_ratios.csv: [log, model_source, tau_lo_s, tau_hi_s, covered_lo_s, covered_hi_s,
  akf_over_kf_adev]
ar_coefficients.csv: [scope, rate_dps, d, n, lag, phi, se, sigma2, min_root_modulus, ar_stationary,
  diff_lag1_autocorr]
ar_order_selection.csv: [scope, rate_dps, d, n, nobs, sigma2, aic, bic, best_aic, best_bic]
baselines.csv: [model_source, filter, akf_lag_samples, logs, constant_var_ratio, long_var_ratio,
  changing_err_var_ratio, changing_lag_ms, changing_noise_var, status]
calibration.csv: [log, kind, file, t_start_s, t_end_s, bias_dps, bias_se_dps, scale, scale_se, sign,
  delay_ms, delay_se_ms, hold_delay_ms, delay_at_limit, max_delay_ms, residual_var_dps2, n,
  hac_lags, ref_span_dps, applied]
changing_rate.csv: [log, model_source, series, err_var, err_mse, lag_samples, lag_ms, lag_err_var,
  bias, noise_var, lag_removed_mse, lag_share, bias_share, noise_share, err_var_over_raw,
  lag_removed_over_raw, status, burn_in_s, n]
changing_rate_summary.csv: [model_source, series, ratio, logs, mean, min, max]
data_quality.csv: [log, kind, file, t_start_s, t_end_s, n, duration_s, logged_rate_hz, hold_samples,
  hold_phase, hold_off_grid, effective_rate_hz, quantisation_step_dps, quantisation_over_sd, gaps,
  samples_missing_in_gaps, dropped_by_window, spikes, spikes_removed, decimated, modelled_rate_hz]
forensic.csv: [number, label, experiment, filter, printed, target, kind, candidate, value,
  value_over_target, matches, theta, r_mean_dps2, r_method_dps2, r_factor, q_equiv_dps2, plausible,
  reach_lo, reach_hi]
gmwm_robust_comparison.csv: [axis, process, parameter, value, lo, hi, other, ratio, within, other_wv]
gmwm_selection.csv: [axis, model, n_params, objective, optimism, wvic, delta_wvic, delta_sd, tie, values,
  selected, nested]
gmwm_terms.csv: [axis, process, parameter, value, lo, hi, unit, max_share]
hypotheses.csv: [dataset, hypothesis, number, label, experiment, filter, printed, target, kind,
  candidate, value, value_over_target, matches, theta, r_mean_dps2, r_method_dps2, r_factor,
  q_equiv_dps2, plausible, reach_lo, reach_hi]
imu_allan_deviation.csv: [axis, tau_s, adev_dph, lo_dph, hi_dph, edf]
imu_accel_allan_deviation.csv: [axis, tau_s, adev_ms2, lo_ms2, hi_ms2, edf]
imu_accel_gmwm_terms.csv: [axis, process, parameter, value, lo, hi, unit, max_share]
imu_accel_noise_terms.csv: [axis, method, term, value, lo, hi, points, unit, tau_lo_s, tau_hi_s, status,
  alt_value, alt_lo, alt_hi, alt_unit, fitted]
imu_bias_repeatability.csv: [sensor, axis, record, records, mean, in_run_sd, drift_in_mean, sd, statistic,
  dof, p_value, repeatability, lo, hi, unit]
imu_dynamic_allan.csv: [axis, window_start_s, window_end_s, tau_s, adev, lo, hi]
imu_noise_terms.csv: [axis, method, term, value, lo, hi, points, unit, tau_lo_s, tau_hi_s, status,
  fitted]
imu_gmwm_records.csv: [sensor, axis, record, process, parameter, value, lo, hi, unit]
imu_records_agreement.csv: [sensor, axis, scale, tau_s, records, statistic, dof, p_value, p_adjusted]
imu_stationarity.csv: [axis, verdict, change_s, statistic, p_value, level, tau_s, avar_ratio,
  stationary_from_s, stationary_to_s]
intervals.csv: [log, model_source, experiment, measure, ratio, estimate, lo, hi, level,
  block_samples, raw_block, n, replicas, identical, exceeds_interval]
lag_budget.csv: [budget_ms, best_filter, best_model_source, best_setting, best_lag_ms,
  best_added_lag_ms, best_var_ratio, best_var_ratio_lo, best_var_ratio_hi, paper_filter,
  paper_model_source, paper_lag_ms, paper_added_lag_ms, paper_var_ratio, paper_var_ratio_lo,
  paper_var_ratio_hi, paper_within_budget, paper_over_best, status]
long_term.csv: [log, model_source, metric, rate_dps, n, burn_in_s, raw, kf, akf, kf_over_raw,
  akf_over_raw, akf_over_kf, r_static, r_akf_mean, rate_source]
long_term_summary.csv: [model_source, metric, ratio, logs, mean, min, max]
mle_noise.csv: [parameter, unit, mle, se, moment_based]
monte_carlo.csv: [seed, ar_order, d, variance_order, q, constant_fitted_kf_over_raw,
  constant_fitted_akf_over_raw, constant_fitted_akf_over_kf, changing_fitted_kf_over_raw,
  changing_fitted_akf_over_raw, changing_fitted_akf_over_kf, long_fitted_kf_over_raw,
  long_fitted_akf_over_raw, long_fitted_akf_over_kf, adev_fitted_0.01_1_s, adev_fitted_100_1000_s,
  constant_paper_kf_over_raw, constant_paper_akf_over_raw, constant_paper_akf_over_kf,
  changing_paper_kf_over_raw, changing_paper_akf_over_raw, changing_paper_akf_over_kf,
  long_paper_kf_over_raw, long_paper_akf_over_raw, long_paper_akf_over_kf, adev_paper_0.01_1_s,
  adev_paper_100_1000_s]
monte_carlo_summary.csv: [quantity, replicates, mean, sd, lo, hi, akf_differs_from_kf]
noise_model_comparison.csv: [axis, term, unit, ieee952_value, ieee952_lo, ieee952_hi, fit_value,
  fit_lo, fit_hi, gmwm_value, gmwm_lo, gmwm_hi, gmwm_model]
reproduction.csv: [section, quantity, paper, paper_value, ours, ratio, ours_paper_model,
  ratio_paper_model, explanation, percent]
sensitivity.csv: [model_source, r_over_q, r_dps2, q_dps2, var_ratio]
sensitivity_needed.csv: [model_source, paper_filter, paper_ratio, r_over_q_needed, q_dps2,
  r_needed_dps2]
stationarity.csv: [log_id, rate_dps, d, adf_stat, adf_p, kpss_stat, kpss_p, adf_rejects_unit_root,
  kpss_rejects_stationarity, chosen_d_log, chosen_d_overall]
table1_residual.csv: [rate_dps, ref_mean_dps, n, var_dps2, var_se_dps2, var_unaligned_dps2,
  rate_of_change_share, var_per_ms2_dps2, delay_se_var_dps2, rate_table_var_dps2, rate_table,
  over_rate_table, source]
table1_variance.csv: [rate_dps, n, n_files, mean_dps, var_dps2, source]
table2_constant_rate.csv: [log, model_source, metric, rate_dps, n, burn_in_s, raw, kf, akf,
  kf_over_raw, akf_over_raw, akf_over_kf, r_static, r_akf_mean, rate_source]
tradeoff.csv: [filter, model_source, knob, setting, value, lag_ms, added_lag_ms, var_ratio,
  var_ratio_lo, var_ratio_hi, err_var_ratio, err_var_ratio_lo, err_var_ratio_hi, long_var_ratio,
  long_var_ratio_lo, long_var_ratio_hi, status, paper_point, causal, on_frontier]
tradeoff_verdicts.csv: [filter, model_source, lag_ms, added_lag_ms, var_ratio, var_ratio_lo,
  var_ratio_hi, status, on_frontier, frontier_var_ratio, frontier_filter, over_frontier,
  frontier_in_interval, lowpass1_at_equal_lag, over_lowpass1]
variance_order_selection.csv: [order, rss, loo_rmse, aicc]
wavelet_variance.csv: [axis, scale, tau_s, wv_dps2, lo_dps2, hi_dps2, n_coef]
