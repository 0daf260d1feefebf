"""Imported once by the forkserver of :mod:`snakerun`, ahead of its children: Snakemake's
plugin registries, built. Each registry imports every installed plugin of its kind the first
time it is built (the slurm executor's imports pandas) and keeps them for the process; built
here, each forked run finds them built, as the runs would find the same plugins themselves
(the venv's site-packages, on every run's module search path). The executors' registry,
the one that loads pandas, is built by Snakemake's import already; the others cost about
0.1 s of CPU of each of the suite's runs (a forked dry run of the tiny workflow took
0.68-0.72 s without this module and 0.53-0.62 s with it, on the 2-core machine)."""
from snakemake_interface_executor_plugins.registry import ExecutorPluginRegistry
from snakemake_interface_logger_plugins.registry import LoggerPluginRegistry
from snakemake_interface_report_plugins.registry import ReportPluginRegistry
from snakemake_interface_scheduler_plugins.registry import SchedulerPluginRegistry
from snakemake_interface_storage_plugins.registry import StoragePluginRegistry

for registry in (ExecutorPluginRegistry, LoggerPluginRegistry, ReportPluginRegistry,
                 SchedulerPluginRegistry, StoragePluginRegistry):
    registry()
