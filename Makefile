# EVOLT -- `make help` lists the targets.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed
DASK   := $(VENV)/.installed-dask

.PHONY: help install run test docs bench planbench examples golden wheel clean

help: ## List the targets with what they do
	@grep -E '^[a-z][a-z-]*:.*## ' $(MAKEFILE_LIST) | awk 'BEGIN {FS = ":.*## "} {printf "  make %-10s %s\n", $$1, $$2}'

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test,plan]'
	@touch $(STAMP)

install: $(STAMP) ## Create .venv and install EVOLT with its test tools (editable)

# The tests also start a real dask.distributed LocalCluster, run the ENHSP planner on a
# learned domain (tests/test_planbench.py) and draw `evolt report`'s plots: the optional extras dask, plan and report.
$(DASK): $(STAMP)
	$(BIN)/pip install --quiet -e '.[test,dask,plan,report]'
	@touch $(DASK)

run: $(STAMP) ## Learn the theory of the shipped robot example and print it
	$(BIN)/evolt learn data/robot/states.pl data/robot/actions.pl --bk bk/robot.pl

test: $(DASK) ## Run the whole test suite (doctests, property tests, goldens, a Dask LocalCluster, SWI-Prolog checks if installed)
	$(BIN)/python -m pytest

docs: $(STAMP) ## Regenerate the table in docs/std.md from bk/std.pl and check the links of README.md and docs/
	EVOLT_UPDATE_GOLDEN=1 $(BIN)/python -m pytest -q tests/test_docs.py

bench: $(STAMP) ## Generate large synthetic logs and report throughput and peak memory
	$(BIN)/python bench/run.py

planbench: $(DASK) ## Learn five numeric planning domains from ENHSP's plans, plan with the learned domains, validate
	$(BIN)/python bench/planbench/run.py

examples: $(STAMP) ## Regenerate the example logs in data/ from data/make_examples.py
	$(BIN)/python data/make_examples.py

golden: $(STAMP) ## Re-learn the expected theories in data/ (review the git diff before committing!)
	$(BIN)/python tests/make_golden.py

wheel: $(STAMP) ## Build the wheel into dist/
	$(BIN)/pip wheel --quiet --no-deps -w dist .

clean: ## Remove the virtualenv, build output and caches
	rm -rf $(VENV) dist build *.egg-info .pytest_cache .hypothesis bench/out
