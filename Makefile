# geosmc — every target bootstraps its own virtual environment (.venv) on first use.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
OUT    ?= out

.PHONY: all demo test test-fast bench fmus fuzz clean report campaign docs results lint typecheck

all: test

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP)

venv: $(STAMP)

fmus: $(STAMP)
	$(PY) fmu_src/build.py --out build/fmus

demo: $(STAMP) fmus
	$(PY) -m geosmc.cli demo --out $(OUT)

# the whole suite (the slow tests too: what CI runs); `make test-fast` leaves out those marked slow
test: $(STAMP) fmus
	$(PY) -m pytest -q -rs tests

test-fast: $(STAMP) fmus
	$(PY) -m pytest -q -rs -m "not slow" tests

# the documentation site, strict: a warning (a broken cross-reference or include, a bad docstring) fails it;
# the pages generated from the kits' schemas, the parser and variables.json are written first (docs/generate.py)
docs: $(STAMP)
	$(PY) -m sphinx -E -W --keep-going -q -b html docs build/docs

# the measured tables and figures of docs/results (each folder: the commands' JSON + stamp.json), to commit
results: $(STAMP) fmus
	$(PY) docs/record_results.py

lint: $(STAMP)
	$(VENV)/bin/ruff check .

typecheck: $(STAMP)
	$(VENV)/bin/mypy

# every FMU (FMI 2.0 and 3.0) under ASan+UBSan, >= 1e5 random FMI calls each, and a valgrind leak check of
# the full unicycle and spacecraft closed loops (`make test` runs a short version: tests/fmu/test_fmu_fuzz.py)
fuzz: $(STAMP) fmus
	$(PY) fmu_src/fuzz/run.py --calls 100000 --leak-check

bench: $(STAMP) fmus
	$(PY) -m geosmc.cli bench --out $(OUT)/bench

# a small end-to-end run of two built-in Monte-Carlo campaigns on the embedded Dask cluster (a few minutes);
# the full ones: geosmc campaign spacecraft_almost_global --samples 2000 --out DIR (see README, Campaigns)
CAMPAIGN_SAMPLES ?= 100
campaign: $(STAMP) fmus
	rm -rf $(OUT)/campaign/unicycle_grid $(OUT)/campaign/spacecraft_almost_global
	$(PY) -m geosmc.cli campaign unicycle_grid --samples $(CAMPAIGN_SAMPLES) --out $(OUT)/campaign/unicycle_grid
	$(PY) -m geosmc.cli campaign spacecraft_almost_global --samples $(CAMPAIGN_SAMPLES) \
	    --out $(OUT)/campaign/spacecraft_almost_global

clean:
	rm -rf $(VENV) build $(OUT) .pytest_cache .hypothesis *.egg-info
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
