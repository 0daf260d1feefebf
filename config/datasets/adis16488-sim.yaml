# Simulated ADIS16488 Z axis on a rate table: the default dataset.
# The files are written by the pipeline's simulate rule (workflow/rules/simulate.smk),
# (under results/<dataset>/raw) from the parameters under 'simulate' (see gyroakf/io/simulate.py for every source).
name: adis16488-sim
sensor: ADIS16488 Z axis (simulated)
axis: z
sample_rate_hz: 100
gyro_unit: dps
reader:
  delimiter: ","
  header: true
  gyro_column: rate_dps
  time_column: t_s
  time_tick_s: 1.0
constant_rate_logs:
  - {rate_dps: -150, files: [const_m150.csv]}
  - {rate_dps: -120, files: [const_m120.csv]}
  - {rate_dps: -100, files: [const_m100.csv]}
  - {rate_dps: -60, files: [const_m060.csv]}
  - {rate_dps: -40, files: [const_m040.csv]}
  - {rate_dps: -20, files: [const_m020.csv]}
  - {rate_dps: -15, files: [const_m015.csv]}
  - {rate_dps: -10, files: [const_m010.csv]}
  - {rate_dps: -5, files: [const_m005.csv]}
  - {rate_dps: 5, files: [const_p005.csv]}
  - {rate_dps: 10, files: [const_p010.csv]}
  - {rate_dps: 15, files: [const_p015.csv]}
  - {rate_dps: 20, files: [const_p020.csv]}
  - {rate_dps: 40, files: [const_p040.csv]}
  - {rate_dps: 60, files: [const_p060.csv]}
  - {rate_dps: 100, files: [const_p100.csv]}
  - {rate_dps: 120, files: [const_p120.csv]}
  - {rate_dps: 150, files: [const_p150.csv]}
changing_rate_logs:
  - {file: changing_rate.csv, reference_column: ref_dps}
long_logs:
  - {rate_dps: 40, file: long_p040.csv}
simulate:
  seed: 20181114
  constant_duration_s: 60
  changing_rate: {start_dps: 3, peak_dps: 150, ramp_s: 30, hold_s: 3, static_s: 12}
  long: {rate_dps: 40, duration_s: 7200}
