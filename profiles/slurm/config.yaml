# SLURM profile (snakemake-executor-plugin-slurm, pinned in requirements.txt):
#   snakemake --profile profiles/slurm [--configfile config/real.yaml]
# Every rule declares threads, mem_mb and runtime; light rules run on the submit host
# (localrule). Set your partition/account below. No `cores:` here on purpose.
executor: slurm
jobs: 50
latency-wait: 60
retries: 1
rerun-incomplete: true
default-resources:
  slurm_partition: "compute"
  slurm_account: ""
  mem_mb: 1000
  runtime: 10
