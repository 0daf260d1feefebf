"""Data in: log readers, manifests, checks, calibration, the simulated dataset, result files.

Reading, checking and cleaning the gyro logs, the dataset manifests and config files, the
up-front check of every log, calibration against a reference rate, the simulated default
dataset, and the result files every stage writes.

Start here:

- :func:`gyroakf.io.readers.read_log`: one gyro log (CSV, EuRoC, ROS bag, npy) into arrays, in
  deg/s.
- :func:`gyroakf.io.calibration.fit_calibration`: bias and scale of a gyro against a reference rate.

Modules, each with its public functions:

calibration
    Gyro calibration against a reference rate (encoder or rate-table command).
    Public: dps_per_unit, reference_to_dps, newey_west_lags, hac_covariance,
    fit_calibration, delay_reference, fit_calibration_delay, aligned_residual, residual_log,
    delay_consistency, hold_delay_ms, apply_calibration, calibration_warnings, unit_ratios
checks
    The data checks of one log, the same at every entry point: the pipeline's ingest,
    ``gyroakf characterize``, ``gyroakf filter`` and (re-told from the ingested file) the
    notebooks.
    Public: z_level, t_level, bursts, stuck_runs, bias_steps, noise_change, drift, material,
    check_log, accel_unit, accel_ms2
ingest
    Ingest-time cleaning and references of raw logs: despiking, a held log decimated to its
    sensor's samples, and the turntable rate of a run known only by its commanded rate and
    total angle.
    Public: despike, decimate_hold, decimate_sensors, modelled_rate_hz, trapezoid_reference
manifest
    What a dataset manifest lists (its logs) and the checks its JSON schema cannot express.
    Public: check_manifest, list_files, check_one_place, log_table, imu_log, imu_logs,
    check_commanded_rate, noise_level_warning, table2_rate
preflight
    The up-front check of a measured dataset, run while Snakemake builds its DAG: everything
    a later stage will need from each log, so that bad input stops ``snakemake -n`` and
    never a job half-way through a run.
    Public: scan_text, sha256, data_rows, log_facts, FactCache, required_samples,
    check_dataset, cache_path
quality
    Sensor and logger quirks that change what a log can tell: sample-and-hold (the sensor
    updates slower than it is logged), quantisation, gaps in time.
    Public: robust_sd, white_noise_sd, spike_indices, near_corners, set_aside,
    change_indices, hold_grid, hold_period, quantisation_step, time_gaps, quality_row, quality_warnings
readers
    Gyro log readers, one per file format, behind :func:`read_log`.
    Public: read_log, has_temperature, sample_place, stamp_rate, gyro_columns, accel_columns,
    read_delimited, read_euroc, read_npy, read_rosbag, column_spec
results
    Result files, written atomically (a killed writer leaves no half-written file), and read
    back.
    Public: atomic_path, remove_orphaned_temporaries, write_text, mark_incomplete,
    clear_incomplete, write_json, read_json, write_csv, read_csv, write_columns_csv,
    write_npz, read_npz, save_figure
segments
    Selecting data from a log: time windows, and constant-rate plateaus of a reference.
    Public: window_mask, find_plateaus
simulate
    Simulated single-axis MEMS gyro on a rate table (the default ``adis16488-sim`` dataset).
    Public: constant_profile, changing_profile, white_variance_dps2, implied_arw_dpsh,
    excess_noise, flicker_noise, fft_size, table_variance, drift_shape, excess_variance,
    sensor_arw_dpsh, sensor_noise, gyro_output, calibrate_scale_error, calibrate_drift,
    expected_slow_variance, simulate_log, calibration
validation
    Config and manifest files: safe YAML loading and schema errors that say where and what.
    Public: load_manifest, check_no_shared_values, without_slow_format_checkers, check_schema,
    check_finite, load_dataset_manifest, key_path, describe_error, allowed,
    why_missing, resolve_data_dir, expand_roots
"""
