# The two measured datasets in ../shared/data/real (read in place; their licences forbid
# copying them here). Run: snakemake --cores 2 --configfile config/real.yaml
# Your own gyroscope: write a manifest like these and list it under datasets.
# (A list replaces config.yaml's list instead of merging with it.)
datasets:
  - config/datasets/turntable-xinli.yaml
  - config/datasets/adis16405-static.yaml
data_roots:
  real: ../shared/data/real
