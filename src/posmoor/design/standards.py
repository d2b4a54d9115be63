"""Factors, curves and rules of the mooring codes, each with its source.

The standards are paraphrased, never copied. The numbers below are those of DNV-OS-E301
"Position mooring" (the October 2010 edition and its 2013/2015 updates; the July 2021 edition
keeps the structure) as widely quoted in the open literature; where a value could not be read
from the standard here it is flagged ``check=True`` and printed as "check" in every output.

References
----------
DNV-OS-E301 : Det Norske Veritas, Position mooring, Offshore Standard (2010/2013; Ch.2 Sec.2).
DNV-RP-E301 : Design and installation of fluke anchors (2012).
ISO 19901-7 : Petroleum and natural gas industries - Specific requirements for offshore
    structures - Part 7: Stationkeeping systems (2013).
API RP 2SK : Design and analysis of stationkeeping systems for floating structures (3rd ed.
    2005).
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = [
    "STANDARDS",
    "Standard",
    "get_standard",
    "limit_state_factors",
    "ALS_FACTORS",
    "API_SAFETY_FACTORS",
    "CORROSION_MM_PER_YEAR",
    "Factor",
    "SN_CURVES",
    "STRENGTH_FACTOR",
    "TA_CREDIT",
    "TN_POLYESTER",
    "ULS_FACTORS",
    "design_fatigue_factor",
    "partial_factors",
]


@dataclass(frozen=True)
class Factor:
    """A code value with its source; ``check`` marks one not verified against the text."""

    value: float
    source: str
    check: bool = False

    def label(self) -> str:
        return f"{self.value:g} ({self.source}{'; check' if self.check else ''})"


# ULS partial safety factors on the mean and dynamic tension, dynamic analysis
# (DNV-OS-E301 Ch.2 Sec.2 Table 1 / [2.2.2]): consequence class 1 = failure unlikely to lead to
# unacceptable consequences, class 2 = failure may well lead to them (e.g. a drilling rig
# adjacent to another installation, or loss of well control).
ULS_FACTORS: dict[int, tuple[Factor, Factor]] = {
    1: (
        Factor(1.10, "DNV-OS-E301 Ch.2 Sec.2 Table 1, ULS CC1 gamma_mean"),
        Factor(1.50, "DNV-OS-E301 Ch.2 Sec.2 Table 1, ULS CC1 gamma_dyn"),
    ),
    2: (
        Factor(1.40, "DNV-OS-E301 Ch.2 Sec.2 Table 1, ULS CC2 gamma_mean"),
        Factor(2.10, "DNV-OS-E301 Ch.2 Sec.2 Table 1, ULS CC2 gamma_dyn"),
    ),
}
# ALS: one line broken, transient and new equilibrium (DNV-OS-E301 Ch.2 Sec.2 Table 2).
ALS_FACTORS: dict[int, tuple[Factor, Factor]] = {
    1: (
        Factor(1.00, "DNV-OS-E301 Ch.2 Sec.2 Table 2, ALS CC1 gamma_mean"),
        Factor(1.10, "DNV-OS-E301 Ch.2 Sec.2 Table 2, ALS CC1 gamma_dyn"),
    ),
    2: (
        Factor(1.00, "DNV-OS-E301 Ch.2 Sec.2 Table 2, ALS CC2 gamma_mean"),
        Factor(1.25, "DNV-OS-E301 Ch.2 Sec.2 Table 2, ALS CC2 gamma_dyn", check=True),
    ),
}

# Characteristic strength S_C = 0.95 S_mbs when the strength is taken from the minimum
# breaking strength of new components (DNV-OS-E301 Ch.2 Sec.2 [2.4.1]).
STRENGTH_FACTOR = Factor(0.95, "DNV-OS-E301 Ch.2 Sec.2 [2.4.1], S_C = 0.95 S_mbs")

# Corrosion and wear allowance on the chain diameter over the design life, by zone
# (DNV-OS-E301 Ch.2 Sec.2 [2.4.3] table of corrosion allowance, with regular inspection;
# values recalled from the 2010 edition: check). Wire ropes and polyester get no diameter
# allowance (their protection is galvanising / sheathing, DNV-OS-E301 Ch.2 Sec.4).
CORROSION_MM_PER_YEAR: dict[str, Factor] = {
    "splash": Factor(0.4, "DNV-OS-E301 Ch.2 Sec.2 [2.4.3], splash zone", check=True),
    "catenary": Factor(0.3, "DNV-OS-E301 Ch.2 Sec.2 [2.4.3], catenary", check=True),
    "bottom": Factor(0.4, "DNV-OS-E301 Ch.2 Sec.2 [2.4.3], bottom", check=True),
}

# Working-stress alternative (API RP 2SK 3rd ed. Table 2-? / ISO 19901-7 Table 7: safety
# factor on MBL, dynamic analysis): intact 1.67, one line broken (new equilibrium) 1.25,
# transient 1.05.
API_SAFETY_FACTORS = {
    "intact": Factor(1.67, "API RP 2SK (2005) / ISO 19901-7 (2013), intact, dynamic", True),
    "damaged": Factor(1.25, "API RP 2SK (2005) / ISO 19901-7 (2013), one line broken", True),
    "transient": Factor(1.05, "API RP 2SK (2005) / ISO 19901-7 (2013), transient", True),
}

# Thruster assistance (DNV-OS-E301 Ch.2 Sec.1 and Sec.2 [2.5]-[2.6]; class notations
# POSMOOR-TA (manual, remote) and POSMOOR-ATA (automatic)): the thrust credited is that left
# after the worst single failure of the thruster system; with manual control (TA) only the mean
# thrust may be credited, reduced to 70 % (check); with automatic control (ATA) the thrust
# counteracts the mean load and, as simulated, the low-frequency motion.
TA_CREDIT: dict[str, Factor] = {
    "TA": Factor(0.70, "DNV-OS-E301 Ch.2 Sec.2 [2.6], POSMOOR-TA mean thrust only", True),
    "ATA": Factor(1.00, "DNV-OS-E301 Ch.2 Sec.2 [2.6], POSMOOR-ATA, after worst failure", True),
}


# T-N (stress range) curves n_c(s) = a_D s^-m, s the stress range [MPa] on the nominal area
# (chain: two bar cross-sections 2 pi d^2/4; wire: pi d^2/4 nominal, check)
# (DNV-OS-E301 Ch.2 Sec.2 [4.2.2] table of T-N curve parameters).
@dataclass(frozen=True)
class SNCurve:
    """``N = a_D s^-m`` with s in MPa; ``area_factor`` times pi d^2/4 is the nominal area."""

    a_d: float
    m: float
    area_factor: float
    source: str
    check: bool = False


SN_CURVES: dict[str, SNCurve] = {
    "studlink_chain": SNCurve(1.2e11, 3.0, 2.0, "DNV-OS-E301 Ch.2 Sec.2 [4.2.2], stud chain"),
    "studless_chain": SNCurve(6.0e10, 3.0, 2.0, "DNV-OS-E301 Ch.2 Sec.2 [4.2.2], studless"),
    "six_strand_wire": SNCurve(
        3.4e14, 4.0, 1.0, "DNV-OS-E301 Ch.2 Sec.2 [4.2.2], six strand", check=True
    ),
    "spiral_strand_wire": SNCurve(
        1.7e17, 4.8, 1.0, "DNV-OS-E301 Ch.2 Sec.2 [4.2.2], spiral strand", check=True
    ),
}


# Polyester: T-N in tension range ratio R = range/MBL, N = K R^-M (API RP 2SK (2005)
# section 7.? polyester rope, K = 0.259, M = 13.46; check).
@dataclass(frozen=True)
class TNCurve:
    k: float
    m: float
    source: str
    check: bool = True


TN_POLYESTER = TNCurve(0.259, 13.46, "API RP 2SK (2005) polyester T-N curve")


def design_fatigue_factor(damage_ratio_adjacent: float | None = None) -> Factor:
    """Design fatigue factor gamma_F of DNV-OS-E301 Ch.2 Sec.2 [4.3]: 5 when the fatigue damage
    of the adjacent line is at most 0.8 of the most damaged one's, rising linearly to 8 at a
    ratio of 1 (gamma_F = 5 + 3 (d - 0.8)/0.2; check)."""
    d = 0.0 if damage_ratio_adjacent is None else float(damage_ratio_adjacent)
    v = 5.0 if d <= 0.8 else 5.0 + 3.0 * (min(d, 1.0) - 0.8) / 0.2
    return Factor(v, "DNV-OS-E301 Ch.2 Sec.2 [4.3] design fatigue factor", check=True)


def partial_factors(limit_state: str, consequence_class: int) -> tuple[Factor, Factor]:
    """``(gamma_mean, gamma_dyn)`` of a limit state ("ULS", "ALS") and consequence class.

    Raises
    ------
    ValueError
        Naming the consequence class and the allowed ones.
    """
    table = {"ULS": ULS_FACTORS, "ALS": ALS_FACTORS}.get(limit_state.upper())
    if table is None:
        raise ValueError(f"limit_state={limit_state!r} must be 'ULS' or 'ALS'")
    if consequence_class not in table:
        raise ValueError(
            f"consequence_class={consequence_class!r} is not a DNV-OS-E301 consequence class; "
            f"use one of {sorted(table)}"
        )
    return table[consequence_class]


# --------------------------------------------------------------------------------------------
# Alternative factor sets: ISO 19901-7 and API RP 2SK (working-stress design)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class RangeCurve:
    """T-N curve in the tension-range ratio form ``N R^M = K``, R = range / RBS (the
    reference breaking strength: the MBL of the component here). [-]"""

    k: float
    m: float
    source: str
    check: bool = True


@dataclass(frozen=True)
class Standard:
    """A mooring code's factor set, every value a :class:`Factor` with its source.

    Attributes
    ----------
    key, title : str
        ``dnv``, ``iso``, ``api``; the standard and edition.
    method : {"partial", "wsd"}
        Partial-safety-factor design (DNV-OS-E301: T_d = gamma_mean T_mean + gamma_dyn T_dyn
        against S_C = 0.95 MBL) or working-stress design (ISO 19901-7, API RP 2SK: the
        extreme tension times a safety factor against the MBL).
    wsd : dict of Factor
        Working-stress safety factors on the MBL (``intact``, ``damaged`` (new equilibrium
        after a line failure), ``transient``), dynamic analysis.
    fatigue_factor : Factor or None
        Safety factor on the fatigue life (None: DNV's design fatigue factor rule,
        :func:`design_fatigue_factor`).
    tn : dict of RangeCurve
        T-N curves per line-type kind in the range-ratio form (empty: DNV's
        :data:`SN_CURVES`).
    """

    key: str
    title: str
    method: str
    wsd: dict[str, Factor]
    fatigue_factor: Factor | None
    tn: dict[str, RangeCurve]


# ISO 19901-7 (2nd ed. 2013), table of line tension safety factors (the clause and table
# numbers could not be read here: check): dynamic analysis, intact 1.67, redundancy check (one
# line failed, new equilibrium) 1.25, transient 1.05 (the values API RP 2SK gives). Fatigue:
# a fatigue safety factor of 3 on the design life for inspectable components (check; higher
# where inspection is not possible).
_ISO_SRC = "ISO 19901-7 (2013)"
# API RP 2SK (3rd ed. 2005) section 5, line tension limits and safety factors (table number
# check): safety factors on MBL, dynamic analysis: intact 1.67, damaged (one line broken, new
# equilibrium) 1.25, transient 1.05; section 7 (fatigue): safety factor 3 on the fatigue life
# (check) and T-N curves N R^M = K (check): common
# studlink chain M 3.0 K 1000, studless chain M 3.0 K 316, six/multi-strand rope M 4.09 K 231,
# spiral strand M 5.05 K 166; polyester (API RP 2SM (2001) / 2SK 3rd ed. App.: M 13.46, K
# 0.259 as in TN_POLYESTER).
_API_SRC = "API RP 2SK (3rd ed. 2005)"


def _tn(src: str) -> dict[str, RangeCurve]:
    return {
        "studlink_chain": RangeCurve(1000.0, 3.0, f"{src} T-N, common studlink chain"),
        "studless_chain": RangeCurve(316.0, 3.0, f"{src} T-N, studless chain"),
        "six_strand_wire": RangeCurve(231.0, 4.09, f"{src} T-N, six/multi-strand rope"),
        "spiral_strand_wire": RangeCurve(166.0, 5.05, f"{src} T-N, spiral strand"),
        "polyester": RangeCurve(TN_POLYESTER.k, TN_POLYESTER.m, f"{src} T-N, polyester"),
    }


STANDARDS: dict[str, Standard] = {
    "dnv": Standard(
        "dnv",
        "DNV-OS-E301 (2010/2013 edition numbering)",
        "partial",
        {},
        None,
        {},
    ),
    "iso": Standard(
        "iso",
        "ISO 19901-7 (2nd ed. 2013)",
        "wsd",
        {
            "intact": Factor(1.67, f"{_ISO_SRC} line tension SF table, intact, dynamic", True),
            "damaged": Factor(1.25, f"{_ISO_SRC} line tension SF table, redundancy check", True),
            "transient": Factor(1.05, f"{_ISO_SRC} line tension SF table, transient", True),
        },
        Factor(3.0, f"{_ISO_SRC} fatigue safety factor (inspectable)", True),
        _tn(_ISO_SRC),
    ),
    "api": Standard(
        "api",
        "API RP 2SK (3rd ed. 2005)",
        "wsd",
        {
            "intact": Factor(1.67, f"{_API_SRC} sec. 5 SF table, intact, dynamic", True),
            "damaged": Factor(1.25, f"{_API_SRC} sec. 5 SF table, damaged, dynamic", True),
            "transient": Factor(1.05, f"{_API_SRC} sec. 5 SF table, transient", True),
        },
        Factor(3.0, f"{_API_SRC} sec. 7, fatigue safety factor", True),
        _tn(_API_SRC),
    ),
}


def get_standard(name: str) -> Standard:
    """The factor set of ``name`` (``dnv``, ``iso``, ``api``; case-insensitive).

    Raises
    ------
    ValueError
        Naming the value and the standards known.
    """
    key = str(name).strip().lower()
    aliases = {"dnv-os-e301": "dnv", "iso19901-7": "iso", "iso-19901-7": "iso",
               "api-rp-2sk": "api", "api2sk": "api"}  # fmt: skip
    key = aliases.get(key, key)
    if key not in STANDARDS:
        raise ValueError(
            f"standard={name!r} is not known; use one of {', '.join(STANDARDS)} (DNV-OS-E301, "
            "ISO 19901-7, API RP 2SK)"
        )
    return STANDARDS[key]


def limit_state_factors(
    standard: Standard, limit_state: str, consequence_class: int
) -> tuple[Factor, Factor, Factor]:
    """``(gamma_mean, gamma_dyn, strength_factor)`` of a limit state under a standard.

    DNV-OS-E301: the partial factors of :func:`partial_factors` and S_C = 0.95 MBL. ISO
    19901-7 and API RP 2SK (working stress): T_max SF <= MBL is the same inequality with
    gamma_mean = gamma_dyn = SF (intact for "ULS", damaged for "ALS", whose records after the
    break hold the transient too, so the larger damaged factor covers the transient one) and
    the MBL itself as strength; the consequence class is DNV's and does not enter.
    """
    if standard.method == "partial":
        g_mean, g_dyn = partial_factors(limit_state, consequence_class)
        return g_mean, g_dyn, STRENGTH_FACTOR
    if limit_state.upper() not in ("ULS", "ALS"):
        raise ValueError(f"limit_state={limit_state!r} must be 'ULS' or 'ALS'")
    sf = standard.wsd["intact" if limit_state.upper() == "ULS" else "damaged"]
    mbl = Factor(1.0, f"{standard.title}: MBL of the corroded component", True)
    return sf, sf, mbl
