"""Shared foundations: units, the error type, the paper's numbers, the compiled-code cache.

What every other subpackage stands on: units, the one error type for bad input, how the
report names each filter, the schemas' defaults, the paper's printed numbers, the
compiled-code cache and the chi-square quantile of the confidence intervals.

Start here:

- :func:`gyroakf.common.paper.numbers`: every number the paper prints, as data.
- :func:`gyroakf.common.schemas.defaults`: the defaults of a config section, as the pipeline
  fills them in.

Modules, each with its public functions:

chisquare
    The chi-square quantile of the variance and ADEV confidence intervals
    (:func:`gyroakf.noise.variance.variance_interval`,
    :func:`gyroakf.noise.allan.deviation_interval`), in a module of its own so that neither
    stage's code is an input of the other's jobs.
    Public: quantile
errors
    The package's one error type for bad input, the values its messages quote, and a full disk.
    Public: DataError, shorten, short_repr, storage_error
jit
    Compile the package's compiled functions once per version of the source, not once per
    job.
    Public: read_only, compile_units, ensure_compiled, own_cache_base, prune_caches, warmed
names
    How tables, figures and the report name every filter the pipeline compares.
    Public: paper_point_name
paper
    The numbers Zhang et al. (2018) report, loaded once from the package's own data file
    (``data/reported_numbers.yaml``, transcribed from the paper), and the paper's model as
    arrays.
    Public: Printed, printed, numbers
schemas
    The workflow's schemas (``workflow/schemas/``, shipped in the package as
    ``data/schemas``, a link to that folder in this project's tree) and the defaults they
    write: a default is written once, in its schema, and code that runs without the pipeline
    (the command line, notebooks opened by hand) reads it from there.
    Public: load_schema, defaults, top_default
units
    Unit conversions, defined once: rates are deg/s in data and names, rad/s where a model
    needs it (Eq. 1), deg/h in Allan-deviation reports, lags in ms in tables; and IEEE 952's
    flicker constant, here so that the report's scripts need not import the compiled ADEV.
    Public: samples
"""
