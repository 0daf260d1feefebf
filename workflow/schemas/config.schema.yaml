$schema: "https://json-schema.org/draft/2020-12/schema"
description: Pipeline configuration (config.yaml). Unknown keys are errors.
type: object
additionalProperties: false
required: [datasets]
properties:
  datasets:
    description: manifest paths (relative to the working directory); results go to results/<manifest name>/
    type: array
    minItems: 1
    uniqueItems: true
    items: {type: string}
  data_roots:
    description: named folders that manifests refer to as {name} in data_dir
    type: object
    additionalProperties: {type: string}
    default: {real: ../shared/data/real}
  variance_model:
    description: "the dynamic variance model V(w) of Eq. 1 (gyroakf.noise.variance)"
    type: object
    additionalProperties: false
    default: {}
    properties:
      order:
        description: 'polynomial order of Eq. 1 (paper: 4), or "auto": the order with the least leave-one-out error (AICc shown beside it)'
        oneOf: [{type: integer, minimum: 0, maximum: 8}, {const: auto}]
        default: 4
      max_order_checked: {type: integer, minimum: 1, maximum: 10, default: 6, description: "highest order of the order check (tables/variance_order_selection.csv)"}
      source:
        description: 'Table 1 that V(w) is fitted to: rate_table (the constant-rate logs, else the long logs), residual (the aligned residual of the changing-rate logs, binned by rate) or auto (rate_table when there are constant-rate logs, else residual when there are changing-rate logs)'
        enum: [rate_table, residual, auto]
        default: auto
      floor_dps2: {type: number, exclusiveMinimum: 0, default: 1.0e-4, description: "V(w) is never below this"}
  timeseries:
    description: "the ARIMA state model of Eq. 2-4, 9-10: differencing, stationarity tests, AR order (gyroakf.noise.timeseries)"
    type: object
    additionalProperties: false
    default: {}
    properties:
      d:
        description: difference order; "auto" takes it from the ADF/KPSS tests (paper 1)
        oneOf: [{type: integer, minimum: 0, maximum: 2}, {const: auto}]
        default: 1
      alpha: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.05, description: "level of the ADF and KPSS tests"}
      max_test_samples: {type: integer, minimum: 100, default: 20000, description: "ADF/KPSS use the first this many samples of each log"}
      max_ar_order: {type: integer, minimum: 1, maximum: 30, default: 10, description: "highest AR order the selection fits"}
      ar_order:
        description: '"bic", "aic", or a fixed order (paper: 3)'
        oneOf: [{type: integer, minimum: 1, maximum: 30}, {enum: [aic, bic]}]
        default: bic
  filter:
    description: "the KF and the A-KF of Eq. 5-8 (gyroakf.filters.kalman)"
    type: object
    additionalProperties: false
    default: {}
    properties:
      model_sources:
        type: array
        description: >-
          state models of the KF and A-KF: fitted (this dataset's ARIMA), paper (Eq. 10),
          gmwm (the IMU stage's GMWM noise model and a random-walk rate, gyroakf.filters.gmwm_kf)
        items: {enum: [fitted, paper, gmwm]}
        minItems: 1
        uniqueItems: true
        default: [fitted, paper, gmwm]
      gmwm_rate_q_dps2:
        description: >-
          process noise of the rate in the gmwm state model, (deg/s)^2 per sample; fitted_q =
          the fitted ARIMA model's q (what the paper's filters run with)
        oneOf: [{const: fitted_q}, {type: number, exclusiveMinimum: 0}]
        default: fitted_q
      r_static:
        description: KF measurement noise; "model_at_zero" = V(0) of the variance model
        oneOf: [{const: model_at_zero}, {type: number, exclusiveMinimum: 0}]
        default: model_at_zero
      rate_source:
        description: where the A-KF takes w_k for R_k = V(w_k)
        enum: [estimate, measurement, reference]
        default: estimate
  baselines:
    description: the adaptive filters a reviewer would compare A-KF with
    type: object
    additionalProperties: false
    default: {}
    properties:
      sage_husa_b: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.97, description: "Sage-Husa forgetting factor"}
      iae_window: {type: integer, minimum: 2, default: 100, description: "IAE sliding window of innovations, samples"}
      vb_rho: {type: number, exclusiveMinimum: 0, maximum: 1, default: 0.999, description: "variational-Bayes forgetting of the R posterior per step"}
      vb_iterations: {type: integer, minimum: 1, default: 3, description: "variational-Bayes fixed-point iterations per step"}
      mle_order: {type: integer, minimum: 0, maximum: 6, default: 2, description: "order of R(w) in the likelihood fit (capped at rates - 1)"}
      mle_burn_in: {type: integer, minimum: 0, default: 100, description: "samples at the start of each log left out of the likelihood"}
  monte_carlo:
    description: replicates of a simulated dataset with new seeds (simulated datasets only)
    type: object
    additionalProperties: false
    default: {}
    properties:
      replicates: {type: integer, minimum: 0, default: 50, description: "number of replicates (0: none)"}
      first_seed: {type: integer, default: 1, description: "simulator seed of the first replicate; the others follow it"}
      replicates_per_job: {type: integer, minimum: 1, default: 25, description: "replicates are run in batches of this many, one job each, so that the scheduler can fit them between the other jobs"}
  experiments:
    description: "the paper's experiments: Table 2 and Figs. 5-9 (gyroakf.experiments.paper_runs)"
    type: object
    additionalProperties: false
    default: {}
    properties:
      constant_rate_dps: {type: number, default: 40, description: "the constant-rate log of Table 2 and Fig. 5"}
      burn_in_s: {type: number, minimum: 0, default: 1.0, description: "filter start-up left out of every measure"}
      movmean_window_s: {type: number, exclusiveMinimum: 0, default: 10.0, description: "window of the moving mean that Table 2's third variance is taken about"}
      max_lag_s: {type: number, exclusiveMinimum: 0, default: 2.0, description: "largest lag searched by cross-covariance on the changing-rate run"}
      changing_zoom_s:
        type: array
        items: {type: number}
        minItems: 2
        maxItems: 2
        default: [20.0, 40.0]
        description: "time window (s) of the changing-rate run drawn in Fig. 6's zoom"
      sensitivity:
        description: "the R/q sweep of the KF and the A-KF on the constant-rate log (tables/sensitivity.csv)"
        type: object
        additionalProperties: false
        default: {}
        properties:
          r_over_q_min: {type: number, exclusiveMinimum: 0, default: 0.01, description: "smallest R/q of the sweep"}
          r_over_q_max: {type: number, exclusiveMinimum: 0, default: 10000.0, description: "largest R/q of the sweep"}
          points: {type: integer, minimum: 3, default: 49, description: "R/q values of the sweep, evenly spaced in log"}
  tradeoff:
    description: the noise-versus-lag trade-off of every filter family (gyroakf.experiments.tradeoff, docs/tradeoff.md)
    type: object
    additionalProperties: false
    default: {}
    properties:
      settings: {type: integer, minimum: 8, maximum: 40, default: 8, description: "points of each family's log grid"}
      lowpass_tau_s: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [0.002, 0.5], description: "time constant range of lowpass1 and lowpass2 (each stage)"}
      movmean_window_s: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [0.02, 1.0], description: "moving-average window range (whole samples, at least 2; widened at low sample rates to give 'settings' windows)"}
      iae_window_s: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [0.2, 20.0], description: "IAE window range"}
      r_over_q: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [0.01, 10000.0], description: "R/q range of the KF and the RTS smoother"}
      akf_scale: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2, default: [0.01, 100.0], description: "range of the scale s of the A-KF's R_k = s V(w_k)"}
      sage_husa_one_minus_b: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 2, maxItems: 2, default: [0.0001, 0.3], description: "range of 1 - b, Sage-Husa's forgetting"}
      vb_one_minus_rho: {type: array, items: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1}, minItems: 2, maxItems: 2, default: [0.00001, 0.1], description: "range of 1 - rho, the VB filter's forgetting"}
      budgets_ms: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 1, default: [5, 10, 20, 50, 100], description: "lag budgets of tables/lag_budget.csv"}
      max_samples: {type: integer, minimum: 1000, default: 30000, description: "the sweep uses the first this many samples of the constant-rate and the long log (bounds the stage's time; the changing-rate log is used whole, and the intervals table uses every log whole)"}
      bootstrap_replicas: {type: integer, minimum: 0, default: 200, description: "moving-block bootstrap replicas of every interval (0: none)"}
      level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.9, description: "coverage of the intervals"}
      seed: {type: integer, default: 1, description: "seed of the bootstrap's random generator"}
  hypotheses:
    description: the forensic table of the paper's filtered numbers under each simulated sensor hypothesis (gyroakf.report.forensic)
    type: object
    additionalProperties: false
    default: {}
    properties:
      tolerance: {type: number, exclusiveMinimum: 0, default: 0.1, description: "a value matches a printed number within this relative difference"}
      points: {type: integer, minimum: 3, default: 13, description: "log grid of the parameter search (range: experiments.sensitivity r_over_q_min..max times q), refined by Brent's method"}
  allan:
    description: "Allan deviation and the IEEE 952 noise terms (gyroakf.noise.allan, gyroakf.noise.allan_fit)"
    type: object
    additionalProperties: false
    default: {}
    properties:
      taus_per_decade: {type: integer, minimum: 3, maximum: 50, default: 15, description: "averaging times tau per decade, log-spaced"}
      max_tau_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.1, description: "the largest tau is this fraction of the record's length"}
      min_edf: {type: number, minimum: 1, default: 10, description: "taus read for noise terms need this many degrees of freedom"}
      slope_tolerance: {type: number, exclusiveMinimum: 0, default: 0.1, description: "a tau belongs to a term's slope region when the local log-log slope is within this of the term's slope"}
      min_points: {type: integer, minimum: 2, default: 4, description: "an IEEE 952 term is read from a slope region of at least this many taus (fewer: 'not resolved'; B and the ADEV minimum without such a flat region: 'upper bound'). A spurious term needs its slope over this many taus by chance; Q's region, confined to the short-tau end where QN shows, gives none in 200 records of 10 s of white noise at 100 Hz with 3 or 4"}
      bootstrap_replicas: {type: integer, minimum: 0, default: 1000, description: "replicas of the noise-term fit's parametric bootstrap"}
      bootstrap_domain:
        description: '"avar": replicas drawn as AVAR curves (EDF and PSD correlations; milliseconds); "time": resimulated records (exact, ~0.3 s each per 720,000 samples)'
        enum: [avar, time]
        default: avar
      seed: {type: integer, default: 1, description: "seed of the noise-term bootstrap"}
      ratio_ranges_s:
        description: tau ranges of the paper's mean A-KF/KF ADEV ratios
        type: array
        items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        default: [[0.01, 1.0], [100.0, 1000.0]]
      zoom_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.01, 1.0], description: "tau range (s) of Fig. 9's zoom"}
  dynamic_allan:
    description: "dynamic Allan deviation (a sliding-window ADEV) and the stationarity test of each axis in the IMU stage and `characterize` (gyroakf.noise.dynamic_allan, docs/gmwm.md)"
    type: object
    additionalProperties: false
    default: {}
    properties:
      windows: {type: integer, minimum: 2, default: 16, description: "disjoint windows that tile the record (each floor(n / windows) samples); the test compares them"}
      overlap: {type: integer, minimum: 1, default: 2, description: "windows per window length in the dynamic ADEV (2: a window every half window; the disjoint ones are every overlap-th)"}
      level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.01, description: "size of the stationarity test: the chance that a stationary record is called non-stationary is at most this"}
      min_edf: {type: number, minimum: 10, default: 100, description: "the test reads the taus at which every window's Allan variance has at least this many equivalent degrees of freedom (its log then near Gaussian with variance 2 / EDF)"}
      min_change: {type: number, minimum: 0, default: 0.1, description: "a significant change of the Allan variance smaller than this share is reported stationary (a real gyro's noise level wanders by a few per cent)"}
  gmwm:
    description: wavelet variance and GMWM noise model of the IMU stage and `characterize` (docs/gmwm.md)
    type: object
    additionalProperties: false
    default: {}
    properties:
      model:
        description: '"auto" selects the sum by WVIC over WN with every sub-sum of QN, RW, DR and 0..max_gm GMs; or a sum such as "WN+GM+RW"'
        type: string
        pattern: '^(auto|\s*\d*\s*\*?\s*(WN|QN|RW|DR|GM|AR1)(\s*\+\s*\d*\s*\*?\s*(WN|QN|RW|DR|GM|AR1))*\s*)$'
        default: auto
      max_gm: {type: integer, minimum: 0, maximum: 3, default: 3, description: "most GM (AR(1)) processes in a candidate sum"}
      starts: {type: integer, minimum: 1, default: 4, description: "starting points of each fit (a guess and perturbed copies)"}
      bootstrap_replicas: {type: integer, minimum: 0, default: 30, description: "records resimulated for the parametric-bootstrap intervals (0: none)"}
      weights:
        description: '"fast": diagonal weights from the WV intervals; "bootstrap": the inverse of the WV covariance over records resimulated from the fast fit'
        enum: [fast, bootstrap]
        default: fast
      interval:
        description: '"basic": bootstrap quantiles reflected about the estimate on a log scale; "percentile": the quantiles'
        enum: [basic, percentile]
        default: basic
      seed: {type: integer, default: 1, description: "seed of the GMWM fits' perturbed starts and of the bootstrap"}
      robust: {type: boolean, default: false, description: "fit the GMWM to the robust wavelet variance (Huber-type M-estimate per scale, docs/gmwm.md) instead of the classical one; either way the other WV's fit of the selected model is written beside it (gmwm_robust_comparison.csv)"}
      robust_efficiency: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 1, default: 0.6, description: "asymptotic efficiency at the Gaussian of the robust WV (the gmwm R package's default 0.6); lower resists more outliers"}
      tie_level: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.5, default: 0.05, description: "candidates whose WVIC exceeds the least by less than z_(1 - tie_level) standard deviations of the difference (the WV's noise) are reported as a near tie; of them the selection keeps those with the processes the IEEE 952 reading resolves"}
