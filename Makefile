# posmoor: the two commands of the README.
#   make demo  -> sets up .venv and runs the default scenario into ./posmoor-demo/
#   make test  -> sets up .venv (with test extras) and runs ruff and the test suite
#   make docs  -> builds the documentation site into ./site/ (MkDocs, warnings as errors)
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: demo test lint bench studies docs clean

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
	PYTHONBREAKPOINT=0 $(BIN)/python -m pytest

bench: $(VENV)/.test
	$(BIN)/python benchmarks/run_all.py

# Regenerate the study documents (docs/closed-loop-study.md, docs/reliability-study.md, their
# figures and tables) from the scripts in studies/: hours of simulation on 2 cores.
studies: $(VENV)/.test
	$(BIN)/python -m pip install -q -e ".[studies]"
	$(BIN)/python studies/closed_loop_study.py --out docs --jobs 2
	$(BIN)/python studies/reliability_study.py --out docs --workers 2 --cache .studies-cache.json

$(VENV)/.docs: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -q -e ".[docs]"
	touch $(VENV)/.base $@

docs: $(VENV)/.docs
	NO_MKDOCS_2_WARNING=1 $(BIN)/python -m mkdocs build --strict -d site

clean:
	rm -rf $(VENV) posmoor-demo .pytest_cache .mypy_cache site
