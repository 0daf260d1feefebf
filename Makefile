# Command 1: `make`      -> create .venv from pinned requirements (the kernels every run needs
#                           compiled by `gyroakf compile`), regenerate every result
#                           and the HTML report (results/report.html).
# Command 2: `make test` -> create .venv if needed, run the test suite (`make test-slow`: the
#                           slow end-to-end and reference checks).
VENV ?= .venv
CORES ?= 2
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: all results real test test-slow report docs lint unlock clean

all: results

results: $(VENV)/.installed
	snakemake --cores $(CORES) --rerun-incomplete
	snakemake --cores $(CORES) --report results/report.html

# The measured datasets in ../shared/data/real (see README).
real: $(VENV)/.installed
	snakemake --cores $(CORES) --rerun-incomplete --configfile config/real.yaml
	snakemake --cores $(CORES) --configfile config/real.yaml --report results/report_real.html

# One pytest-xdist worker per core: most tests are single-threaded; the end-to-end tests
# share one tiny workflow run (tests/conftest.py).
test: $(VENV)/.installed
	pytest -q -n $(CORES)

# Checks kept out of `make test` for time (marked slow): both measured datasets end to end,
# the AVAR-domain bootstrap against resimulated records, code dependencies in a copy of the
# tree, the compiled-code cache, an interrupted Allan stage resumed with its notebooks, the
# wheel installed into a fresh venv (tests/test_install.py), the docs build (tests/test_docs.py).
test-slow: $(VENV)/.installed
	pytest -q -m slow

# The documentation site (Sphinx, warnings are errors) into docs/_build/html; the notebooks
# are shown executed when `make` has run, else as saved.
docs: $(VENV)/.installed
	sphinx-build -W --keep-going -b html -q docs docs/_build/html
	@echo "docs/_build/html/index.html"

report: $(VENV)/.installed
	snakemake --cores $(CORES) --report results/report.html

# After a run was killed (kill -9, power loss, a closed terminal) Snakemake's lock stays
# behind and the next run stops with "Directory cannot be locked". Run `make unlock` only
# when no other run in this folder is still going, then `make` again (it resumes).
unlock: $(VENV)/.installed
	snakemake --unlock

lint: $(VENV)/.installed
	snakemake --lint
	ruff check .

$(VENV)/.installed: requirements.txt pyproject.toml
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install -q --upgrade pip
	$(VENV)/bin/pip install -q -r requirements.txt
	$(VENV)/bin/pip install -q --no-deps -e .
	$(VENV)/bin/gyroakf compile --processes $(CORES)
	touch $@

clean:
	rm -rf results logs benchmarks/results .snakemake docs/_build docs/_generated
