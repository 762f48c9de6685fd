# rotcyl: the two README commands (paper, test), plus test-fast, docs, the benchmarks and lint.
PYTHON ?= python3
# Every process these targets start keeps its compiled bytecode (git-ignored __pycache__/,
# pytest's rewritten test modules too): where the environment sets PYTHONDONTWRITEBYTECODE,
# each process (a test worker, a map's worker, a command run by a test) would compile
# every module of rotcyl and of the tests again.
unexport PYTHONDONTWRITEBYTECODE
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed
TSTAMP := $(VENV)/.installed-test

.PHONY: paper test test-fast docs bench lint clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# `rotcyl paper` runs the multibody model too: the base install and the mbs extra
$(STAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[mbs]'
	touch $@

$(TSTAMP): pyproject.toml | $(PY)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $(STAMP) $@

paper: $(STAMP)
	$(VENV)/bin/rotcyl paper --out results/paper --overwrite

test: $(TSTAMP)
	$(PY) -m pytest

# the suite without the tests marked slow (the docs build, the wheel in a fresh venv, ...)
test-fast: $(TSTAMP)
	$(PY) -m pytest -m 'not slow'

# the documentation site into site/ (--strict: a broken link or a warning fails)
docs: $(TSTAMP)
	$(VENV)/bin/mkdocs build --strict

bench: $(TSTAMP)
	$(PY) benchmarks/run.py $(BENCH_ARGS)

lint: $(TSTAMP)
	$(PY) -m ruff check src tests benchmarks docs

clean:
	rm -rf $(VENV) results .pytest_cache site
