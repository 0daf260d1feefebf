# For `snakemake --use-conda` where conda exists; the default install is the pip venv
# from the README (same pins: requirements.txt).
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r ../../requirements.txt
      - -e ../..
