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
    diameter, mass_per_length, ea, ba : ndarray, shape (N,)
        Hydrodynamic (volume-equivalent) diameter [m], mass per length [kg/m], axial stiffness
        [N], internal damping BA [N s] (the same numbers as the posmoor model).
    cd_normal, cd_axial, ca_normal, ca_axial : ndarray, shape (N,)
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
    friction, fric_damp, stat_dyn_scale : float
        MoorDyn v2 options ``FrictionCoefficient`` [-], ``FricDamp`` and ``StatDynFricScale``
        [-] (0, 200, 1: MoorDyn's defaults, no friction). MoorDyn-C 2.7 applies to a node on
        the seabed the horizontal force ``min(FricDamp mu |v|, StatDynFricScale mu |B_z|)``
        against its velocity, with ``B_z`` the seabed's normal force: ``FricDamp`` is a
        damping per node [N s/m], not scaled by the normal force, so at its default the
        friction saturates only above ``|B_z| / 200`` m/s (hundreds of m/s for a chain
        node) and is in effect a weak linear damper. posmoor's ``friction_velocity`` v_c is
        its Coulomb law's regularisation, ``mu |B_z| min(|v| / v_c, 1)``: the two coincide
        with ``FricDamp = |B_z| / v_c`` on the laid nodes.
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
    friction: float = 0.0
    fric_damp: float = 200.0
    stat_dyn_scale: float = 1.0
    _system: object = field(default=None, init=False, repr=False)
    _tmpdir: object = field(default=None, init=False, repr=False)

    @classmethod
    def from_lumped(cls, lines, **kwargs) -> MoorDynPeer:
        """The MoorDyn twin of a ``LumpedMassLines`` (same lines, segments, coefficients)."""
        return cls(
            anchors=lines.r[:, 0, :].copy(),
            fairleads=lines.r[:, -1, :].copy(),
            length=lines.seg_length * lines.n_segments,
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

    def input_text(self) -> str:
        """The MoorDyn v2 input file."""
        n = self.n_lines
        out = [
            "--------------------- MoorDyn Input File (posmoor peer) ---------------------",
            "generated by posmoor.mooring.moordyn_peer",
            "----------------------- LINE TYPES ------------------------------------------",
            "TypeName Diam Mass/m EA BA/-zeta EI Cd Ca CdAx CaAx",
            "(name) (m) (kg/m) (N) (N-s/-) (N-m^2) (-) (-) (-) (-)",
        ]
        for i in range(n):
            out.append(
                f"type{i + 1} {_f(self.diameter[i])} {_f(self.mass_per_length[i])} "
                f"{_f(self.ea[i])} {_f(self.ba[i])} 0.0 {_f(self.cd_normal[i])} "
                f"{_f(self.ca_normal[i])} "
                f"{_f(self.cd_axial[i])} {_f(self.ca_axial[i])}"
            )
        out += [
            "---------------------- POINTS ----------------------------------------------",
            "ID Attachment X Y Z Mass Volume CdA Ca",
            "(#) (-) (m) (m) (m) (kg) (m^3) (m^2) (-)",
        ]
        anc = ned_to_md(self.anchors)
        fai = ned_to_md(self.fairleads)
        for i in range(n):
            a, f = anc[i], fai[i]
            out.append(f"{2 * i + 1} Fixed {_f(a[0])} {_f(a[1])} {_f(a[2])} 0 0 0 0")
            out.append(f"{2 * i + 2} Coupled {_f(f[0])} {_f(f[1])} {_f(f[2])} 0 0 0 0")
        out += [
            "---------------------- LINES -----------------------------------------------",
            "ID LineType AttachA AttachB UnstrLen NumSegs LineOutputs",
            "(#) (name) (#) (#) (m) (-) (-)",
        ]
        for i in range(n):
            out.append(
                f"{i + 1} type{i + 1} {2 * i + 1} {2 * i + 2} {_f(self.length[i])} "
                f"{self.n_segments} -"
            )
        out += [
            "---------------------- OPTIONS ---------------------------------------------",
            f"{_f(self.dt)} dtM",
            f"{self.scheme} tScheme",
            f"{_f(self.g)} g",
            f"{_f(self.rho_water)} rho",
            f"{_f(self.water_depth)} WtrDpth",
            f"{_f(self.kb)} kBot",
            f"{_f(self.cb)} cBot",
            f"{_f(self.friction)} FrictionCoefficient",
            f"{_f(self.fric_damp)} FricDamp",
            f"{_f(self.stat_dyn_scale)} StatDynFricScale",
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

        n = self.n_segments
        return np.array(
            [
                np.linalg.norm(moordyn.GetLineNodeForce(moordyn.GetLine(self._system, i + 1), n))
                for i in range(self.n_lines)
            ]
        )

    def node_positions(self, line: int) -> NDArray[np.float64]:
        """Node positions of line ``line`` (0-based), NED, shape (n+1, 3). [m]"""
        import moordyn

        ln = moordyn.GetLine(self._system, line + 1)
        return ned_to_md(
            np.array([moordyn.GetLineNodePos(ln, k) for k in range(self.n_segments + 1)])
        )

    def close(self) -> None:
        import moordyn

        if self._system is not None:
            with _quiet():
                moordyn.Close(self._system)
            self._system = None
        if self._tmpdir is not None:
            self._tmpdir.cleanup()
            self._tmpdir = None
