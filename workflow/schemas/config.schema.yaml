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
    type: object
    additionalProperties: false
    default: {}
    properties:
      order:
        description: 'polynomial order of Eq. 1 (paper: 4), or "auto": the order with the least leave-one-out error (AICc shown beside it)'
        oneOf: [{type: integer, minimum: 0, maximum: 8}, {const: auto}]
        default: 4
      max_order_checked: {type: integer, minimum: 1, maximum: 10, default: 6, description: "highest order of the order check (tables/variance_order_selection.csv)"}
      floor_dps2: {type: number, exclusiveMinimum: 0, default: 1.0e-4, description: "V(w) is never below this"}
  timeseries:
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
    type: object
    additionalProperties: false
    default: {}
    properties:
      model_sources:
        type: array
        items: {enum: [fitted, paper]}
        minItems: 1
        uniqueItems: true
        default: [fitted, paper]
      r_static:
        description: KF measurement noise; "model_at_zero" = V(0) of the variance model
        oneOf: [{const: model_at_zero}, {type: number, exclusiveMinimum: 0}]
        default: model_at_zero
      rate_source:
        description: where the A-KF takes w_k for R_k = V(w_k)
        enum: [estimate, measurement, reference]
        default: estimate
  baselines:
    description: the adaptive filters a reviewer would compare A-KF with (issue 8)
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
        type: object
        additionalProperties: false
        default: {}
        properties:
          r_over_q_min: {type: number, exclusiveMinimum: 0, default: 0.01, description: "smallest R/q of the sweep"}
          r_over_q_max: {type: number, exclusiveMinimum: 0, default: 10000.0, description: "largest R/q of the sweep"}
          points: {type: integer, minimum: 3, default: 49, description: "R/q values of the sweep, evenly spaced in log"}
  hypotheses:
    description: the forensic table of the paper's filtered numbers under each simulated sensor hypothesis (gyroakf.forensic)
    type: object
    additionalProperties: false
    default: {}
    properties:
      tolerance: {type: number, exclusiveMinimum: 0, default: 0.1, description: "a value matches a printed number within this relative difference"}
      points: {type: integer, minimum: 3, default: 13, description: "log grid of the parameter search (range: experiments.sensitivity r_over_q_min..max times q), refined by Brent's method"}
  allan:
    type: object
    additionalProperties: false
    default: {}
    properties:
      taus_per_decade: {type: integer, minimum: 3, maximum: 50, default: 15}
      max_tau_fraction: {type: number, exclusiveMinimum: 0, maximum: 0.5, default: 0.1}
      min_edf: {type: number, minimum: 1, default: 10, description: "taus read for noise terms need this many degrees of freedom"}
      slope_tolerance: {type: number, exclusiveMinimum: 0, default: 0.1}
      bootstrap_replicas: {type: integer, minimum: 0, default: 1000, description: "replicas of the noise-term fit's parametric bootstrap"}
      bootstrap_domain:
        description: '"avar": replicas drawn as AVAR curves (EDF and PSD correlations; milliseconds); "time": resimulated records (exact, ~0.3 s each per 720,000 samples)'
        enum: [avar, time]
        default: avar
      seed: {type: integer, default: 1}
      ratio_ranges_s:
        description: tau ranges of the paper's mean A-KF/KF ADEV ratios
        type: array
        items: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
        default: [[0.01, 1.0], [100.0, 1000.0]]
      zoom_s: {type: array, items: {type: number}, minItems: 2, maxItems: 2, default: [0.01, 1.0]}
