"""The public class: N dynamic lumped-mass lines with fixed anchors and prescribed fairleads."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.constants import GRAVITY, RHO_SEA
from posmoor.mooring.catenary import _eval_suspended, catenary_profile, solve_catenary
from posmoor.mooring.composition import solve_composition
from posmoor.mooring.line_types import LineComposition, LineType
from posmoor.mooring.lumped import composed, packed
from posmoor.mooring.lumped.composed import ComposedData, composed_energy
from posmoor.mooring.lumped.kernels import lumped_energy
from posmoor.mooring.lumped.packed import LineData
from posmoor.mooring.lumped.stability import rk2_stable_dt


def _per_line(value, n: int, name: str) -> NDArray[np.float64]:
    arr = np.broadcast_to(np.asarray(value, dtype=float), (n,)).copy()
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name}={value!r} must be finite")
    return arr


def _per_element(value, n_lines: int, n: int, name: str) -> NDArray[np.float64]:
    """A per-line (L,) or per-element (L, n) property as a contiguous (L, n) array."""
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 1:
        arr = arr[:, None] if arr.shape[0] == n_lines else arr[None, :]
    try:
        out = np.ascontiguousarray(np.broadcast_to(arr, (n_lines, n)), dtype=float).copy()
    except ValueError:
        raise ValueError(
            f"{name} has shape {np.shape(value)}; give one value, one per line ({n_lines}) or "
            f"one per element, shape ({n_lines}, {n})"
        ) from None
    if not np.all(np.isfinite(out)):
        raise ValueError(f"{name}={value!r} must be finite")
    return out


def element_counts(lengths: Sequence[float], n_segments: int) -> list[int]:
    """Elements per composition segment: proportional to its length (largest remainder), at
    least one each, ``n_segments`` in all, so that element lengths are as even as the
    segments allow.

    Raises
    ------
    ValueError
        When ``n_segments`` is smaller than the number of composition segments.
    """
    lengths = [float(x) for x in lengths]
    if n_segments < len(lengths):
        raise ValueError(
            f"n_segments={n_segments!r} is fewer than the {len(lengths)} segments of the line "
            "composition; each needs at least one element"
        )
    total = sum(lengths)
    raw = [n_segments * x / total for x in lengths]
    counts = [max(1, math.floor(r)) for r in raw]
    while sum(counts) > n_segments:  # the minimum of one pushed the sum over: trim the longest
        j = max(range(len(counts)), key=lambda m: counts[m] - raw[m] if counts[m] > 1 else -1e9)
        counts[j] -= 1
    while sum(counts) < n_segments:
        j = max(range(len(counts)), key=lambda m: raw[m] - counts[m])
        counts[j] += 1
    return counts


class LumpedMassLines:
    """N dynamic lumped-mass mooring lines with fixed anchors and prescribed fairleads (NED).

    State and properties are plain arrays so that the simulation engine can call the Numba
    core (``lumped_advance``) directly from compiled code; this class owns them and offers the
    Python-level API. Build it with ``from_catenary``.

    Time stepping: an IMEX midpoint rule (``lumped_advance``), sub-stepped inside the vessel
    step with the fairlead position and velocity interpolated linearly. Every force is taken
    explicitly with the midpoint (RK2) rule, MoorDyn's default scheme, except the seabed
    damper and friction, which are linear in the node velocity and taken implicitly
    (trapezoidal). Why: with MoorDyn's seabed damping (3e5 Pa s/m) a laid chain node has an
    eigenvalue near -270 1/s, which caps a fully explicit RK2 step at 7 ms (MoorDyn runs at
    5 ms); taken implicitly it sets no limit, and the step is then bounded by the axial waves
    (the highest axial mode, omega = 2 c / l0 with c = sqrt(EA/m) about 2 km/s for chain) and
    the seabed spring: ``rk2_stable_dt`` gives 34 ms for the north-sea chain in 68 m
    segments, and the default sub-step is 0.8 of it. Semi-implicit (symplectic) Euler would
    halve the force evaluations but is first order in the velocity forces (Kelvin-Voigt
    damping, drag) and unstable on the strongly damped slack segments at this step; RK4 costs
    twice the evaluations for a stability interval only 1.4 times longer. Second order in
    time: the energy error of a conservative run falls at least as dt^2 (about dt^3 measured,
    as RK2's energy error on oscillations is |R(i y)|^2 - 1 = y^4/4 per step).

    Attributes
    ----------
    r, v : ndarray, shape (L, n+1, 3)
        Node positions [m] and velocities [m/s], NED, anchor first.
    seg_length, ea, ba, mass_per_length, wet_weight, diameter : ndarray, shape (L, n)
        Per element: unstretched length [m], EA [N], BA [N s], mass [kg/m], submerged weight
        [N/m], hydrodynamic diameter [m] (uniform along a homogeneous line; those of the
        composition's segment an element lies in otherwise, see ``from_compositions``).
    cd_normal, cd_axial, ca_normal, ca_axial : ndarray, shape (L, n)
        Morison coefficients with MoorDyn's definitions (``Cd``, ``CdAx``, ``Ca``, ``CaAx``):
        normal drag per projected area D, axial drag per surface area pi D (thesis eq.
        2.16a/b), so a MoorDyn or MoorPy line type means the same here.
    mu : ndarray, shape (L,)
        Seabed friction coefficient of each line [-] (its line type's ``seabed_friction``; a
        composition's anchor segment's, the one that lies on the seabed).
    point_mass, point_weight : ndarray, shape (L, n+1)
        Point load at each node (clump weights, buoys at a composition's joints): mass [kg]
        and net weight, positive down [N].
    water_depth, kb, cb, v_fric : float
        Seabed depth [m], stiffness [Pa/m], damping [Pa s/m], friction saturation speed
        [m/s] (MoorDyn v2's 1 / FricDamp).
    stick : ndarray, shape (L, n+1, 2)
        Horizontal deflection of every laid node from its stick point (static friction). [m]
    current : ndarray, shape (3,)
        Uniform current velocity (NED). [m/s]
    dt : float
        Largest sub-step; ``step`` uses ceil(dt_vessel/dt) equal sub-steps. [s]
    free_end : ndarray of bool, shape (L,)
        Released lines.
    t : float
        Time of the state. [s]
    """

    def __init__(
        self,
        r: NDArray[np.float64],
        seg_length: NDArray[np.float64],
        ea: NDArray[np.float64],
        ba: NDArray[np.float64],
        mass_per_length: NDArray[np.float64],
        diameter: NDArray[np.float64],
        cd_normal: NDArray[np.float64],
        cd_axial: NDArray[np.float64],
        ca_normal: NDArray[np.float64],
        ca_axial: NDArray[np.float64],
        water_depth: float,
        *,
        current: ArrayLike = (0.0, 0.0),
        seabed_stiffness: float = 3.0e6,
        seabed_damping: float = 3.0e5,
        seabed_friction: float | ArrayLike = 0.0,
        friction_velocity: float = 0.005,
        rho_water: float = RHO_SEA,
        g: float = GRAVITY,
        dt: float | None = None,
        point_mass: ArrayLike | None = None,
        point_weight: ArrayLike | None = None,
        load_strain: Sequence[Sequence[tuple | None]] | None = None,
    ) -> None:
        self.r = np.ascontiguousarray(r, dtype=float)
        n_lines, nn = self.r.shape[0], self.r.shape[1]
        ne = nn - 1
        self.v = np.zeros_like(self.r)
        self.seg_length = _per_element(seg_length, n_lines, ne, "seg_length")
        self.ea = _per_element(ea, n_lines, ne, "ea")
        self.ba = _per_element(ba, n_lines, ne, "ba")
        self.mass_per_length = _per_element(mass_per_length, n_lines, ne, "mass_per_length")
        self.diameter = _per_element(diameter, n_lines, ne, "diameter")
        self.cd_normal = _per_element(cd_normal, n_lines, ne, "cd_normal")
        self.cd_axial = _per_element(cd_axial, n_lines, ne, "cd_axial")
        self.ca_normal = _per_element(ca_normal, n_lines, ne, "ca_normal")
        self.ca_axial = _per_element(ca_axial, n_lines, ne, "ca_axial")
        # Point loads at nodes (clump weights, buoys): mass and net weight, positive down.
        self.point_mass = np.zeros((n_lines, nn))
        self.point_weight = np.zeros((n_lines, nn))
        if point_mass is not None:
            self.point_mass[:] = np.asarray(point_mass, dtype=float)
        if point_weight is not None:
            self.point_weight[:] = np.asarray(point_weight, dtype=float)
        if not (np.all(np.isfinite(self.point_mass)) and np.all(self.point_mass >= 0.0)):
            raise ValueError("point_mass must be finite and >= 0 kg at every node")
        if not np.all(np.isfinite(self.point_weight)):
            raise ValueError("point_weight must be finite at every node")
        self._pnt = np.ascontiguousarray(np.stack((self.point_mass, self.point_weight), axis=-1))
        # Load-strain tables per element (fibre ropes), padded: rows (strain, tension).
        tables = [[None] * ne for _ in range(n_lines)] if load_strain is None else load_strain
        k_max = max([2] + [len(t[0]) for row in tables for t in row if t is not None])
        self._ls_tab = np.zeros((n_lines, ne, k_max, 2))
        self._ls_n = np.zeros((n_lines, ne), dtype=np.int64)
        for i, row in enumerate(tables):
            for k, tab in enumerate(row):
                if tab is not None:
                    m = len(tab[0])
                    self._ls_tab[i, k, :m, 0] = tab[0]
                    self._ls_tab[i, k, :m, 1] = tab[1]
                    self._ls_n[i, k] = m
        self.rho_water = float(rho_water)
        self.g = float(g)
        # Submerged weight from the same diameter that carries buoyancy and added mass (the
        # volume-equivalent one), so that w = (m - rho A) g exactly as in eq. 2.15.
        area = 0.25 * np.pi * self.diameter**2
        self.wet_weight = (self.mass_per_length - rho_water * area) * g
        self.water_depth = float(water_depth)
        self.kb = float(seabed_stiffness)
        self.cb = float(seabed_damping)
        self.mu = _per_line(seabed_friction, n_lines, "seabed_friction")
        if np.any(self.mu < 0.0):
            raise ValueError(f"seabed_friction={seabed_friction!r} must be >= 0")
        self.v_fric = float(friction_velocity)
        if not (math.isfinite(self.v_fric) and self.v_fric > 0.0):
            raise ValueError(f"friction_velocity={friction_velocity!r} must be > 0 m/s")
        cur = np.zeros(3)
        c_in = np.asarray(current, dtype=float).ravel()
        cur[: c_in.size] = c_in
        self.current = cur
        self.free_end = np.zeros(n_lines, dtype=np.bool_)
        self.t = 0.0
        if dt is not None and not (math.isfinite(dt) and dt > 0.0):
            raise ValueError(f"dt={dt!r} must be a sub-step > 0 s")
        self.dt = float(dt) if dt is not None else 0.8 * self.stable_dt()
        if not self.dt > 0.0:
            # RK2 amplifies every undamped oscillation: the axial modes need internal damping
            # and the seabed spring needs its damper, or no step is stable
            raise ValueError(
                f"no stable sub-step: internal damping ba={np.unique(self.ba).tolist()!r} N s and "
                f"seabed_damping={self.cb!r} Pa s/m must both be > 0 for the explicit RK2 "
                "scheme, or give dt explicitly"
            )
        self._r_mid = np.empty_like(self.r)
        self._v_mid = np.empty_like(self.r)
        self._fnet = np.zeros_like(self.r)
        self._acc = np.zeros_like(self.r)
        self.stick = np.zeros((n_lines, self.n_segments + 1, 2))
        self._damp = np.zeros((n_lines, self.n_segments + 1, 3))
        self._segf = np.empty((n_lines, self.n_segments, 8))
        self._rig = np.zeros((n_lines, 3))
        self._t_fair = np.zeros(n_lines)
        self._t_anchor = np.zeros(n_lines)
        # Packed for the compiled kernels (one structref, see posmoor.mooring.lumped.packed):
        # it shares these arrays; the scalars are fixed from here on. Lines that are uniform
        # along their length (no composition, no point load) run on the homogeneous kernels
        # with per-line arrays, the others on the per-element ones (lumped.composed, which
        # explains why there are two).
        per_line = (
            self.seg_length, self.ea, self.ba, self.mass_per_length, self.wet_weight,
            self.diameter, self.cd_normal, self.cd_axial, self.ca_normal, self.ca_axial,
        )  # fmt: skip
        self.composed = bool(
            np.any(self._ls_n > 0)
            or np.any(self._pnt != 0.0)
            or any(np.any(a != a[:, :1]) for a in per_line)
        )
        work = (
            self.rho_water, self.water_depth, self.kb, self.cb, self.mu, self.v_fric,
            self.stick, self.current, self.free_end, self._r_mid, self._v_mid, self._fnet,
            self._acc, self._damp, self._segf, self._rig, self._t_fair, self._t_anchor,
        )  # fmt: skip
        if self.composed:
            self._kernels = composed
            self._data = ComposedData(*per_line, self._pnt, self._ls_tab, self._ls_n, *work)
        else:
            self._kernels = packed
            #: the per-line property arrays the homogeneous kernels take
            self._line_arrays = tuple(np.ascontiguousarray(a[:, 0]) for a in per_line)
            self._data = LineData(*self._line_arrays, *work)
        self._update_forces()

    # ---- construction ----------------------------------------------------------------------

    @classmethod
    def from_catenary(
        cls,
        anchors: ArrayLike,
        fairleads: ArrayLike,
        length: float | ArrayLike,
        line_type: LineType | Sequence[LineType],
        n_segments: int,
        water_depth: float,
        current: ArrayLike = (0.0, 0.0),
        *,
        damping_ratio: float = 0.5,
        internal_damping: float | ArrayLike | None = None,
        seabed_stiffness: float = 3.0e6,
        seabed_damping: float = 3.0e5,
        seabed_friction: float | ArrayLike | None = None,
        friction_velocity: float = 0.005,
        rho_water: float = RHO_SEA,
        g: float = GRAVITY,
        dt: float | None = None,
    ) -> LumpedMassLines:
        """Lines whose nodes start on the static elastic catenary, at rest.

        Parameters
        ----------
        anchors, fairleads : array_like, shape (L, 3)
            Anchor and fairlead positions, NED. An anchor at z = water_depth lies on the seabed
            (the catenary then has touchdown). [m]
        length : float or array_like, shape (L,)
            Unstretched line length. [m]
        line_type : LineType or sequence of LineType
            One per line, or one for all. Uses ``mass_per_length``, ``d_volume`` (for
            buoyancy, drag and added mass), ``ea``, ``cd_normal``, ``cd_axial``, ``ca_normal``,
            ``ca_axial`` and ``seabed_friction``.
        n_segments : int
            Segments per line (>= 2).
        water_depth : float
            Seabed depth. [m]
        current : array_like, shape (2,) or (3,)
            Uniform current velocity vector (north, east[, down]). [m/s]
        damping_ratio : float
            Internal damping as a fraction of critical for the highest axial mode of the
            discretised line: BA = zeta l0 sqrt(EA m) (the axial modes of ``rk2_stable_dt``).
            0.5 keeps the highest axial modes well damped and leaves the largest stable step
            (about 35 ms for 68 m chain segments; at 0.8 the slack-segment damper halves it).
            Ignored when ``internal_damping`` is given. [-]
        internal_damping : float or array_like, optional
            BA, the Kelvin-Voigt coefficient (axial force per strain rate). [N s]
        seabed_stiffness, seabed_damping : float
            Per unit contact area (D times length); MoorDyn's defaults. [Pa/m], [Pa s/m]
        seabed_friction : float or array_like, optional
            Seabed friction coefficient per line (0: off); default each line type's
            ``seabed_friction``, the value the quasi-static catenary uses, so both models
            start from the same state. The initial catenary uses the same value. [-]
        friction_velocity : float
            Sliding speed at which friction saturates: MoorDyn v2's 1 / FricDamp (its default
            FricDamp is 200 s/m; Housner et al. 2022). [m/s]
        rho_water, g : float
            [kg/m^3], [m/s^2]
        dt : float, optional
            Largest sub-step [s]; default 0.8 x ``stable_dt()``.

        Returns
        -------
        LumpedMassLines
        """
        anc = np.atleast_2d(np.asarray(anchors, dtype=float))
        fai = np.atleast_2d(np.asarray(fairleads, dtype=float))
        if anc.shape != fai.shape or anc.shape[1] != 3:
            raise ValueError(
                f"anchors {anc.shape} and fairleads {fai.shape} must both have shape (L, 3)"
            )
        n_lines = anc.shape[0]
        if int(n_segments) < 2:
            raise ValueError(f"n_segments={n_segments!r} must be >= 2")
        n_segments = int(n_segments)
        lengths = _per_line(length, n_lines, "length")
        types = [line_type] * n_lines if isinstance(line_type, LineType) else list(line_type)
        if len(types) != n_lines:
            raise ValueError(f"{len(types)} line types given for {n_lines} lines")
        mass = np.array([lt.mass_per_length for lt in types])
        diam = np.array([lt.d_volume for lt in types])
        ea = np.array([lt.ea for lt in types])
        wet = (mass - rho_water * 0.25 * np.pi * diam**2) * g
        if seabed_friction is None:
            mu = np.array([lt.seabed_friction for lt in types])
        else:
            mu = _per_line(seabed_friction, n_lines, "seabed_friction")
        seg = lengths / n_segments
        if internal_damping is None:
            ba = damping_ratio * seg * np.sqrt(ea * mass)
        else:
            ba = _per_line(internal_damping, n_lines, "internal_damping")
        r = np.empty((n_lines, n_segments + 1, 3))
        for i in range(n_lines):
            r[i] = _catenary_nodes(
                anc[i], fai[i], lengths[i], ea[i], wet[i], mu[i], water_depth,
                n_segments,
            )  # fmt: skip
        return cls(
            r,
            seg,
            ea,
            ba,
            mass,
            diam,
            [lt.cd_normal for lt in types],
            [lt.cd_axial for lt in types],
            [lt.ca_normal for lt in types],
            [lt.ca_axial for lt in types],
            water_depth,
            current=current,
            seabed_stiffness=seabed_stiffness,
            seabed_damping=seabed_damping,
            seabed_friction=mu,
            friction_velocity=friction_velocity,
            rho_water=rho_water,
            g=g,
            dt=dt,
        )

    @classmethod
    def from_compositions(
        cls,
        anchors: ArrayLike,
        fairleads: ArrayLike,
        compositions: Sequence[LineComposition],
        n_segments: int,
        water_depth: float,
        current: ArrayLike = (0.0, 0.0),
        *,
        damping_ratio: float = 0.5,
        seabed_stiffness: float = 3.0e6,
        seabed_damping: float = 3.0e5,
        seabed_friction: float | ArrayLike | None = None,
        friction_velocity: float = 0.005,
        rho_water: float = RHO_SEA,
        g: float = GRAVITY,
        dt: float | None = None,
    ) -> LumpedMassLines:
        """Multi-segment lines (chain, wire, polyester; clump weights and buoys at the joints)
        whose nodes start on the static multi-segment catenary, at rest.

        Each composition segment gets elements in proportion to its length
        (:func:`element_counts`), at least one, ``n_segments`` per line in all, so that every
        joint is a node. An element carries its segment's EA (or load-strain table), mass,
        diameter and Morison coefficients (MoorDyn's definitions, as ``from_catenary``); the
        internal damping is ``damping_ratio`` of critical for the element, BA = zeta l0
        sqrt(EA m), per segment. A point load is a lumped mass and net weight at its joint's
        node (a MoorDyn point with Ca = CdA = 0). The nodes start on the quasi-static
        composition (:func:`posmoor.mooring.composition.solve_composition`), each element's
        end on the suspended catenary of its segment (an element with a table with its secant
        EA), so ``settle`` has only the discretisation to remove.

        Parameters
        ----------
        anchors, fairleads : array_like, shape (L, 3)
            NED. [m]
        compositions : sequence of LineComposition
            One per line, segments from the anchor.
        n_segments : int
            Elements per line (at least the number of composition segments, and >= 2).
        water_depth : float
            [m]
        current : array_like, shape (2,) or (3,)
            [m/s]
        damping_ratio, seabed_stiffness, seabed_damping, friction_velocity, rho_water, g, dt
            As for ``from_catenary``.
        seabed_friction : float or array_like, optional
            Per line; default the anchor segment's ``seabed_friction``. [-]

        Returns
        -------
        LumpedMassLines
        """
        anc = np.atleast_2d(np.asarray(anchors, dtype=float))
        fai = np.atleast_2d(np.asarray(fairleads, dtype=float))
        comps = list(compositions)
        if anc.shape != fai.shape or anc.shape[1] != 3 or len(comps) != anc.shape[0]:
            raise ValueError(
                f"anchors {anc.shape}, fairleads {fai.shape} and {len(comps)} compositions: "
                "need (L, 3), (L, 3) and L"
            )
        n = int(n_segments)
        if n < 2:
            raise ValueError(f"n_segments={n_segments!r} must be >= 2")
        n_lines = len(comps)
        keys = ("seg", "ea", "ba", "m", "d", "cdn", "cdt", "can", "cat")
        el = {k: np.empty((n_lines, n)) for k in keys}
        pm = np.zeros((n_lines, n + 1))
        pw = np.zeros((n_lines, n + 1))
        tables: list[list[tuple | None]] = []
        r = np.empty((n_lines, n + 1, 3))
        for i, comp in enumerate(comps):
            counts = element_counts([sg.length for sg in comp.segments], n)
            row: list[tuple | None] = []
            j = 0
            joint_node = [0]
            for sg, c in zip(comp.segments, counts, strict=True):
                lt = sg.line_type
                l0 = sg.length / c
                sl = slice(j, j + c)
                el["seg"][i, sl] = l0
                el["ea"][i, sl] = lt.ea
                el["ba"][i, sl] = damping_ratio * l0 * math.sqrt(lt.ea * lt.mass_per_length)
                el["m"][i, sl] = lt.mass_per_length
                el["d"][i, sl] = lt.d_volume
                el["cdn"][i, sl] = lt.cd_normal
                el["cdt"][i, sl] = lt.cd_axial
                el["can"][i, sl] = lt.ca_normal
                el["cat"][i, sl] = lt.ca_axial
                row += [lt.load_strain] * c
                j += c
                joint_node.append(j)
            for p in comp.point_loads:
                pm[i, joint_node[p.joint]] += p.mass
                pw[i, joint_node[p.joint]] += p.net_weight(rho_water, g)
            tables.append(row)
            r[i] = _composition_nodes(comp, counts, anc[i], fai[i], water_depth, rho_water, g)
        if seabed_friction is None:
            mu = np.array([c.segments[0].line_type.seabed_friction for c in comps])
        else:
            mu = _per_line(seabed_friction, n_lines, "seabed_friction")
        return cls(
            r, el["seg"], el["ea"], el["ba"], el["m"], el["d"], el["cdn"], el["cdt"],
            el["can"], el["cat"], water_depth, current=current,
            seabed_stiffness=seabed_stiffness, seabed_damping=seabed_damping,
            seabed_friction=mu, friction_velocity=friction_velocity, rho_water=rho_water, g=g,
            dt=dt, point_mass=pm, point_weight=pw, load_strain=tables,
        )  # fmt: skip

    # ---- properties ------------------------------------------------------------------------

    @property
    def n_lines(self) -> int:
        return self.r.shape[0]

    @property
    def n_segments(self) -> int:
        return self.r.shape[1] - 1

    def stable_dt(self) -> float:
        """Largest stable RK2 sub-step over all lines (``rk2_stable_dt``). [s]"""
        # Per element (the materials of a composition differ); an element with a load-strain
        # table at its stiffest tangent (the table's steepest slope, which also holds beyond
        # it). Point masses only slow the joints' modes down, so they are left out (safe side).
        seen: dict[tuple, float] = {}
        for i in range(self.n_lines):
            for k in range(self.n_segments):
                ea = self.ea[i, k]
                m = self._ls_n[i, k]
                if m > 0:
                    tab = self._ls_tab[i, k, :m]
                    ea = max(ea, float(np.max(np.diff(tab[:, 1]) / np.diff(tab[:, 0]))))
                key = (
                    self.seg_length[i, k], ea, self.ba[i, k], self.mass_per_length[i, k],
                    self.diameter[i, k], self.ca_normal[i, k], self.ca_axial[i, k],
                )  # fmt: skip
                if key not in seen:
                    seen[key] = rk2_stable_dt(
                        *key, self.kb, self.cb, self.rho_water, self.n_segments
                    )
        return min(seen.values())

    def _update_forces(self) -> None:
        self._kernels.forces(self.r, self.v, self._data, 0.0)
        self._end_forces(np.zeros((self.n_lines, 3)))

    # ---- time stepping ---------------------------------------------------------------------

    def step(
        self,
        t: float,
        dt_vessel: float,
        fairlead_pos0: ArrayLike,
        fairlead_pos1: ArrayLike,
        fairlead_vel0: ArrayLike,
        fairlead_vel1: ArrayLike,
    ) -> NDArray[np.float64]:
        """Advance the lines from t to t + dt_vessel and return the forces on the rig.

        Parameters
        ----------
        t : float
            Start time of the vessel step (must equal the state's time). [s]
        dt_vessel : float
            Vessel step. [s]
        fairlead_pos0, fairlead_pos1 : array_like, shape (L, 3)
            Fairlead positions at t and t + dt_vessel, NED. [m]
        fairlead_vel0, fairlead_vel1 : array_like, shape (L, 3)
            Fairlead velocities at t and t + dt_vessel, NED. [m/s]

        Returns
        -------
        ndarray, shape (L, 3)
            Force of each line on the rig at t + dt_vessel, NED: the fairlead node force (the
            line's pull plus the node's share of weight, drag and seabed load) less the node's
            inertia m a (with added mass) at the prescribed acceleration (v1 - v0)/dt_vessel.
            Zero for a released line. [N]
        """
        if abs(t - self.t) > 1e-9 * max(1.0, abs(t)):
            raise ValueError(f"t={t!r} s is not the time of the line state ({self.t!r} s)")
        fp0 = np.ascontiguousarray(fairlead_pos0, dtype=float).reshape(self.n_lines, 3)
        fp1 = np.ascontiguousarray(fairlead_pos1, dtype=float).reshape(self.n_lines, 3)
        fv0 = np.ascontiguousarray(fairlead_vel0, dtype=float).reshape(self.n_lines, 3)
        fv1 = np.ascontiguousarray(fairlead_vel1, dtype=float).reshape(self.n_lines, 3)
        n_sub = max(1, math.ceil(dt_vessel / self.dt - 1e-9))
        self._kernels.advance(
            self.r, self.v, self._data, float(dt_vessel), n_sub, fp0, fp1, fv0, fv1, 0.0
        )
        self.t = t + dt_vessel
        return self._end_forces((fv1 - fv0) / dt_vessel)

    def _end_forces(self, fair_acc: NDArray[np.float64]) -> NDArray[np.float64]:
        self._kernels.end_forces(self.r, self._data, fair_acc)
        return self._rig.copy()

    def settle(
        self,
        duration: float = 120.0,
        relax: float | None = None,
        tol: float | None = None,
        check: float = 5.0,
    ) -> float:
        """Relax the lines to static equilibrium with both ends held (dynamic relaxation).

        Adds a mass-proportional damper ``relax`` m v to every node and steps until the
        fairlead tensions change by less than ``tol`` (relative) over ``check`` seconds, or
        ``duration`` passes. Time does not advance.

        With seabed friction a static state depends on how the line got there. The initial
        catenary has friction fully mobilised towards the anchor along the laid part, as the
        quasi-static catenary assumes, but its nodes lie on the curve, so the straight
        segments of the suspended part are a little short and it relaxes by pulling line off
        the seabed; friction keeps that slide and ratchets every overshoot of the relaxation
        (at relax 0.5 1/s the north-sea chain then settles 0.2 % below the catenary's
        tension even at 80 segments). With friction the default damper is therefore heavier,
        10 1/s, and the tolerance tighter, 1e-9 (an overdamped relaxation changes little per
        check long before it is static): the settled state is then static and within 0.63 %
        of the catenary's fairlead tension at 20 segments, 0.07 % at 80 (line 1 of
        ``north-sea``; without friction the frictionless state, 2.4 % below).

        Parameters
        ----------
        duration : float
            Longest relaxation. [s]
        relax : float, optional
            Relaxation damper; default 0.5 (about critical for the slow catenary modes), 10
            when a line has seabed friction. [1/s]
        tol : float, optional
            Relative change of the fairlead tensions over ``check`` that ends the relaxation;
            default 1e-7, 1e-9 with seabed friction. [-]
        check : float
            Interval over which the change is measured. [s]

        Returns
        -------
        float
            The last relative change of the fairlead tensions. [-]
        """
        friction = bool(np.any(self.mu > 0.0))
        if relax is None:
            relax = 10.0 if friction else 0.5
        if tol is None:
            tol = 1e-9 if friction else 1e-7
        n = self.n_segments
        fp = self.r[:, n, :].copy()
        zero = np.zeros_like(fp)
        n_sub = max(1, math.ceil(check / self.dt - 1e-9))
        t_prev = self.tensions()[0]
        change = math.inf
        elapsed = 0.0
        while elapsed < duration:
            self._kernels.advance(
                self.r, self.v, self._data, float(check), n_sub, fp, fp, zero, zero, float(relax)
            )
            elapsed += check
            self._end_forces(zero)
            t_now = self.tensions()[0]
            change = float(np.max(np.abs(t_now - t_prev) / np.maximum(t_now, 1.0)))
            t_prev = t_now
            if change < tol:
                break
        self.v[:] = 0.0
        self._update_forces()
        return change

    # ---- outputs and events ----------------------------------------------------------------

    def tensions(self) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Fairlead and anchor tensions: magnitudes of the end-node forces (docs/conventions.md).

        Returns
        -------
        tuple of ndarray, shape (L,)
            ``(fairlead, anchor)``; a released line's fairlead tension is 0. [N]
        """
        return self._t_fair.copy(), self._t_anchor.copy()

    def node_forces(self) -> NDArray[np.float64]:
        """Net force on every node at the current state, NED, shape (L, n+1, 3). [N]"""
        return self._fnet.copy()

    def energy(self) -> NDArray[np.float64]:
        """Kinetic, elastic, gravitational-buoyant and seabed-spring energy per line. [J]"""
        if self.composed:
            return composed_energy(
                self.r, self.v, self.seg_length, self.ea, self.mass_per_length,
                self.wet_weight, self.diameter, self.ca_normal, self.ca_axial, self._pnt,
                self._ls_tab, self._ls_n, self.rho_water, self.water_depth, self.kb,
            )  # fmt: skip
        c = np.ascontiguousarray
        return lumped_energy(
            self.r, self.v, c(self.seg_length[:, 0]), c(self.ea[:, 0]),
            c(self.mass_per_length[:, 0]), c(self.wet_weight[:, 0]), c(self.diameter[:, 0]),
            c(self.ca_normal[:, 0]), c(self.ca_axial[:, 0]), self.rho_water, self.water_depth,
            self.kb,
        )  # fmt: skip

    def release(self, i: int) -> None:
        """Line failure at the fairlead: line ``i`` (0-based) becomes free at its top end.

        Its fairlead node keeps its position and velocity and moves under the line's own
        forces from now on; it no longer pulls on the rig.
        """
        if not 0 <= i < self.n_lines:
            raise ValueError(f"line index i={i!r} must be in 0..{self.n_lines - 1}")
        self.free_end[i] = True
        self._update_forces()


def _catenary_nodes(anchor, fairlead, length, ea, w, cb, depth, n_segments):
    """NED node positions on the elastic catenary between anchor and fairlead (anchor first)."""
    d = fairlead[:2] - anchor[:2]
    x_f = float(np.hypot(d[0], d[1]))
    z_f = float(anchor[2] - fairlead[2])  # height of the fairlead above the anchor
    on_seabed = abs(anchor[2] - depth) < 1e-6 * max(1.0, depth)
    res = solve_catenary(x_f, z_f, length, ea, w, cb, seabed=on_seabed)
    prof = catenary_profile(
        x_f, z_f, length, ea, w, cb, seabed=on_seabed, n_nodes=n_segments + 1, result=res
    )
    u = d / x_f if x_f > 0.0 else np.zeros(2)
    nodes = np.empty((n_segments + 1, 3))
    nodes[:, 0] = anchor[0] + prof.x * u[0]
    nodes[:, 1] = anchor[1] + prof.x * u[1]
    nodes[:, 2] = anchor[2] - prof.z
    # The profile ends on the fairlead up to the solver tolerance; pin the ends exactly.
    nodes[0] = anchor
    nodes[-1] = fairlead
    return nodes


def _composition_nodes(comp, counts, anchor, fairlead, depth, rho_water, g):
    """NED node positions on the quasi-static multi-segment line (anchor first): joints from
    ``solve_composition``, nodes inside a segment on its elastic catenary (laid part flat)."""
    d = fairlead[:2] - anchor[:2]
    x_f = float(np.hypot(d[0], d[1]))
    z_f = float(anchor[2] - fairlead[2])
    on_seabed = abs(anchor[2] - depth) < 1e-6 * max(1.0, depth)
    res = solve_composition(comp, x_f, z_f, seabed=on_seabed, rho_water=rho_water, g=g)
    h = res.h_f
    # Vertical tension at the lower end of each segment, walking down from the fairlead.
    n_seg = comp.n_segments
    pw = np.zeros(n_seg + 1)
    for p in comp.point_loads:
        pw[p.joint] += p.net_weight(rho_water, g)
    v_bot = np.empty(n_seg)
    vt = res.v_f
    for k in range(n_seg - 1, -1, -1):
        lt = comp.segments[k].line_type
        v_bot[k] = vt - lt.w * comp.segments[k].length
        vt = v_bot[k] - pw[k]
    xs, zs = [0.0], [0.0]
    for k, (sg, c) in enumerate(zip(comp.segments, counts, strict=True)):
        lt = sg.line_type
        x0, z0 = res.joints_x[k], res.joints_z[k]
        laid = float(res.laid[k])
        vb = 0.0 if laid > 0.0 else float(v_bot[k])
        # end of the laid part (stretched): the touchdown point, or the joint above
        x_td = res.touchdown_x if k == res.touchdown_segment else res.joints_x[k + 1]
        for e in range(1, c + 1):
            s_arc = sg.length * e / c
            if s_arc <= laid:
                # linear in arc length on the seabed (exact without friction)
                xs.append(x0 + (x_td - x0) * s_arc / laid)
                zs.append(z0)
                continue
            s_up = s_arc - laid
            dx, dz = _eval_suspended(h, vb + lt.w * s_up, s_up, lt.ea, lt.w)[:2]
            xs.append((x_td if laid > 0.0 else x0) + dx)
            zs.append(z0 + dz)
    u = d / x_f if x_f > 0.0 else np.zeros(2)
    x, z = np.asarray(xs), np.asarray(zs)
    nodes = np.empty((x.size, 3))
    nodes[:, 0] = anchor[0] + x * u[0]
    nodes[:, 1] = anchor[1] + x * u[1]
    nodes[:, 2] = anchor[2] - z
    nodes[0] = anchor
    nodes[-1] = fairlead
    return nodes
