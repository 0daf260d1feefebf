$schema: "https://json-schema.org/draft/2020-12/schema"
description: A gyro dataset manifest. Paths in the log lists are relative to data_dir.
type: object
additionalProperties: false
required: [name, sensor, sample_rate_hz, gyro_unit, reader]
definitions:
  column: {oneOf: [{type: string}, {type: integer, minimum: 0}]}
  t_start_s: {type: number, minimum: 0, description: "keep samples from this time (s from the log's first sample)"}
  t_end_s: {type: number, exclusiveMinimum: 0, description: "keep samples before this time (s from the log's first sample)"}
  reference_unit:
    description: "unit of the reference column: dps, rps (rad/s), rpm, or a number (deg/s per unit)"
    oneOf: [{enum: [dps, rps, rpm]}, {type: number, exclusiveMinimum: 0}]
    default: dps
  reference_sign: {enum: [1, -1], default: 1, description: "-1 when the reference turns opposite to the gyro axis"}
properties:
  name: {type: string, pattern: "^[A-Za-z0-9][A-Za-z0-9._-]*$", maxLength: 100, description: "the dataset's name: results go to results/<name>/"}
  sensor: {type: string, description: "the sensor, for the report, figures and imu.yaml"}
  axis: {enum: [x, y, z], default: z, description: "gyro axis for the euroc and rosbag readers: the one every stage of the paper's method uses"}
  axes:
    type: array
    items: {enum: [x, y, z]}
    minItems: 1
    uniqueItems: true
    description: "every axis to read (must hold 'axis'); each is analysed for its noise terms and imu.yaml. Delimited/npy: gyro_column is then a list, one column per axis in this order"
  sample_rate_hz: {type: number, exclusiveMinimum: 0, description: "sample rate of every log; time stamps, when read, are checked against it"}
  gyro_unit: {enum: [dps, rps], description: "deg/s or rad/s in the files"}
  data_dir: {type: string, description: "folder of the files (required unless simulated); {name} expands to a data_roots entry of the config (relative to the working directory), ~ to the home folder; any other relative path is taken from the manifest's folder"}
  reader:
    type: object
    description: how to read the files (one reader for every log of the dataset)
    additionalProperties: false
    properties:
      format: {enum: [delimited, euroc, rosbag, npy], default: delimited, description: "delimited text (.gz too), EuRoC imu0/data.csv, ROS 1 bag or ROS 2 bag folder, NumPy .npy (memory-mapped)"}
      topic: {type: string, description: "rosbag: the sensor_msgs/Imu topic"}
      delimiter: {type: string, default: ",", description: "field delimiter: a character, or 'whitespace'"}
      header: {type: boolean, default: true, description: "the first line (after skip_rows) names the columns; without it columns are 0-based indices"}
      comment: {type: string, description: "lines starting with this character are skipped"}
      skip_rows: {type: integer, minimum: 0, default: 0, description: "lines to drop at the top of each file, before the header"}
      skip_rows_after_header: {type: integer, minimum: 0, default: 0, description: "lines to drop after the header (a row of units)"}
      max_mb: {type: number, exclusiveMinimum: 0, default: 1000, description: "largest text a delimited log may hold once decompressed, in MB (a gzip bomb is refused before it is parsed); store longer logs as .npy"}
      decimal: {enum: [".", ","], default: ".", description: "decimal mark of the numbers ('.' or ',')"}
      gyro_column:
        description: "a name or 0-based index; with several axes a list, one per axis"
        oneOf: [{type: string}, {type: integer, minimum: 0}, {type: array, minItems: 1, items: {$ref: "#/definitions/column"}}]
      time_column: {$ref: "#/definitions/column", description: "time column (name or index); without it the samples are taken as evenly spaced at sample_rate_hz"}
      accel: {type: boolean, default: false, description: "read the accelerometer as well (EuRoC a_RS_S_<axis>, ROS bags linear_acceleration.<axis>, delimited/npy the accel_column list), one axis per entry of axes: the IMU stage then analyses it too and imu.yaml has all four Kalibr keys"}
      accel_column:
        description: "delimited/npy with accel: the accelerometer columns (names or 0-based indices), one per entry of axes, in that order"
        type: array
        minItems: 1
        items: {$ref: "#/definitions/column"}
      accel_unit: {enum: [auto, ms2, g], default: auto, description: "unit of the accelerometer columns: m/s^2 or g; auto decides from the static magnitude of gravity (9.81 or 1), and a declared unit the data contradict is an error (EuRoC and ROS bags are always m/s^2)"}
      time_tick_s: {type: number, exclusiveMinimum: 0, default: 1.0, description: "seconds per unit of the time column (0.001 for ms, 1e-9 for ns)"}
      time_tolerance: {type: number, exclusiveMinimum: 0, default: 0.2, description: "allowed relative deviation of a time step from 1 / sample_rate_hz"}
      temperature_column: {$ref: "#/definitions/column", description: "the sensor's temperature column (name or index) of a delimited, EuRoC-layout or npy log, in temperature_unit (gyroakf characterize --temperature-column fits each axis's bias against it; the pipeline reads it into its ingest intermediate, and no stage of the pipeline fits it yet)"}
      temperature_topic: {type: string, description: "rosbag: a sensor_msgs/Temperature topic, interpolated onto the Imu stamps"}
      temperature_unit: {enum: [auto, degC, K], default: auto, description: "unit of the temperature: degC or K; auto decides from the values (a sensor's -60..150 degC is 213..423 K: the ranges do not overlap), and a declared unit the values contradict is an error"}
      decimate_hold: {type: boolean, default: true, description: "a log whose sensor updates every h-th logged sample (sample-and-hold, found by the data-quality checks) is modelled at its sensor's rate, sample_rate_hz / h: one sample per hold run, the first (the held values are the sensor's samples), and every stage uses that rate; false keeps every logged sample at sample_rate_hz"}
  min_samples: {type: integer, minimum: 2, default: 100, description: "a log with fewer samples is an error"}
  despike_sigma:
    type: number
    exclusiveMinimum: 0
    description: "replace by interpolation the samples further than this many robust sigmas (1.4826 MAD) from the median, and the glitches the spike detector finds (a motion log: in its residual against the reference, the calibration then refitted); off when absent"
  calibration:
    type: object
    additionalProperties: false
    default: {}
    description: gyro against the reference of each changing-rate log (bias, scale, sign and time offset by least squares)
    properties:
      apply: {type: boolean, default: false, description: "filter the calibrated output (y - b) / (sign scale) instead of the raw one, against the reference delayed by the fitted offset"}
      scale_tolerance: {type: number, exclusiveMinimum: 0, default: 0.1, description: "warn when the fitted scale differs from 1 by more"}
      max_delay_ms: {type: number, minimum: 0, default: 100, description: "the gyro's time offset against the reference is searched within +- this (ms; positive: the gyro lags)"}
  residual_variance:
    type: object
    additionalProperties: false
    default: {}
    description: V(w) from the calibrated residual of the changing-rate logs, binned by reference rate
    properties:
      bin_width_dps: {type: number, exclusiveMinimum: 0, default: 10, description: "width of the reference-rate bins, centred on its multiples"}
      min_samples: {type: integer, minimum: 2, default: 200, description: "bins with fewer samples are left out"}
  constant_rate_tolerance_dps:
    type: number
    exclusiveMinimum: 0
    default: 1.0
    description: "a constant-rate log's mean may differ from its commanded rate by this + 5 % of the rate"
  experiments:
    type: object
    additionalProperties: false
    description: per-dataset overrides of the config's experiments block
    properties:
      constant_rate_dps: {type: number, description: "the constant rate of Table 2 and Fig. 5 for this dataset"}
  constant_rate_logs:
    type: array
    default: []
    description: "logs at constant rates (Table 1, V(w), Table 2), one entry per rate; optional when changing-rate logs (with a reference) or long logs are given: the models then come from those"
    items:
      type: object
      additionalProperties: false
      required: [rate_dps, files]
      properties:
        rate_dps: {type: number, description: "the commanded rate of the logs"}
        files:
          type: array
          minItems: 1
          description: "file names, or {file, t_start_s, t_end_s}: a constant-rate segment cut from a longer log"
          items:
            oneOf:
              - {type: string}
              - type: object
                additionalProperties: false
                required: [file]
                properties:
                  file: {type: string, description: "file name, relative to data_dir"}
                  t_start_s: {$ref: "#/definitions/t_start_s"}
                  t_end_s: {$ref: "#/definitions/t_end_s"}
  changing_rate_logs:
    type: array
    description: "runs with a changing rate (Figs. 6-7), each with its reference rate: a column, or a profile"
    default: []
    items:
      type: object
      additionalProperties: false
      required: [file]
      oneOf: [{required: [reference_column]}, {required: [reference_profile]}]
      properties:
        file: {type: string, description: "file name, relative to data_dir"}
        t_start_s: {$ref: "#/definitions/t_start_s"}
        t_end_s: {$ref: "#/definitions/t_end_s"}
        reference_column: {$ref: "#/definitions/column", description: "the reference rate column (name or index), in reference_unit"}
        reference_unit: {$ref: "#/definitions/reference_unit"}
        reference_sign: {$ref: "#/definitions/reference_sign"}
        reference_profile:
          description: rest - ramp - constant rate - ramp - rest, known only as commanded rate and total angle; timing is taken from the data
          type: object
          additionalProperties: false
          required: [rate_dps, angle_deg]
          properties:
            rate_dps: {type: number, description: "the commanded constant rate"}
            angle_deg: {type: number, description: "the total angle turned"}
  long_logs:
    type: array
    description: "long constant-rate logs (the long-term experiment, Fig. 8, and the Allan analysis, Fig. 9); the IMU stage characterises every long log at the first one's rate_dps as records of one sensor (nights of static logs at rate_dps 0): one noise model pooled over them, their agreement tested and each one's own fit beside (tables/imu_records_agreement.csv, imu_gmwm_records.csv)"
    default: []
    items:
      type: object
      additionalProperties: false
      required: [rate_dps, file]
      properties:
        rate_dps: {type: number, description: "the commanded rate"}
        file: {type: string, description: "file name, relative to data_dir"}
        t_start_s: {$ref: "#/definitions/t_start_s"}
        t_end_s: {$ref: "#/definitions/t_end_s"}
  simulate:
    description: present only for a simulated dataset; every parameter is documented in gyroakf.io.simulate
    type: object
    additionalProperties: false
    properties:
      seed: {type: integer, default: 20181114, description: "seed of the random generator: the same seed gives the same records"}
      constant_duration_s: {type: number, exclusiveMinimum: 0, default: 60, description: "length of each constant-rate log (one per Table 1 rate), s"}
      arw_dpsh: {type: number, minimum: 0, default: 0.26, description: "angle random walk N of the white rate noise, deg/sqrt(h) (ADIS16488 datasheet: 0.26)"}
      excess_colour:
        enum: [blue, white]
        default: blue
        description: "colour of the per-sample variance above the ARW white part (gyroakf.io.simulate): blue = no power at DC, white = independent samples (the ARW then follows Table 1)"
      monte_carlo:
        type: boolean
        default: true
        description: "run the config's monte_carlo replicates on this dataset"
      bias_dps: {type: number, default: 0.1, description: "constant bias b0 added to every log, deg/s"}
      bias_instability_dph: {type: number, minimum: 0, default: 5.1, description: "bias instability B of the flicker noise (Allan floor 0.664 B), deg/h (datasheet: 5.1)"}
      rrw_dphsh: {type: number, minimum: 0, default: 0.0, description: "rate random walk K, deg/h/sqrt(h) (not on the datasheet: 0)"}
      quantization_lsb_dps: {type: number, minimum: 0, default: 0.0, description: "output quantisation step (one LSB), deg/s; 0: not quantised"}
      drift_warmup_s: {type: number, exclusiveMinimum: 0, default: 1200, description: "time constant T_w of the long log's thermal drift A (1 - exp(-t/T_w)), s"}
      changing_rate:
        description: "the changing-rate run (Sec. 4.3.3): ramp from start to peak at constant acceleration, hold, ramp down to 0, rest"
        type: object
        additionalProperties: false
        default: {}
        properties:
          start_dps: {type: number, default: 3, description: "rate at the start of the ramp, deg/s"}
          peak_dps: {type: number, default: 150, description: "rate at the top of the ramp, deg/s"}
          ramp_s: {type: number, exclusiveMinimum: 0, default: 30, description: "duration of the ramp up (and of the ramp down), s"}
          hold_s: {type: number, minimum: 0, default: 3, description: "time held at the peak rate, s"}
          static_s: {type: number, minimum: 0, default: 12, description: "time at rest after the ramp down, s"}
      long:
        description: "the long constant-rate log (Sec. 4.3.2, Fig. 8-9)"
        type: object
        additionalProperties: false
        default: {}
        properties:
          rate_dps: {type: number, default: 40, description: "constant rate of the long log, deg/s"}
          duration_s: {type: number, exclusiveMinimum: 0, default: 7200, description: "length of the long log, s (the paper's 2 h)"}
      targets:
        description: raw statistics the simulator is calibrated to (paper values by default)
        type: object
        additionalProperties: false
        default: {}
        properties:
          table1: {enum: [paper], default: paper, description: "per-rate raw variances the simulator matches: the paper's Table 1"}
          changing_error_var_dps2: {type: number, minimum: 0, default: 0.2686, description: "raw error variance of the changing-rate run, (deg/s)^2; the scale-factor error is calibrated to it"}
          long_var_dps2: {type: number, minimum: 0, default: 0.0985, description: "raw variance of the long log, (deg/s)^2; the drift amplitude is calibrated to it"}
