# posmoor: the two commands of the README.
#   make demo  -> sets up .venv and runs the default scenario into ./posmoor-demo/
#   make test  -> sets up .venv (with test extras) and runs ruff and the test suite
#   make docs  -> builds the documentation site into ./site/ (MkDocs, warnings as errors)
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: demo test lint bench docs clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(VENV)/.base: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e .
	touch $@

$(VENV)/.test: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[test]"
	touch $(VENV)/.base $@

demo: $(VENV)/.base
	$(BIN)/posmoor run default -o posmoor-demo

test: $(VENV)/.test
	$(BIN)/ruff check src tests benchmarks tools
	$(BIN)/ruff format --check src tests benchmarks tools
	PYTHONBREAKPOINT=0 $(BIN)/python -m pytest

bench: $(VENV)/.test
	$(BIN)/python benchmarks/run_all.py

$(VENV)/.docs: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[docs]"
	touch $(VENV)/.base $@

docs: $(VENV)/.docs
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict -d site

clean:
	rm -rf $(VENV) posmoor-demo .pytest_cache site
