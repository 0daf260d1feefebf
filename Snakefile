# Zhang et al. (2018) dynamic-variance A-KF for MEMS gyros, reproduced.
# Stages: simulate -> ingest -> variance (Table 1, Eq. 1, Fig. 1) -> timeseries (Eq. 2-4,
# 9-10, Fig. 4) -> filtering (Eq. 5-8, Table 2, Figs. 5-8); ingest -> imu (noise terms per
# axis, Kalibr imu.yaml, GMWM: the gmwm model source's state model) -> filtering;
# filtering + imu -> allan (Fig. 9, IEEE 952) -> notebooks;
# hypotheses: the paper's filtered numbers under each simulated sensor hypothesis.
import gc

from snakemake.utils import min_version

# What Snakemake imported before reading this file (about 160 thousand objects) lives for
# the whole run: frozen, the collector's full passes during the DAG build skip it (its
# collections took 0.20 s of a dry run instead of 0.38 s; a no-op run 2.5 s instead of 3.3 s,
# medians of 8 alternated runs).
gc.freeze()

min_version("9.0")


configfile: "config.yaml"


report: "workflow/report/workflow.rst"


include: "workflow/rules/common.smk"
include: "workflow/rules/simulate.smk"
include: "workflow/rules/ingest.smk"
include: "workflow/rules/variance.smk"
include: "workflow/rules/timeseries.smk"
include: "workflow/rules/imu.smk"
include: "workflow/rules/filtering.smk"
include: "workflow/rules/baselines.smk"
include: "workflow/rules/tradeoff.smk"
include: "workflow/rules/allan.smk"
include: "workflow/rules/report.smk"
include: "workflow/rules/notebooks.smk"
include: "workflow/rules/hypotheses.smk"


rule all:
    input:
        all_outputs(),
        hypotheses_outputs(),
    default_target: True
