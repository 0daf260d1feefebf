"""Noise models: V(w) (Table 1, Eq. 1), ARIMA (Eq. 2-4, 9-10), Allan/IEEE 952, GMWM, Kalibr.

Noise models of the gyro's random error: the per-rate variance and the dynamic variance
model V(w) (Table 1, Eq. 1), the ARIMA state model (Eq. 2-4, 9-10), the Allan deviation with
the IEEE 952 terms and their joint fit, the dynamic Allan deviation and the stationarity
of the noise, the wavelet variance (classical and robust) and GMWM,
and Kalibr's numbers
from them.

Start here:

- :func:`gyroakf.noise.variance.fit_variance_model`: the dynamic variance model V(w) (Eq. 1)
  from Table 1's variances.
- :func:`gyroakf.noise.timeseries.arima_model`: the ARIMA state model (Eq. 2-4) of a static log.
- :func:`gyroakf.noise.allan.adev`: the Allan deviation with its confidence intervals.
- :func:`gyroakf.noise.ieee952.noise_terms`: the IEEE 952 noise terms (N, K, B, ...) read off an
  Allan deviation.
- :func:`gyroakf.noise.wavelet.haar_wv`: the Haar wavelet variance that the GMWM fits.

Modules, each with its public functions:

allan
    Overlapping Allan deviation of rate data, with Greenhall's equivalent degrees of freedom
    and its confidence intervals.
    Public: log_taus, local_slope, alpha_from_slope, oadev, edf_greenhall,
    deviation_interval, adev, tau_mask, taus_in_ranges, mean_ratio
allan_fit
    The joint fit of the IEEE 952 Allan-variance model to a whole ADEV curve, with bootstrap
    intervals.
    Public: synthesize, psd_model, allan_response, avar_correlation, avar_draws,
    normal_draws, mean_increment_covariance, fit_noise_terms
dynamic_allan
    Dynamic Allan deviation (Galleani and Tavella's DAVAR): the overlapping ADEV of a window
    that slides over the record, and from it a test of whether the record's noise is
    stationary.
    Public: windows, dynamic_adev, kolmogorov_sf, cusum_split, stationarity
gmwm
    Generalized Method of Wavelet Moments (Guerrier, Skaloud, Stebler, Victoria-Feser, JASA
    2013): the parameters theta of a sum of processes (WN, QN, RW, DR and one or more GM)
    are those whose closed-form Haar WV (:mod:`gyroakf.noise.wavelet`) is nearest the
    empirical one.
    Public: parse_model, model_name, candidates, components, model_wv, model_adev, natural, guess,
    fast_weights, fit, jacobian, optimism, delta_sd, describe, rank, select,
    missing_processes, simulate, wv_of, replicate_wv, wv_covariance, bootstrap,
    ieee952_equivalents, interval, terms_rows, series_gmwm
gmwm_nested
    Candidates of the GMWM selection whose fit has a vanished process: such a fit is, to the
    data, the nested smaller model (the sum without that process), and is ranked as that
    model, not as a rival of it.
    Public: vanished, nested_fits
gmwm_search
    The GMWM's search, compiled: the processes' Haar WV and its Jacobian in the transformed
    parameters (:mod:`gyroakf.noise.gmwm`) in one pass, and a bounded Levenberg-Marquardt
    minimisation of the weighted distance to the empirical WV.
    Public: kinds_of, wv_and_jacobian, levenberg_marquardt
ieee952
    The IEEE Std 952 noise terms read off an Allan deviation curve, one fixed-slope line
    each.
    Public: noise_terms, fit_terms_for
kalibr
    Kalibr / allan_variance_ros ``imu.yaml`` from the IEEE 952 noise terms.
    Public: default_band, noise_density_rps_rthz, random_walk_rps2_rthz, to_kalibr, upper_bound,
    pick_term, bounding_model, band_taus, gmwm_term, gmwm_bound, kalibr_table, imu_yaml
record_plan
    How long to record: the record length at which each IEEE 952 term is read to a stated
    precision, from the terms a shorter record shows.
    Public: shares, reading_tau, relative_half_width, edf_needed, record_samples, plan_term
robust_wv
    Robust Haar wavelet variance: a Huber-type M-estimator of each scale's variance from the
    wavelet coefficients (the robust GMWM of Guerrier, Molinari, Victoria-Feser and
    co-authors; the ``gmwm`` package's ``robust = TRUE``, efficiency 0.6 by default).
    Public: efficiency_of, tuning_constant, UndefinedScale, robust_haar_wv
records
    Several records of one sensor: one wavelet variance and one Allan variance pooled over
    them, whether the records agree, and the turn-on bias repeatability.
    Public: as_records, as_input, pool_wv, record_wv, pool_adev, replica_edf, agreement,
    holm, mean_variance, bias_repeatability
sensors
    The sensors of an IMU (gyroscope, accelerometer) and the units their IEEE 952 terms are
    reported in.
    Public: relabel, rename_arrays
temperature
    The bias of a static log against its temperature: a polynomial fit whose intervals
    respect the sensor's coloured noise, the choice of its order, and its removal.
    Public: temperature_unit, to_degc, block_means, design, noise_draws, residual_basis,
    noise_model, coefficient_draws, select_order, fit_bias_temperature, thermal_bias,
    compensate
timeseries
    Differencing, stationarity tests, AR order selection and the ARIMA state model.
    Public: adf_test, mackinnon_p, kpss_test, stationarity_tests, choose_d, overall_d,
    resolve_d, resolve_order, time_series_model, paper_model, lagged, ols_nested,
    pooled_design, fit_ar, select_order, expand_arima, companion, ar_roots, residuals,
    autocorrelation, lag1_autocorrelation, partial_autocorrelation, best_order, implied,
    arima_model
variance
    Per-rate output variance (Table 1) and the dynamic variance model (Eq. 1 / Eq. 8).
    Public: log_stats, pooled_stats, table1, variance_model, fit_variance_model,
    coefficients_per_dps, evaluate, negative_ranges, order_selection, warn_if_floored,
    choose_order, binned_residual_variance, motion_residual_variance, resolve_order,
    variance_interval, effective_dof
wavelet
    Haar wavelet variance (MODWT) of rate samples and the closed-form Haar WV of the
    processes of a MEMS gyro's error (Percival & Walden 2000, ch. 8; Guerrier et al., JASA
    2013).
    Public: default_levels, haar_wv, wn_wv, qn_wv, rw_wv, dr_wv, unit_wv, gm_wv,
    wv_from_autocovariance
"""
