"""The scheduler's precomputed table against the rule it tabulates (k % m == 0)."""

from __future__ import annotations

from posmoor.simulation.engine import Schedule


class _B:
    def __init__(self, name):
        self.name = name

    def update(self, t, bus):  # pragma: no cover - never called here
        pass


def test_table_equals_the_per_step_rule_over_several_periods():
    blocks = [_B(n) for n in "abcd"]
    steps = [1, 2, 5, 3]
    table = Schedule(blocks, steps)
    assert table.period == 30
    direct = Schedule(blocks, steps, max_period=1)  # too long to tabulate: per step
    assert direct.period == 0
    for k in range(95):
        due, gap = table.at(k)
        want = [b.name for b, m in zip(blocks, steps, strict=True) if k % m == 0]
        assert [u.__self__.name for u in due] == want
        assert gap == min((k // m + 1) * m for m in steps) - k
        assert direct.at(k)[1] == gap
        assert [u.__self__.name for u in direct.at(k)[0]] == want


def test_no_blocks_means_no_updates():
    due, gap = Schedule([], []).at(7)
    assert due == () and gap > 10**9


def test_in_chunk_blocks_are_due_but_do_not_cut_chunks():
    blocks = [_B(n) for n in "abc"]
    steps = [1, 2, 5]
    table = Schedule(blocks, steps, in_chunk=[True, False, False])
    for k in range(40):
        due, gap = table.at(k)
        assert [u.__self__.name for u in due] == [
            b.name for b, m in zip(blocks, steps, strict=True) if k % m == 0
        ]
        assert gap == min((k // m + 1) * m for m in (2, 5)) - k
    due, gap = Schedule(blocks[:1], [1], in_chunk=[True]).at(3)
    assert len(due) == 1 and gap > 10**9  # nothing cuts the chunk
