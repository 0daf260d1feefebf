# The package's modules by layer, lowest first. A module imports only from its own layer or
# lower ones (tests/test_layers.py checks every import, the lazy ones inside functions
# included, and that every module of src/gyroakf/ is listed here once). The API reference
# (docs/api.md) is generated from this file. A new module goes into the lowest layer that
# holds everything it imports.
layers:
  - title: Data in
    description: >
      Reading, checking and cleaning the logs, and what every other layer stands on: units,
      the one error type, result files, the schemas' defaults, the paper's numbers, the
      simulated default dataset, and the compiled-code cache.
    modules: [units, messages, io, names, schemas, paper, jit, chisquare, readers, manifest, validation,
              ingest, quality, segments, calibration, simulate, preflight]
  - title: Noise models
    description: >
      The paper's models of the gyro's random error: per-rate variance and V(w) (Table 1,
      Eq. 1), the ARIMA state model (Eq. 2-4, 9-10), the Allan deviation and IEEE 952 terms,
      and Kalibr's numbers from them.
    modules: [variance, timeseries, allan, wavelet, gmwm, kalibr]
  - title: Filters
    description: >
      The KF and A-KF of the paper (Eq. 5-8), the same filters with a GMWM noise model as state
      model, and the baselines run on the same experiments: Sage-Husa, IAE, variational Bayes,
      the RTS smoother, low-pass filters, the A-KF with maximum-likelihood noise.
    modules: [kalman, gmwm_kf, sage_husa, iae, vb, rts, lowpass, mle]
  - title: Experiments
    description: >
      The paper's experiments as stage functions (Table 2, Figs. 5-9), the measures shared
      by raw and filtered series, the noise characterisation of a log, Monte Carlo
      replicates, and the figures.
    modules: [metrics, bootstrap, experiments, tradeoff, characterize, montecarlo, plotting]
  - title: Report
    description: >
      The paper against the pipeline, number by number, with the reason for each difference;
      the forensics of the paper's filtered numbers; Markdown tables.
    modules: [markdown, reproduction, forensic]
  - title: Pipeline glue
    description: >
      What runs the science: the rule scripts' kit, the code dependencies of each rule, the
      notebooks' dataset finder, and the command line (``gyroakf filter``, ``gyroakf
      characterize``) with its progress display.
    modules: [rulekit, codedeps, notebook, progress, cli_characterize, __main__]
