"""The one recorder of a run: every recorded variable passes through it.

The compiled kernel writes the plant's rows (state, loads, wave elevation and, for
quasi-static lines, the fairlead and anchor tensions) on the output grid into the arrays
held here; the blocks' recorded signals are sampled from the bus as zero-order-hold series
(:meth:`Recorder.hold`, one copy of the bus's recorded region per output row). Line
tensions have one record whatever the mooring type: the kernel's for quasi-static lines, the
dynamic-lines block's signals for lumped-mass lines.
"""

from __future__ import annotations

import numpy as np

from posmoor.signals import Bus, Signal
from posmoor.simulation import kernel as K

#: Bus signals that feed the recorder's line-tension record instead of a variable of their own
_TENSIONS = ("line_tension_fairlead", "line_tension_anchor")


class Recorder:
    """Arrays of one run on the output grid (rows ``0 .. n_out - 1``, every ``stride`` steps).

    Parameters
    ----------
    n_out : int
        Output rows.
    stride : int
        Plant steps per output row.
    n_lines : int
        Quasi-static lines the kernel reports tensions of (0: none).
    signals : dict
        Every wired signal; those with ``record`` and a block producer are recorded.
    producers : dict
        Signal name -> producer (``"plant"`` for the plant's own).
    bus : Bus
    """

    def __init__(
        self,
        n_out: int,
        stride: int,
        n_lines: int,
        signals: dict[str, Signal],
        producers: dict[str, str],
        bus: Bus,
    ):
        self.stride = int(stride)
        self.x = np.full((n_out, 12), np.nan)
        self.loads = np.full((n_out, K.N_LOADS, 6), np.nan)
        self.zeta = np.full(n_out, np.nan)
        self._dyn = all(n in bus for n in _TENSIONS)
        n_t = bus[_TENSIONS[0]].shape[0] if self._dyn else n_lines
        #: (n_out, lines, 2): fairlead, anchor [N]
        self.tensions = np.full((n_out, n_t, 2), np.nan)
        self._kernel_tensions = self.tensions if not self._dyn else np.full((n_out, 0, 2), np.nan)
        self.signals = {
            n: s
            for n, s in bus.specs.items()
            if s.record and producers.get(n) != "plant" and n not in _TENSIONS
        }
        self._bus = bus
        self._region = bus.buffer[: bus.n_recorded]  # every recorded signal, contiguous
        self._table = np.full((n_out, bus.n_recorded), np.nan)

    @property
    def kernel_tensions(self) -> np.ndarray:
        """The array the kernel writes quasi-static tensions into ((n_out, 0, 2) if none)."""
        return self._kernel_tensions

    @property
    def table(self) -> np.ndarray:
        """(n_out, recorded bus entries): the bus's recorded region on every output row."""
        return self._table

    @property
    def region(self) -> np.ndarray:
        """The bus's recorded signals, one contiguous view of its buffer (what a row holds)."""
        return self._region

    def hold(self, k0: int, k1: int) -> None:
        """Record the bus values (constant over plant steps ``k0 .. k1 - 1``) on their rows."""
        r0, r1 = -(-k0 // self.stride), -(-k1 // self.stride)
        if r1 > r0:
            self._table[r0:r1] = self._region

    def hold_row(self, row: int) -> None:
        """Record the bus values on one row (the final state's)."""
        self._table[row] = self._region

    def series(self, name: str, rows: int) -> np.ndarray:
        """The recorded series of one bus signal, (rows, *shape)."""
        a, b = self._bus.offsets[name]
        return self._table[:rows, a:b].reshape(rows, *self._bus.specs[name].shape)

    def rows_done(self, k_done: int, completed: bool) -> int:
        """Rows holding data after ``k_done`` steps (at least one)."""
        n_out = self.x.shape[0]
        rows = min(n_out, k_done // self.stride + (1 if completed else 0))
        if not completed or rows < n_out:
            rows = max(1, min(rows, int(np.sum(np.isfinite(self.x[:, 0])))))
        return rows

    def variables(self, rows: int) -> dict:
        """The recorded block signals and line tensions as ``name -> (dims, data, attrs)``."""
        out = {
            n: (
                ("time", *s.dims),
                self.series(n, rows).copy(),
                {"units": s.units, "long_name": s.long_name},
            )
            for n, s in self.signals.items()
        }
        if self._dyn:
            for j, n in enumerate(_TENSIONS):
                self.tensions[:rows, :, j] = self.series(n, rows)
        if self.tensions.shape[1]:
            out["line_tension_fairlead"] = (
                ("time", "line"),
                self.tensions[:rows, :, 0],
                {"units": "N", "long_name": "line tension at the fairlead (node force magnitude)"},
            )
            out["line_tension_anchor"] = (
                ("time", "line"),
                self.tensions[:rows, :, 1],
                {"units": "N", "long_name": "line tension at the anchor"},
            )
        return out
