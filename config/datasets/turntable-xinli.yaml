# Single-axis rate table, unnamed 3-axis IMU with Z on the table (XinLiGH/TurntableSpeedAndPosition).
# Data: ../shared/data/real/turntable-xinli (see its SOURCE.md; no licence: read in place,
# never copied into this repository).
name: turntable-xinli
sensor: unnamed 3-axis MEMS IMU, Z axis on a single-axis rate table
axis: z
sample_rate_hz: 10
gyro_unit: dps
data_dir: "{real}/turntable-xinli"
reader:
  delimiter: "\t"
  header: false
  gyro_column: 4          # 5th column: gyro Z
  time_column: 1          # counter in 10 ms ticks, +10 per sample
  time_tick_s: 0.01
constant_rate_logs:
  - {rate_dps: -120, files: [rate_m120.dat]}
  - {rate_dps: -90, files: [rate_m090.dat]}
  - {rate_dps: -60, files: [rate_m060.dat]}
  - {rate_dps: -30, files: [rate_m030.dat]}
  - {rate_dps: -10, files: [rate_m010.dat]}
  - {rate_dps: 10, files: [rate_p010.dat]}
  - {rate_dps: 30, files: [rate_p030.dat]}
  - {rate_dps: 60, files: [rate_p060.dat]}
  - {rate_dps: 90, files: [rate_p090.dat]}
  - {rate_dps: 120, files: [rate_p120.dat]}
# Start - 3 revolutions at 120 deg/s - stop; no encoder log, so the reference is rebuilt from
# the commanded rate and the total angle, with ramp timing taken from the gyro.
changing_rate_logs:
  - {file: rev3_p120.dat, reference_profile: {rate_dps: 120, angle_deg: 1080}}
experiments:
  constant_rate_dps: 30   # no 40 deg/s log; the nearest rate stands in for Table 2
