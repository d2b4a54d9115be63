"""Mooring line types (chain, wire, polyester) and multi-segment line compositions.

Property formulae are the published curve fits of the MoorPy line-property library, the
OrcaFlex line-type wizard (as transcribed in MoorPy ``MoorProps.py``) and DNV-OS-E302 for chain
strength; each factory cites its source.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from posmoor.constants import GRAVITY, RHO_SEA

LineKind = Literal[
    "studless_chain", "studlink_chain", "six_strand_wire", "spiral_strand_wire", "polyester"
]

# Chain grade factors c of the DNV-OS-E302 minimum breaking strength MBS = c d^2 (44 - 0.08 d)
# [kN], d [mm] (DNV-OS-E302 (2008) Ch.2 Sec.2, table of break/proof loads; also IACS W22 for
# offshore grades). (check against the edition in use: R6 was added later, R4S/R5 values
# below are those of the 2008 edition.) Note that 0.0304 is R4S, not R5.
CHAIN_GRADE_FACTORS: dict[str, float] = {
    "R3": 0.0223,
    "R3S": 0.0249,
    "R4": 0.0274,
    "R4S": 0.0304,
    "R5": 0.0320,
}


def wet_weight_per_length(
    mass_per_length: float, d_volume: float, rho_water: float = RHO_SEA, g: float = GRAVITY
) -> float:
    """Submerged weight per unit length of a line.

    Parameters
    ----------
    mass_per_length : float
        Mass per unit length in air. [kg/m]
    d_volume : float
        Volume-equivalent diameter (the diameter of a cylinder of the same displaced volume per
        length). [m]
    rho_water : float
        Water density. [kg/m^3]
    g : float
        Gravitational acceleration. [m/s^2]

    Returns
    -------
    float
        w = (m - rho pi d_vol^2 / 4) g; negative for a buoyant line. [N/m]
    """
    return (mass_per_length - rho_water * math.pi / 4.0 * d_volume**2) * g


def chain_mbl(d: float, grade: str = "R4") -> float:
    """Minimum breaking load of offshore mooring chain (studless and studlink alike).

    Parameters
    ----------
    d : float
        Nominal (bar) diameter. [m]
    grade : str
        One of ``CHAIN_GRADE_FACTORS`` (R3, R3S, R4, R4S, R5).

    Returns
    -------
    float
        MBL = c d_mm^2 (44 - 0.08 d_mm) kN (DNV-OS-E302), returned in [N].
    """
    try:
        c = CHAIN_GRADE_FACTORS[grade.upper()]
    except KeyError:
        raise ValueError(
            f"grade={grade!r} is not a known chain grade; use one of "
            f"{', '.join(CHAIN_GRADE_FACTORS)}"
        ) from None
    d_mm = d * 1e3
    return c * d_mm**2 * (44.0 - 0.08 * d_mm) * 1e3


@dataclass(frozen=True)
class LineType:
    """Physical properties of one homogeneous mooring line material, per unit length.

    Parameters
    ----------
    name : str
        Label, e.g. ``"studless_chain_R4_84mm"``.
    kind : LineKind
        Construction (studless_chain, studlink_chain, six_strand_wire, spiral_strand_wire,
        polyester).
    d : float
        Nominal diameter (chain bar diameter, rope diameter). [m]
    mass_per_length : float
        Mass per unit length in air. [kg/m]
    w : float
        Submerged (wet) weight per unit length, positive downward. [N/m]
    ea : float
        Axial stiffness used by the quasi-static catenary: the constant EA for steel lines, the
        quasi-static (secant) stiffness for fibre ropes whose full curve is ``load_strain``. [N]
    mbl : float
        Minimum breaking load. [N]
    d_volume : float
        Volume-equivalent (hydrodynamic) diameter on which the drag and added-mass coefficients
        are based. [m]
    cd_normal, cd_axial : float
        Drag coefficients with MoorDyn's and MoorPy's definitions (``Cd``, ``CdAx``): the
        normal drag acts on the projected area ``d_volume`` per length, the axial drag on the
        surface pi ``d_volume`` per length, so a MoorDyn or MoorPy line type is copied as it
        is. [-]
    ca_normal, ca_axial : float
        Added-mass coefficients, normal and tangential (MoorDyn ``Ca``, ``CaAx``). [-]
    seabed_friction : float
        Coulomb friction coefficient of the line on the seabed [-]: the quasi-static
        catenary's ``CB`` (MoorPy) and the kinetic friction coefficient of the dynamic lines
        (MoorDyn v2's, Housner et al. 2022, with its linear-damping regularisation).
    load_strain : tuple of tuple of float, optional
        Nonlinear load-strain curve ``((strain...), (tension...))`` in [-] and [N], strictly
        increasing, starting at (0, 0). ``None`` for a linear-elastic line (T = EA strain).
    source : str
        Where the property formulae come from.
    """

    name: str
    kind: LineKind
    d: float
    mass_per_length: float
    w: float
    ea: float
    mbl: float
    d_volume: float
    cd_normal: float
    cd_axial: float
    ca_normal: float
    ca_axial: float
    seabed_friction: float
    load_strain: tuple[tuple[float, ...], tuple[float, ...]] | None = None
    source: str = ""

    def __post_init__(self) -> None:
        for attr in ("d", "mass_per_length", "ea", "mbl", "d_volume"):
            val = getattr(self, attr)
            if not (math.isfinite(val) and val > 0.0):
                raise ValueError(f"LineType.{attr}={val!r} must be finite and > 0")
        if not math.isfinite(self.w):
            raise ValueError(f"LineType.w={self.w!r} must be finite")
        if self.seabed_friction < 0.0:
            raise ValueError(f"LineType.seabed_friction={self.seabed_friction!r} must be >= 0")
        if self.load_strain is not None:
            strain, tension = (np.asarray(a, dtype=float) for a in self.load_strain)
            if strain.shape != tension.shape or strain.size < 2:
                raise ValueError("LineType.load_strain needs two equal-length sequences (>= 2)")
            if strain[0] != 0.0 or tension[0] != 0.0:
                raise ValueError("LineType.load_strain must start at (0, 0)")
            if np.any(np.diff(strain) <= 0.0) or np.any(np.diff(tension) <= 0.0):
                raise ValueError("LineType.load_strain must be strictly increasing")

    @property
    def is_nonlinear(self) -> bool:
        """True when the line has a load-strain table instead of a constant EA."""
        return self.load_strain is not None

    def tension_at_strain(self, strain: float | NDArray[np.float64]) -> NDArray[np.float64]:
        """Axial tension for a given strain. [N]

        Linear (EA strain) without a table; piecewise-linear in the table otherwise, extended
        beyond the last point with the last segment's slope. Compression gives zero tension.
        """
        eps = np.asarray(strain, dtype=float)
        if self.load_strain is None:
            return np.maximum(self.ea * eps, 0.0)
        s_tab, t_tab = (np.asarray(a, dtype=float) for a in self.load_strain)
        t = np.interp(eps, s_tab, t_tab)
        slope = (t_tab[-1] - t_tab[-2]) / (s_tab[-1] - s_tab[-2])
        t = np.where(eps > s_tab[-1], t_tab[-1] + slope * (eps - s_tab[-1]), t)
        return np.where(eps > 0.0, t, 0.0)

    def strain_at_tension(self, tension: float | NDArray[np.float64]) -> NDArray[np.float64]:
        """Axial strain for a given tension (inverse of ``tension_at_strain``). [-]"""
        t = np.asarray(tension, dtype=float)
        if self.load_strain is None:
            return np.maximum(t, 0.0) / self.ea
        s_tab, t_tab = (np.asarray(a, dtype=float) for a in self.load_strain)
        eps = np.interp(t, t_tab, s_tab)
        slope = (s_tab[-1] - s_tab[-2]) / (t_tab[-1] - t_tab[-2])
        eps = np.where(t > t_tab[-1], s_tab[-1] + slope * (t - t_tab[-1]), eps)
        return np.where(t > 0.0, eps, 0.0)

    def tangent_ea(self, tension: float | NDArray[np.float64]) -> NDArray[np.float64]:
        """Tangent axial stiffness dT/d(strain) at a given tension. [N]"""
        t = np.asarray(tension, dtype=float)
        if self.load_strain is None:
            return np.full_like(t, self.ea)
        s_tab, t_tab = (np.asarray(a, dtype=float) for a in self.load_strain)
        slopes = np.diff(t_tab) / np.diff(s_tab)
        idx = np.clip(np.searchsorted(t_tab, t, side="right") - 1, 0, slopes.size - 1)
        return slopes[idx]


def _name(kind: str, d: float, extra: str = "") -> str:
    return f"{kind}{'_' + extra if extra else ''}_{d * 1e3:.0f}mm"


def studless_chain(d: float, grade: str = "R4", rho_water: float = RHO_SEA) -> LineType:
    """Studless offshore mooring chain.

    Parameters
    ----------
    d : float
        Nominal bar diameter. [m]
    grade : str
        Steel grade for the MBL (R3, R3S, R4, R4S, R5).
    rho_water : float
        Water density for the wet weight. [kg/m^3]

    Returns
    -------
    LineType
        mass 20.0e3 d^2 kg/m, EA = -3.93e7 d^3 + 85.6e9 d^2 N (MoorPy default line-property
        library ``MoorProps_default.yaml``, EA from DNV-OS-E301 2013), volume-equivalent
        diameter 1.80 d (steel 7850 kg/m^3), Cd 1.333 normal / 0.639 axial (DNV-OS-E301 2.4 /
        1.15 rescaled to 1.8 d), Ca 1.0 / 0.5 (BV NR 493, 2021), MBL from ``chain_mbl``
        (DNV-OS-E302), seabed friction 1.0 (docs/references.md). EA and mass do not depend on the
        grade.
    """
    _check_d(d)
    m = 20.0e3 * d**2
    d_vol = 1.80 * d
    return LineType(
        name=_name("studless_chain", d, grade.upper()),
        kind="studless_chain",
        d=d,
        mass_per_length=m,
        w=wet_weight_per_length(m, d_vol, rho_water),
        ea=-3.93e7 * d**3 + 85.6e9 * d**2,
        mbl=chain_mbl(d, grade),
        d_volume=d_vol,
        cd_normal=1.333,
        cd_axial=0.639,
        ca_normal=1.0,
        ca_axial=0.5,
        seabed_friction=1.0,
        source="MoorPy MoorProps_default.yaml (chain); MBL DNV-OS-E302",
    )


def studlink_chain(d: float, grade: str = "R4", rho_water: float = RHO_SEA) -> LineType:
    """Studlink offshore mooring chain.

    Parameters
    ----------
    d : float
        Nominal bar diameter. [m]
    grade : str
        Steel grade for the MBL (R3, R3S, R4, R4S, R5); studlink and studless chain of the same
        grade and size have the same MBL (DNV-OS-E302).
    rho_water : float
        Water density for the wet weight. [kg/m^3]

    Returns
    -------
    LineType
        mass 21.9e3 d^2 kg/m, EA 88.0e9 d^2 N, volume-equivalent diameter 1.89 d, Cd 1.376 /
        0.741 (DNV-OS-E301 2.6 / 1.4 rescaled to 1.89 d), Ca 1.0 / 0.5 (MoorPy
        ``MoorProps_default.yaml``, ``chain_studlink``), seabed friction 1.0.
    """
    _check_d(d)
    m = 21.9e3 * d**2
    d_vol = 1.89 * d
    return LineType(
        name=_name("studlink_chain", d, grade.upper()),
        kind="studlink_chain",
        d=d,
        mass_per_length=m,
        w=wet_weight_per_length(m, d_vol, rho_water),
        ea=88.0e9 * d**2,
        mbl=chain_mbl(d, grade),
        d_volume=d_vol,
        cd_normal=1.376,
        cd_axial=0.741,
        ca_normal=1.0,
        ca_axial=0.5,
        seabed_friction=1.0,
        source="MoorPy MoorProps_default.yaml (chain_studlink); MBL DNV-OS-E302",
    )


def six_strand_wire(
    d: float, core: Literal["iwrc", "fibre"] = "iwrc", rho_water: float = RHO_SEA
) -> LineType:
    """Six-strand steel wire rope (independent wire rope core or fibre core).

    Parameters
    ----------
    d : float
        Nominal rope diameter. [m]
    core : {"iwrc", "fibre"}
        Core construction.
    rho_water : float
        Water density for the wet weight. [kg/m^3]

    Returns
    -------
    LineType
        OrcaFlex line-type wizard formulae as transcribed in MoorPy ``MoorProps.py``
        (source "Orcaflex-original"): IWRC mass 3989.7 d^2 kg/m, EA 4.04e10 d^2 N, MBL
        633.358e6 d^2 N, volume-equivalent diameter 0.80 d; fibre core mass 3610.9 d^2, EA
        3.67e10 d^2, MBL 584.175e6 d^2, 0.82 d. Cd 1.2 normal per nominal diameter
        (DNV-OS-E301), rescaled to ``d_volume``; axial Cd 0.008 (OrcaFlex wizard; check);
        Ca 1.0 / 0.0; seabed friction 0.5 (docs/references.md).
    """
    _check_d(d)
    if core == "iwrc":
        m, ea, mbl, dv = 3989.7 * d**2, 4.04e10 * d**2, 633.358e6 * d**2, 0.80 * d
    elif core == "fibre":
        m, ea, mbl, dv = 3610.9 * d**2, 3.67e10 * d**2, 584.175e6 * d**2, 0.82 * d
    else:
        raise ValueError(f"core={core!r} must be 'iwrc' or 'fibre'")
    return _wire(
        _name("six_strand_wire", d, core),
        "six_strand_wire",
        d,
        m,
        dv,
        ea,
        mbl,
        1.2 * d / dv,
        rho_water,
        "OrcaFlex line-type wizard via MoorPy MoorProps.py; Cd DNV-OS-E301",
    )


def _wire(name, kind, d, m, dv, ea, mbl, cd_normal, rho_water, source) -> LineType:
    """A steel wire rope: axial Cd 0.008 per nominal d (OrcaFlex wizard; check), Ca 1.0 / 0.0,
    seabed friction 0.5 (docs/references.md); the rest as given."""
    return LineType(
        name=name,
        kind=kind,
        d=d,
        mass_per_length=m,
        w=wet_weight_per_length(m, dv, rho_water),
        ea=ea,
        mbl=mbl,
        d_volume=dv,
        cd_normal=cd_normal,
        cd_axial=0.008 * d / dv,
        ca_normal=1.0,
        ca_axial=0.0,
        seabed_friction=0.5,
        source=source,
    )


def spiral_strand_wire(d: float, rho_water: float = RHO_SEA) -> LineType:
    """Spiral-strand steel wire rope (the usual permanent-mooring wire).

    Parameters
    ----------
    d : float
        Nominal rope diameter. [m]
    rho_water : float
        Water density for the wet weight. [kg/m^3]

    Returns
    -------
    LineType
        MoorPy ``MoorProps_default.yaml`` ``wire`` catalogue fit: mass 5293 d^2 kg/m,
        volume-equivalent diameter 1.18 d, MBL 1022e6 d^2 N, EA 97.1e9 d^2 N (the EA of a
        spiral strand, E about 160 GPa at a 0.75 fill factor), Cd 1.021 per ``d_volume``
        (DNV-OS-E301 1.2 per nominal d), axial Cd 0.008 (OrcaFlex wizard; check), Ca 1.0 /
        0.0, seabed friction 0.5.
    """
    _check_d(d)
    m = 5293.0 * d**2
    dv = 1.18 * d
    return _wire(
        _name("spiral_strand_wire", d),
        "spiral_strand_wire",
        d,
        m,
        dv,
        97.1e9 * d**2,
        1022e6 * d**2,
        1.021,
        rho_water,
        "MoorPy MoorProps_default.yaml (wire)",
    )


# Normalised polyester load-strain curve (tension / MBL against strain) of a worked
# (post-installation) rope, from the mean-load-dependent stiffness model EA_t = MBL (a + b T/MBL)
# with a = 11.6, b = 40 (Del Vecchio 1992 form, MoorPy library ``polyester`` EAd_MBL/EAD_LM),
# integrated: strain = ln(1 + b tau / a) / b. It is representative, not a product curve:
# replace it with the manufacturer's curve for design work.
_POLY_TAU = (0.0, 0.02, 0.05, 0.10, 0.15, 0.20, 0.30, 0.40, 0.50, 0.60, 0.80, 1.00)
_POLY_A, _POLY_B = 11.6, 40.0
_POLY_STRAIN = tuple(math.log1p(_POLY_B * t / _POLY_A) / _POLY_B for t in _POLY_TAU)


def polyester(d: float, rho_water: float = RHO_SEA) -> LineType:
    """Polyester fibre rope with a nonlinear load-strain curve.

    Parameters
    ----------
    d : float
        Nominal rope diameter. [m]
    rho_water : float
        Water density for the wet weight. [kg/m^3]

    Returns
    -------
    LineType
        MoorPy ``MoorProps_default.yaml`` ``polyester``: mass 679 d^2 kg/m, MBL 308e6 d^2 N,
        material density 1380 kg/m^3 (so d_volume = 0.79 d), quasi-static EA = 14 MBL
        (K_rs = 13-15) as ``ea``, Cd 2.021, Ca 1.1 / 0.15; axial Cd 0 (not given). The
        ``load_strain`` table is the integrated stiffness model EA_t = MBL (11.6 + 40 T/MBL)
        (strain = ln(1 + 40 tau / 11.6) / 40, tau = T/MBL, 12 points to MBL): its tangent
        stiffness rises from 11.6 MBL at zero load to 51.6 MBL at break. Seabed friction 0.5
        (synthetic ropes should not touch the seabed in service).
    """
    _check_d(d)
    m = 679.0 * d**2
    dv = math.sqrt(4.0 * m / (math.pi * 1380.0))
    mbl = 308e6 * d**2
    return LineType(
        name=_name("polyester", d),
        kind="polyester",
        d=d,
        mass_per_length=m,
        w=wet_weight_per_length(m, dv, rho_water),
        ea=14.0 * mbl,
        mbl=mbl,
        d_volume=dv,
        cd_normal=2.021,
        cd_axial=0.0,
        ca_normal=1.1,
        ca_axial=0.15,
        seabed_friction=0.5,
        load_strain=(_POLY_STRAIN, tuple(t * mbl for t in _POLY_TAU)),
        source="MoorPy MoorProps_default.yaml (polyester); load-strain model Del Vecchio 1992",
    )


def _check_d(d: float) -> None:
    # 5-300 mm covers every offshore chain and rope; the chain MBL cubic turns over at 367 mm.
    if not (math.isfinite(d) and 0.005 <= d <= 0.3):
        raise ValueError(f"nominal diameter d={d!r} m is outside the range [0.005, 0.3] m")


# --- multi-segment lines -------------------------------------------------------------------


@dataclass(frozen=True)
class Segment:
    """A length of one line type.

    Parameters
    ----------
    line_type : LineType
        Material of the segment.
    length : float
        Unstretched length. [m]
    """

    line_type: LineType
    length: float

    def __post_init__(self) -> None:
        if not (math.isfinite(self.length) and self.length > 0.0):
            raise ValueError(f"Segment.length={self.length!r} m must be finite and > 0")


@dataclass(frozen=True)
class PointLoad:
    """A clump weight or buoy attached at a joint between two segments.

    Parameters
    ----------
    joint : int
        Index of the joint (0-based, in code): joint k joins segment k-1 and segment k, so it
        lies in 1 .. n_segments-1.
    mass : float
        Mass in air. [kg]
    volume : float
        Displaced volume. [m^3]
    name : str
        Label ("clump", "buoy").
    """

    joint: int
    mass: float
    volume: float = 0.0
    name: str = ""

    def __post_init__(self) -> None:
        if self.mass < 0.0 or self.volume < 0.0:
            raise ValueError(
                f"PointLoad mass={self.mass!r} kg and volume={self.volume!r} m^3 must be >= 0"
            )

    def net_weight(self, rho_water: float = RHO_SEA, g: float = GRAVITY) -> float:
        """Submerged weight, positive down (clump), negative for a buoy. [N]"""
        return (self.mass - rho_water * self.volume) * g


@dataclass(frozen=True)
class LineComposition:
    """A mooring line from anchor (first segment) to fairlead (last segment).

    Parameters
    ----------
    segments : tuple of Segment
        Segments in order from the anchor to the fairlead.
    point_loads : tuple of PointLoad
        Clump weights and buoys at interior joints.
    """

    segments: tuple[Segment, ...]
    point_loads: tuple[PointLoad, ...] = field(default_factory=tuple)

    def __post_init__(self) -> None:
        object.__setattr__(self, "segments", tuple(self.segments))
        object.__setattr__(self, "point_loads", tuple(self.point_loads))
        if not self.segments:
            raise ValueError("LineComposition.segments must hold at least one segment")
        n = len(self.segments)
        for p in self.point_loads:
            if not 1 <= p.joint <= n - 1:
                raise ValueError(
                    f"PointLoad.joint={p.joint} must be an interior joint in 1..{n - 1} "
                    f"for a line of {n} segment(s)"
                )

    @classmethod
    def single(cls, line_type: LineType, length: float) -> LineComposition:
        """A homogeneous line of one segment."""
        return cls(segments=(Segment(line_type, length),))

    @property
    def n_segments(self) -> int:
        return len(self.segments)

    @property
    def length(self) -> float:
        """Total unstretched length. [m]"""
        return float(sum(s.length for s in self.segments))

    @property
    def is_homogeneous(self) -> bool:
        """One segment and no point loads: solvable by the single-segment catenary."""
        return self.n_segments == 1 and not self.point_loads

    def joint_arc_lengths(self) -> NDArray[np.float64]:
        """Unstretched arc length from the anchor to each joint, ends included. [m]"""
        return np.concatenate(([0.0], np.cumsum([s.length for s in self.segments])))

    def weight_in_water(self, rho_water: float = RHO_SEA, g: float = GRAVITY) -> float:
        """Total submerged weight of segments and point loads (at the ``LineType`` densities
        for the segments, ``rho_water`` for point loads). [N]"""
        return float(
            sum(s.line_type.w * s.length for s in self.segments)
            + sum(p.net_weight(rho_water, g) for p in self.point_loads)
        )
