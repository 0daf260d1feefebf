"""Command line: ``gyroakf filter``, ``gyroakf characterize`` and ``gyroakf compile``.

The parser of ``gyroakf`` (``python -m gyroakf``), one module per command (``gyroakf
filter``, ``gyroakf characterize``), and the progress display of their long work.

Start here:

- :func:`gyroakf.cli.main.main`: the ``gyroakf`` command, called from Python.

Modules, each with its public functions:

characterize
    ``gyroakf characterize``: noise terms and Kalibr imu.yaml of a static log, no manifest.
    Public: add_parser, has_stamps, read_axes, chosen_sensors, band, read_sensors,
    temperature_reader, read_temperature, thermal_stage, print_compensation, read_records,
    check_output_dir, run
compile
    ``gyroakf compile``: the compiled kernels every run needs into numba's cache before
    first use, in parallel processes.
    Public: default_state_sizes, state_sizes, add_parser, run
filter
    ``gyroakf filter``: the KF and A-KF of a pipeline run's calibrated models applied to a
    new log, without the pipeline.
    Public: check_noise_level, read_models, check_output, filter_command
main
    Command line: apply a calibrated KF / A-KF to a new log, or characterise a static one,
    without the pipeline.
    Public: add_reader_arguments, build_parser, main
progress
    Progress of the command line's long work, on stderr: a bar over a command's stages
    (tqdm) for logs of :data:`MIN_SAMPLES` samples or more, and a line before a large file
    is read. Shown only when stderr is a terminal (a pipe, a log file, CI and the tests stay
    quiet) and never with ``--quiet``; the results on stdout are the same either way.
    Public: wanted, reading, Stages
"""
