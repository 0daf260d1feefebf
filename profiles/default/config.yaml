# Read by every `snakemake` run in this folder (Snakemake's workflow profile); a --profile
# given on the command line applies on top of it.
# Greedy scheduling: the default ILP scheduler starts the CBC solver, a new process, in
# every scheduling round, CPU time the jobs need on a small machine; with one thread per
# job, the choice it optimises is only which ready jobs start first.
scheduler: greedy
