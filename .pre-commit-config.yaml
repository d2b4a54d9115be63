# pre-commit hooks: the same checks as `make test` runs before the tests.
# Install once with `pre-commit install`; run by hand with `pre-commit run --all-files`.
repos:
  - repo: https://github.com/astral-sh/ruff-pre-commit
    rev: v0.17.8  # the ruff pinned in pyproject.toml's test extra
    hooks:
      - id: ruff-check
      - id: ruff-format
        types_or: [python, pyi, markdown]  # README.md and docs/ too, as make test checks
  - repo: local
    hooks:
      - id: mypy
        name: mypy (public API, config in pyproject.toml)
        entry: python -m mypy
        language: system
        pass_filenames: false
        types: [python]
      - id: lint-imports
        name: import-linter contracts (pyproject.toml)
        entry: lint-imports
        language: system
        pass_filenames: false
        types: [python]
