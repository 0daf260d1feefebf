# Datasets to process: one manifest each; results go to results/<manifest name>/.
# Every other key is optional; defaults and descriptions: workflow/schemas/config.schema.yaml.
datasets:
  - config/datasets/adis16488-sim.yaml        # hypothesis 1: datasheet ARW + blue noise
  - config/datasets/adis16488-sim-white.yaml  # hypothesis 2: Table 1 variance as white noise

variance_model:
  order: 4            # Eq. 1 is 4th order
  floor_dps2: 1.0e-4  # R = V(w) is never below this

timeseries:
  d: 1                # paper: first difference; "auto" uses the ADF/KPSS table
  max_ar_order: 10
  ar_order: bic       # "aic", "bic", or a fixed order such as the paper's 3

filter:
  model_sources: [fitted, paper, gmwm]  # gmwm: the IMU stage's GMWM noise model as state model
  r_static: model_at_zero
  rate_source: estimate

experiments:
  constant_rate_dps: 40
  burn_in_s: 1.0
