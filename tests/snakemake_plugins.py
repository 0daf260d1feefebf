"""Imported once by the forkserver of :mod:`snakerun`, ahead of its children: Snakemake's
plugin registries, built. Each registry imports every installed plugin of its kind the first
time it is built (the slurm executor's imports pandas) and keeps them for the process; built
here, each forked run finds them built, as the runs would find the same plugins themselves
(the venv's site-packages, on every run's module search path). About 0.3 s of CPU of each of
the suite's Snakemake runs (a dry run then takes 0.7 instead of 1.1 s)."""
from snakemake_interface_executor_plugins.registry import ExecutorPluginRegistry
from snakemake_interface_logger_plugins.registry import LoggerPluginRegistry
from snakemake_interface_report_plugins.registry import ReportPluginRegistry
from snakemake_interface_scheduler_plugins.registry import SchedulerPluginRegistry
from snakemake_interface_storage_plugins.registry import StoragePluginRegistry

for registry in (ExecutorPluginRegistry, LoggerPluginRegistry, ReportPluginRegistry,
                 SchedulerPluginRegistry, StoragePluginRegistry):
    registry()
