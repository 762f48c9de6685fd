# rotcyl: the two README commands, plus the fast tests and the benchmarks.
PYTHON ?= python3
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
TSTAMP := $(VENV)/.installed-test

.PHONY: paper test test-fast bench lint clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e .
	touch $@

$(TSTAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP) $@

paper: $(STAMP)
	$(VENV)/bin/rotcyl paper --out results/paper --overwrite

test: $(TSTAMP)
	$(PY) -m pytest

# the edit loop: every test not marked slow (pyproject.toml, [tool.pytest.ini_options])
test-fast: $(TSTAMP)
	$(PY) -m pytest -m "not slow"

bench: $(TSTAMP)
	$(PY) benchmarks/run.py $(BENCH_ARGS)

lint: $(TSTAMP)
	$(PY) -m ruff check src tests benchmarks

clean:
	rm -rf $(VENV) results .pytest_cache
