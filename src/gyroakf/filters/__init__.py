"""Filters: the KF and A-KF (Eq. 5-8), the GMWM-model filter and the baselines.

The KF and A-KF of the paper (Eq. 5-8), the same filters with a GMWM noise model as state
model, and the baselines run on the same experiments (Sage-Husa, IAE, variational Bayes, the
RTS smoother, low-pass filters, the A-KF with maximum-likelihood noise). Every compiled
filter calls the per-sample steps of ``steps``.

Start here:

- :func:`gyroakf.filters.kalman.kf_and_akf`: the paper's KF and A-KF (Eq. 5-8) on a log.
- :func:`gyroakf.filters.sage_husa.sage_husa`: an adaptive-R baseline on the same state model.
- :func:`gyroakf.filters.lowpass.first_order_lowpass`: the plain low-pass filter of a given lag.

Modules, each with its public functions:

gmwm_kf
    A Kalman filter whose state model is a fitted GMWM noise model (model source 'gmwm').
    Public: state_model, gmwm_filter_core, run_gmwm_filter, gmwm_spec
iae
    Innovation-based adaptive estimation of R (IAE, Mohamed & Schwarz 1999): R_k from the
    mean squared innovation of a sliding window. Compiled like :mod:`gyroakf.filters.kalman`
    (state model there, the per-sample steps in :mod:`gyroakf.filters.steps`); units deg/s
    and (deg/s)^2.
    Public: innovation_adaptive
kalman
    Kalman filter with the ARIMA state model: the paper's KF and A-KF (Eq. 5-8).
    Public: kf_core, run_filter, run_model, kf_and_akf, scaled, state_sizes,
    companion_sizes, model_dict, filter_model
lowpass
    Causal low-pass baselines (first-order IIR, moving average) and their ramp lags, so that
    the A-KF can be compared with a plain low-pass filter of the same lag.
    Public: first_order_lowpass, second_order_lowpass, moving_average,
    lowpass_alpha_for_lag, moving_average_for_lag
mle
    Maximum likelihood of the noise parameters q and R(w) from the Kalman filter's
    innovations (prediction-error decomposition), on the state model of
    :mod:`gyroakf.filters.kalman`.
    Public: loglik_core, kf_loglik, central_hessian, mle_noise
rts
    Rauch-Tung-Striebel fixed-interval smoother: the offline (non-causal) bound.
    Public: rts_core, rts_smoother
sage_husa
    Sage-Husa adaptive-R Kalman filter: R_k a fading-memory mean of bias-corrected squared
    innovations. Compiled like :mod:`gyroakf.filters.kalman` (state model there, the
    per-sample steps in :mod:`gyroakf.filters.steps`); units deg/s and (deg/s)^2.
    Public: sage_husa
steps
    The per-sample steps that every compiled filter of the package calls, and the arrays
    they start from: the predict and update of the companion-form state (the recursion of
    :mod:`gyroakf.filters.kalman`), the step at a held gain once P is at its steady state,
    and R_k (fixed, per sample, or V(w) at the previous estimate, floored); the same on
    tuples, held in registers, for the small state sizes.
    Public: predict_step, state_update, update_step, at_steady_state, steady_step, r_at,
    loop_state, store_matrix, update_and_record, packed_index, gain_terms, shifted_state,
    next_prediction, lagged_step, packed_at_steady_state, held_step, store_packed,
    initial_state, prepare, r_array, p_history
vb
    Variational-Bayes adaptive Kalman filter (Särkkä & Nummenmaa 2009): an inverse-gamma
    posterior of R_k updated by fixed-point iterations. Compiled like
    :mod:`gyroakf.filters.kalman` (state model there, the per-sample steps in
    :mod:`gyroakf.filters.steps`); units deg/s and (deg/s)^2.
    Public: vb_adaptive
"""
