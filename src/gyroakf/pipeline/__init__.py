"""Pipeline glue: the rule scripts' kit, each rule's code dependencies, the notebooks' finder.

The rule scripts' kit, the code dependencies of each rule (so that editing a module reruns
exactly its importers' jobs), the job server that runs a local run's scripts from one warm
process, and the notebooks' dataset finder.

Start here:

- :func:`gyroakf.pipeline.codedeps.code_inputs`: the package files a rule script runs (its code
  inputs).

Modules, each with its public functions:

codedeps
    Which package files a rule script runs: its imports, followed through the package.
    Public: module_name, module_file, parents, graph, closure, script_source,
    script_modules, code_inputs
jobserver
    A warm process that runs the workflow's Python scripts: imported once, forked per job.
    Public: preload_modules, job_environment, serve, run_job, Server, served_scripts, start
notebook
    Where a notebook finds its dataset, run by the pipeline or opened by hand.
    Public: Dataset, find_root, locate, interactive
rulekit
    Glue for the rule scripts: one-line errors, a log file, headless plotting.
    Public: run, filter_models, models_of
"""
