# Two stationary ADIS16405 recordings, 100 Hz, ~2.78 h each (SMAC-Group/imudata, CC BY-NC-SA 4.0).
# Data: ../shared/data/real/adis16405-static (see its SOURCE.md; read in place, never copied).
name: adis16405-static
sensor: Analog Devices ADIS16405, stationary (Z vertical)
axis: z                   # the axis the paper's stages use
axes: [x, y, z]           # all three are characterised (noise terms, imu.yaml)
sample_rate_hz: 100
gyro_unit: dps
data_dir: "{real}/adis16405-static"
reader:
  delimiter: ","
  header: true
  gyro_column: [gx_dps, gy_dps, gz_dps]   # one per axis; no time column: t = k / 100 s
despike_sigma: 8          # imu4 has a few disturbance samples (SOURCE.md)
# One rate only (0 deg/s + Earth rate): the variance model is a constant, so A-KF = KF.
constant_rate_logs:
  - {rate_dps: 0, files: [adis16405_imu1_gyro_dps.csv.gz, adis16405_imu4_gyro_dps.csv.gz]}
long_logs:
  - {rate_dps: 0, file: adis16405_imu1_gyro_dps.csv.gz}   # a static long log, not 40 deg/s
experiments:
  constant_rate_dps: 0
