"""docs/architecture.md carries the signal table generated from the blocks' declarations."""

from pathlib import Path

from posmoor.simulation.assembly import TABLE_BEGIN, TABLE_END, signal_table_of

DOC = Path(__file__).resolve().parents[2] / "docs" / "architecture.md"


def test_the_architecture_page_signal_table_is_current():
    text = DOC.read_text()
    table = text.split(TABLE_BEGIN, 1)[1].split(TABLE_END, 1)[0].strip()
    assert table == signal_table_of().strip(), (
        "docs/architecture.md is stale: run `python -m posmoor.simulation.assembly`"
    )
    # every signal of the diagram has exactly one row
    rows = [r for r in table.splitlines()[2:]]
    names = [r.split("|")[1].strip() for r in rows]
    assert len(names) == len(set(names)) and "`eta_hat`" in names
