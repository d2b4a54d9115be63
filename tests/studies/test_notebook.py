"""Study notebooks rendered into pages (posmoor.studies.notebook, python -m posmoor.studies)."""

from __future__ import annotations

import jupytext
import pytest
from typer.testing import CliRunner

from posmoor.studies.__main__ import app, parse_set
from posmoor.studies.notebook import page_code, render, render_text, run_code

NOTEBOOK = """---
jupyter:
  jupytext:
    text_representation:
      extension: .md
      format_name: markdown
  kernelspec:
    display_name: Python 3
    language: python
    name: python3
---

# A study of {{ n }} runs

```python
N = 3  # parameters
SCALE = 1.0
```

| run | value |
|---|---|
{{ rows }}


Two blank lines above stay; a total before the code that makes it: {{ format(total, ".2f") }}.

```python
values = [SCALE * (i + 1) for i in range(N)]
rows = "\\n".join(f"| {i + 1} | {v:g} |" for i, v in enumerate(values))
n, total = len(values), sum(values)
```

Done & dusted, {{ n }} rows.
"""


def test_page_is_the_notebook_with_its_numbers_and_its_code(tmp_path):
    page = render_text(NOTEBOOK, tmp_path, {"N": 2, "SCALE": 0.5})
    assert page.startswith("# A study of 2 runs\n\n```python\nN = 3  # parameters")
    assert "jupytext" not in page  # the header is the notebook's, not the page's
    assert "| 1 | 0.5 |\n| 2 | 1 |\n\n\nTwo blank lines above stay" in page
    assert "makes it: 1.50." in page and page.endswith("Done & dusted, 2 rows.\n")
    # the code cells are the notebook's, verbatim, and Jupytext reads the page back as one
    code = [c.source for c in jupytext.reads(NOTEBOOK, fmt="md").cells if c.cell_type == "code"]
    assert page_code(page) == code and len(code) == 2
    # the page's own code, run with other parameters, gives what the page would show
    scope = run_code(page, {"N": 4})
    assert scope["values"] == [1.0, 2.0, 3.0, 4.0] and scope["total"] == 10.0


def test_render_runs_the_notebook_in_its_own_folder(tmp_path):
    nb = NOTEBOOK.replace("SCALE = 1.0", 'SCALE = float(open("scale.txt").read())')
    (tmp_path / "study.md").write_text(nb)
    (tmp_path / "scale.txt").write_text("2")
    assert "| 3 | 6 |" in render(tmp_path / "study.md")


def test_unknown_parameter_is_refused_before_any_code_runs(tmp_path):
    nb = NOTEBOOK.replace("N = 3  # parameters", 'N = 3\nopen("ran", "w").close()')
    with pytest.raises(ValueError, match="parameter NN is not set .* allowed: N, SCALE"):
        render_text(nb, tmp_path, {"NN": 2})
    assert not (tmp_path / "ran").exists()


def test_a_number_the_code_did_not_make_is_an_error_naming_the_cell(tmp_path):
    nb = NOTEBOOK.replace("{{ n }} rows", "{{ m }} rows")
    with pytest.raises(RuntimeError, match=r"study.md, cell 6 \(Markdown\): 'm' is undefined"):
        render_text(nb, tmp_path, source="study.md")


def _text(result) -> str:
    """The command's output without Rich's box and line breaks."""
    return " ".join(result.output.replace("│", " ").split())


def test_command_line_writes_checks_and_refuses(tmp_path):
    (tmp_path / "study.md").write_text(NOTEBOOK)
    page = tmp_path / "page.md"
    run = CliRunner().invoke
    nb = str(tmp_path / "study.md")
    r = run(app, ["render", nb, "-o", str(page), "--set", "N=2"])
    assert r.exit_code == 0, r.output
    assert page.read_text().startswith("# A study of 2 runs")
    r = run(app, ["render", nb, "-o", str(page), "--set", "N=2", "--check"])
    assert r.exit_code == 0 and "up to date" in r.output
    r = run(app, ["render", nb, "-o", str(page), "--check"])  # N = 3 now
    assert r.exit_code == 1 and "-# A study of 2 runs" in r.output
    assert "+# A study of 3 runs" in r.output and page.read_text().startswith("# A study of 2")
    r = run(app, ["render", nb, "-o", str(page), "--set", "NN=1"])
    assert r.exit_code == 2 and "NN is not set" in _text(r) and "allowed: N, SCALE" in _text(r)
    (tmp_path / "bad.md").write_text(NOTEBOOK.replace("{{ n }} rows", "{{ m }} rows"))
    r = run(app, ["render", str(tmp_path / "bad.md"), "-o", str(page)])
    assert r.exit_code == 1 and "cell 6 (Markdown): 'm' is undefined" in _text(r)
    r = run(app, ["render", str(tmp_path / "none.md"), "-o", str(page)])
    assert r.exit_code == 2 and "none.md: no such notebook" in _text(r)


def test_set_values_are_python_literals_else_strings():
    assert parse_set(["RUN=True", "ONLY=['a', 'b']", "OUT=../docs", "D=60"]) == {
        "RUN": True,
        "ONLY": ["a", "b"],
        "OUT": "../docs",
        "D": 60,
    }
    import typer

    for bad in ("RUN", "=1", "2x=1"):
        with pytest.raises(typer.BadParameter, match="NAME=VALUE"):
            parse_set([bad])
