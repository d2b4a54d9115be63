"""Build and run a posmoor lumped-mass mooring system in MoorDyn v2 (the peer, Hall & Goupee 2015).

Peer code for validation (tests, benchmarks, a user's own check; it needs the ``moordyn``
wheel, imported only when a peer is initialised): it writes a MoorDyn-C input file for the same
lines, segments and coefficients as a ``posmoor.mooring.lumped.LumpedMassLines`` and drives its
coupled fairlead points through the ``moordyn`` Python wheel. MoorDyn works in a z-up frame
with the seabed at z = -depth; posmoor is NED (z down, seabed at z = +depth). The conversion (a
rotation of 180 deg about x: y -> -y, z -> -z) happens only here, at the boundary.
"""

from __future__ import annotations

import contextlib
import os
import tempfile
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

# NED <-> MoorDyn (x north, y west, z up): a proper rotation, its own inverse.
_FLIP = np.array([1.0, -1.0, -1.0])


def _f(x: float) -> str:
    # Full-precision, plain-Python formatting (numpy scalars repr as "np.float64(...)").
    return repr(float(x))


def ned_to_md(v: NDArray[np.float64]) -> NDArray[np.float64]:
    """NED vectors (..., 3) to MoorDyn's z-up frame (and back: the map is an involution)."""
    return np.asarray(v, dtype=float) * _FLIP


@contextlib.contextmanager
def _quiet():
    # The moordyn wheel prints a banner and IC progress on the C-level stdout: silence fd 1.
    fd = os.dup(1)
    with open(os.devnull, "w") as null:
        os.dup2(null.fileno(), 1)
        try:
            yield
        finally:
            os.dup2(fd, 1)
            os.close(fd)


@dataclass
class MoorDynPeer:
    """One MoorDyn system with a fixed anchor and a coupled fairlead point per line.

    Parameters
    ----------
    anchors, fairleads : ndarray, shape (N, 3)
        Anchor and initial fairlead positions, NED. [m]
    length : ndarray, shape (N,)
        Unstretched line lengths. [m]
    n_segments : int
        Segments per line.
    diameter, mass_per_length, ea, ba : ndarray, shape (N,) or (N, n)
        Hydrodynamic (volume-equivalent) diameter [m], mass per length [kg/m], axial stiffness
        [N], internal damping BA [N s] (the same numbers as the posmoor model), per line or per
        element: a line whose elements differ (a composition) is written as one MoorDyn line
        per run of equal elements, joined by free points.
    cd_normal, cd_axial, ca_normal, ca_axial : ndarray, shape (N,) or (N, n)
        Morison coefficients, with the same definitions in both codes (normal drag per
        diameter D, axial drag ``CdAx`` per perimeter pi D), so they are written as they are.
    water_depth : float
        [m]
    kb, cb : float
        Seabed stiffness [Pa/m] and damping [Pa s/m].
    dt : float
        MoorDyn internal step dtM. [s]
    scheme : str
        MoorDyn ``tScheme`` (RK2 is its default).
    ic_threshold : float
        ``threshIC``; must be tight (1e-9) or MoorDyn reports convergence on a wrong state
        (references.md).
    rho_water, g : float
        [kg/m^3], [m/s^2]
    seg_length : ndarray, shape (N, n), optional
        Element lengths (default ``length / n_segments``). [m]
    point_mass, point_volume : ndarray, shape (N, n+1), optional
        Clump weights and buoys at the nodes where sublines join (MoorDyn free points with
        this mass [kg] and volume [m^3], CdA = Ca = 0).
    nodes : ndarray, shape (N, n+1, 3), optional
        Node positions (NED) that place the free points where sublines join, e.g. posmoor's
        settled state (default: on the anchor-fairlead chord; MoorDyn's IC solver then has
        far to go). [m]
    """

    anchors: NDArray[np.float64]
    fairleads: NDArray[np.float64]
    length: NDArray[np.float64]
    n_segments: int
    diameter: NDArray[np.float64]
    mass_per_length: NDArray[np.float64]
    ea: NDArray[np.float64]
    ba: NDArray[np.float64]
    cd_normal: NDArray[np.float64]
    cd_axial: NDArray[np.float64]
    ca_normal: NDArray[np.float64]
    ca_axial: NDArray[np.float64]
    water_depth: float
    kb: float = 3.0e6
    cb: float = 3.0e5
    dt: float = 0.005
    scheme: str = "RK2"
    ic_threshold: float = 1e-9
    ic_tmax: float = 300.0
    rho_water: float = 1025.0
    g: float = 9.81
    seg_length: NDArray[np.float64] | None = None
    point_mass: NDArray[np.float64] | None = None
    point_volume: NDArray[np.float64] | None = None
    nodes: NDArray[np.float64] | None = None
    _system: object = field(default=None, init=False, repr=False)
    _tmpdir: object = field(default=None, init=False, repr=False)

    @classmethod
    def from_lumped(cls, lines, **kwargs) -> MoorDynPeer:
        """The MoorDyn twin of a ``LumpedMassLines`` (same lines, segments, coefficients, point
        loads; a load-strain table is refused, MoorDyn's nonlinear EA files are not written)."""
        if np.any(lines._ls_n > 0):
            raise ValueError(
                "MoorDynPeer: elements with a load-strain table are not written (MoorDyn's "
                "nonlinear EA lookup files are not supported by the peer); use a linear EA"
            )
        return cls(
            anchors=lines.r[:, 0, :].copy(),
            fairleads=lines.r[:, -1, :].copy(),
            nodes=lines.r.copy(),
            length=lines.seg_length.sum(axis=1),
            seg_length=lines.seg_length.copy(),
            point_mass=lines.point_mass.copy(),
            point_volume=(lines.point_mass * lines.g - lines.point_weight)
            / (lines.rho_water * lines.g),
            n_segments=lines.n_segments,
            diameter=lines.diameter.copy(),
            mass_per_length=lines.mass_per_length.copy(),
            ea=lines.ea.copy(),
            ba=lines.ba.copy(),
            cd_normal=lines.cd_normal.copy(),
            cd_axial=lines.cd_axial.copy(),
            ca_normal=lines.ca_normal.copy(),
            ca_axial=lines.ca_axial.copy(),
            water_depth=lines.water_depth,
            kb=lines.kb,
            cb=lines.cb,
            rho_water=lines.rho_water,
            g=lines.g,
            **kwargs,
        )

    @property
    def n_lines(self) -> int:
        return len(self.length)

    def _element(self, name: str) -> NDArray[np.float64]:
        # A per-line or per-element property as (N, n).
        v = np.asarray(getattr(self, name), dtype=float)
        return np.broadcast_to(v[:, None] if v.ndim == 1 else v, (self.n_lines, self.n_segments))

    def _runs(self) -> list[list[tuple[int, int, int]]]:
        """Per line, the runs of equal elements: (first element, last + 1, type index)."""
        props = ("diameter", "mass_per_length", "ea", "ba", "cd_normal", "ca_normal",
                 "cd_axial", "ca_axial")  # fmt: skip
        cols = np.stack([self._element(p) for p in props], axis=-1)
        seg = self._seg()
        nn = self.n_segments + 1
        pm = np.zeros((self.n_lines, nn)) if self.point_mass is None else self.point_mass
        pv = np.zeros((self.n_lines, nn)) if self.point_volume is None else self.point_volume
        self._types: list[NDArray[np.float64]] = []
        out = []
        for i in range(self.n_lines):
            runs = []
            k0 = 0
            for k in range(1, self.n_segments + 1):
                if (
                    k == self.n_segments
                    or pm[i, k] != 0.0
                    or pv[i, k] != 0.0
                    or not (np.array_equal(cols[i, k], cols[i, k0]) and seg[i, k] == seg[i, k0])
                ):
                    known = [
                        t for t, row in enumerate(self._types) if np.array_equal(row, cols[i, k0])
                    ]
                    if not known:
                        self._types.append(cols[i, k0])
                    runs.append((k0, k, known[0] if known else len(self._types) - 1))
                    k0 = k
            out.append(runs)
        return out

    def _seg(self) -> NDArray[np.float64]:
        if self.seg_length is not None:
            return np.asarray(self.seg_length, dtype=float)
        return np.repeat((np.asarray(self.length) / self.n_segments)[:, None], self.n_segments, 1)

    def input_text(self) -> str:
        """The MoorDyn v2 input file."""
        n = self.n_lines
        runs = self._runs()
        out = [
            "--------------------- MoorDyn Input File (posmoor peer) ---------------------",
            "generated by posmoor.mooring.moordyn_peer",
            "----------------------- LINE TYPES ------------------------------------------",
            "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
            "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
        ]
        for t, (d, m, ea, ba, cdn, can, cdt, cat) in enumerate(self._types):
            out.append(
                f"type{t + 1} {_f(d)} {_f(m)} {_f(ea)} {_f(ba)} 0.0 {_f(cdn)} {_f(can)} "
                f"{_f(cdt)} {_f(cat)}"
            )
        out += [
            "---------------------- POINTS ----------------------------------------------",
            "ID Attachment X Y Z Mass Volume CdA Ca",
            "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)",
        ]
        anc = ned_to_md(self.anchors)
        fai = ned_to_md(self.fairleads)
        pm = np.zeros((n, self.n_segments + 1)) if self.point_mass is None else self.point_mass
        pv = np.zeros((n, self.n_segments + 1)) if self.point_volume is None else self.point_volume
        # Point numbering: every line's anchor and fairlead first (2i+1, 2i+2, so that the
        # coupled points come in line order), then the free joints.
        lines_out = []
        free = []
        pid = 2 * n
        self._top_line = []
        for i in range(n):
            a, f = anc[i], fai[i]
            out.append(f"{2 * i + 1} Fixed {_f(a[0])} {_f(a[1])} {_f(a[2])} 0 0 0 0")
            out.append(f"{2 * i + 2} Coupled {_f(f[0])} {_f(f[1])} {_f(f[2])} 0 0 0 0")
            seg = self._seg()[i]
            lo = 2 * i + 1
            for j, (k0, k1, t) in enumerate(runs[i]):
                if j == len(runs[i]) - 1:
                    hi = 2 * i + 2
                else:
                    pid += 1
                    hi = pid
                    # joint position: the given node, or on the anchor-fairlead chord (MoorDyn
                    # finds the static state itself from its IC solver)
                    if self.nodes is not None:
                        x = ned_to_md(self.nodes[i, k1])
                    else:
                        x = a + (f - a) * float(seg[:k1].sum() / seg.sum())
                    free.append(
                        f"{hi} Free {_f(x[0])} {_f(x[1])} {_f(x[2])} {_f(pm[i, k1])} "
                        f"{_f(pv[i, k1])} 0 0"
                    )
                lines_out.append((t, lo, hi, float(seg[k0:k1].sum()), k1 - k0))
                lo = hi
            self._top_line.append(len(lines_out))
        out += free
        out += [
            "---------------------- LINES -----------------------------------------------",
            "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
            "(#) (name) (#) (#) (m) (-) (-)",
        ]
        self._sublines = lines_out
        for j, (t, lo, hi, length, nseg) in enumerate(lines_out):
            out.append(f"{j + 1} type{t + 1} {lo} {hi} {_f(length)} {nseg} -")
        out += [
            "---------------------- OPTIONS ---------------------------------------------",
            f"{_f(self.dt)} dtM",
            f"{self.scheme} tScheme",
            f"{_f(self.g)} g",
            f"{_f(self.rho_water)} rho",
            f"{_f(self.water_depth)} WtrDpth",
            f"{_f(self.kb)} kBot",
            f"{_f(self.cb)} cBot",
            "1.0 dtIC",
            f"{_f(self.ic_tmax)} TmaxIC",
            f"{_f(self.ic_threshold)} threshIC",
            "0 writeLog",
            "1 disableOutput",
            "1 disableOutTime",
            "------------------------- need this line -----------------------------------",
        ]
        return "\n".join(out) + "\n"

    def init(self) -> None:
        """Write the input file in a temporary directory, create and initialise MoorDyn."""
        import moordyn

        self._tmpdir = tempfile.TemporaryDirectory(prefix="posmoor_moordyn_")
        path = os.path.join(self._tmpdir.name, "lines.txt")
        with open(path, "w") as fh:
            fh.write(self.input_text())
        with _quiet():
            self._system = moordyn.Create(path)
            x = ned_to_md(self.fairleads).ravel().tolist()
            moordyn.Init(self._system, x, [0.0] * len(x))

    def step(
        self, t: float, dt: float, pos0: NDArray[np.float64], pos1: NDArray[np.float64]
    ) -> NDArray[np.float64]:
        """Advance one coupling step on the straight path pos0 -> pos1 (NED, shape (N, 3)).

        MoorDyn moves a coupled point as x + xd (t' - t) over the step, so xd is the chord
        velocity (pos1 - pos0)/dt: both codes then see the same fairlead path.

        Returns
        -------
        ndarray, shape (N, 3)
            Force of each line on its coupled point, NED. [N]
        """
        import moordyn

        x = ned_to_md(pos0).ravel().tolist()
        xd = (ned_to_md(pos1 - pos0) / dt).ravel().tolist()
        f = moordyn.Step(self._system, x, xd, t, dt)
        return ned_to_md(np.asarray(f, dtype=float).reshape(-1, 3))

    def fairlead_tensions(self) -> NDArray[np.float64]:
        """Magnitude of the fairlead node force of each line (``GetLineNodeForce`` at node n). [N]

        This is the tension that matches a catenary (conventions.md). MoorDyn's
        ``GetLineFairTen`` is the top segment's tension, without the node's half-segment weight
        (about 2 % lower on the north-sea line).
        """
        import moordyn

        out = []
        for i in range(self.n_lines):
            j = self._top_line[i]  # 1-based MoorDyn line of the fairlead's subline
            nseg = self._sublines[j - 1][4]
            ln = moordyn.GetLine(self._system, j)
            out.append(np.linalg.norm(moordyn.GetLineNodeForce(ln, nseg)))
        return np.array(out)

    def node_positions(self, line: int) -> NDArray[np.float64]:
        """Node positions of line ``line`` (0-based), NED, shape (n+1, 3). [m]"""
        import moordyn

        last = self._top_line[line]
        first = self._top_line[line - 1] + 1 if line > 0 else 1
        pts = []
        for j in range(first, last + 1):
            ln = moordyn.GetLine(self._system, j)
            nseg = self._sublines[j - 1][4]
            pts += [moordyn.GetLineNodePos(ln, k) for k in range(0 if j == first else 1, nseg + 1)]
        return ned_to_md(np.array(pts))

    def close(self) -> None:
        import moordyn

        if self._system is not None:
            with _quiet():
                moordyn.Close(self._system)
            self._system = None
        if self._tmpdir is not None:
            self._tmpdir.cleanup()
            self._tmpdir = None
