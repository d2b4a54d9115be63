# posmoor: the two commands of the README.
#   make demo  -> sets up .venv and runs the default scenario into ./posmoor-demo/
#   make test  -> sets up .venv (with test extras) and runs ruff and the test suite
#   make docs  -> renders the study pages from their notebooks' committed results and builds the
#                 documentation site into ./site/ (MkDocs, warnings as errors)
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: demo test lint bench studies study-pages docs clean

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
	$(BIN)/ruff check src tests benchmarks tools studies
	$(BIN)/ruff format --check src tests benchmarks tools studies README.md docs
	$(BIN)/python -m mypy
	$(BIN)/lint-imports
	@# .gitignore must not hide tracked files (only checked in a git checkout)
	@if git rev-parse --git-dir >/dev/null 2>&1 && [ -n "$$(git ls-files -ci --exclude-standard)" ]; then \
		echo ".gitignore hides tracked files:"; git ls-files -ci --exclude-standard; exit 1; fi
	@# the study pages are their notebooks rendered from the committed results
	for p in $(STUDY_PAGES); do $(RENDER) studies/$$p.md -o docs/$$p.md --check || exit 1; done
	PYTHONBREAKPOINT=0 $(BIN)/python -m pytest

bench: $(VENV)/.test
	$(BIN)/python benchmarks/run_all.py

# The studies are Jupytext notebooks (studies/*-study.md) rendered into their pages in docs/.
# `make studies` reruns their simulations (hours on 2 cores) and renders the pages;
# `make study-pages` renders the pages from the committed results (no simulation, seconds).
STUDY_PAGES := closed-loop-study reliability-study fdi-refs-study hybrid-study line-break-study
RENDER = $(BIN)/python -m posmoor.studies render

studies: $(VENV)/.test
	$(BIN)/python -m pip install -q -e ".[studies]"
	$(RENDER) studies/closed-loop-study.md -o docs/closed-loop-study.md \
		--set 'RUN=("full", "model", "stability")' --set JOBS=2
	$(RENDER) studies/reliability-study.md -o docs/reliability-study.md \
		--set RUN=True --set WORKERS=2 --set CACHE=../.studies-cache.json

study-pages: $(VENV)/.docs
	for p in $(STUDY_PAGES); do $(RENDER) studies/$$p.md -o docs/$$p.md || exit 1; done

$(VENV)/.docs: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[docs,studies]"
	touch $(VENV)/.base $@

docs: study-pages
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict -d site

clean:
	rm -rf $(VENV) posmoor-demo .pytest_cache .mypy_cache site
