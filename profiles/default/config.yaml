# Snakemake's workflow profile: read by every `snakemake` run in this folder; its keys win
# over a --profile's (command-line options win over both; `--workflow-profile none` skips it).
# Greedy scheduling: the default ILP scheduler starts the CBC solver, a new process, in
# every scheduling round, CPU time the jobs need on a small machine; with one thread per
# job, the choice it optimises is only which ready jobs start first.
scheduler: greedy
# The report's stylesheet: the front page starts at the top of the window (see the file).
report-stylesheet: workflow/report/report.css
# The IMU stage's jobs one at a time (the other core runs other jobs): on an empty numba cache
# the first compiles the stage's kernels (11-14 s of CPU) and the next loads them, where two
# at once had one waiting idle on the other's compile (gyroakf.common.jit.warmed).
resources:
  imu_kernels: 1
