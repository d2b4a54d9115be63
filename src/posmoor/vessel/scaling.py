"""Froude scaling between model and full scale, with the density ratio (Steen 2012; thesis
eq. 2.39 with errata 12: matrix entries scale by (rho_to/rho_from) lambda^(k + r_i + r_j)).

``lam`` is always the length ratio L_to / L_from: ``lam > 1`` goes model -> full scale,
``lam < 1`` full -> model scale. Gravity is the same at both scales (Froude similarity).
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
from numpy.typing import NDArray

from posmoor.hydro.database import HydroDatabase
from posmoor.vessel.model import Vessel, WindAreas

__all__ = [
    "ROTATIONAL",
    "matrix_exponents",
    "scale_factor",
    "scale_hydro",
    "scale_matrix",
    "scale_scenario",
    "scale_vector",
    "scale_vessel",
]

Array = NDArray[np.float64]

#: Exponents (of lambda, of the density ratio) of a quantity under Froude scaling.
#: Froude similarity keeps g and the Froude number, so time ~ sqrt(L); mass ~ rho L^3.
_QUANTITY_EXPONENTS: dict[str, tuple[float, int]] = {
    "length": (1.0, 0),
    "area": (2.0, 0),
    "volume": (3.0, 0),
    "time": (0.5, 0),
    "period": (0.5, 0),
    "frequency": (-0.5, 0),
    "velocity": (0.5, 0),
    "acceleration": (0.0, 0),
    "angle": (0.0, 0),
    "angular_velocity": (-0.5, 0),
    "angular_acceleration": (-1.0, 0),
    "density": (0.0, 1),
    "mass": (3.0, 1),
    "inertia": (5.0, 1),  # mass moment of inertia [kg m^2]
    "force": (3.0, 1),
    "moment": (4.0, 1),
    "pressure": (1.0, 1),
    "energy": (4.0, 1),
    "power": (3.5, 1),
    "stiffness": (2.0, 1),  # force per length [N/m]
    "linear_damping": (2.5, 1),  # force per velocity [N s/m]
    "quadratic_damping": (2.0, 1),  # force per velocity squared [N s^2/m^2]
    "line_mass": (2.0, 1),  # mass per length [kg/m]
    "axial_stiffness": (3.0, 1),  # EA [N]
}

#: Matrix kinds -> (k, row power, column power): entry (i, j) scales as
#: rho_ratio * lam^(k + a r_i + b r_j), r = 0 translation, 1 rotation.
#: A matrix that maps state j (a length or angle differentiated n times) to load i has
#: k = 2 + n/2 (load ~ rho L^(3 + r_i), state ~ L^(1 - r_j) T^-n): mass n = 2 -> 3,
#: linear damping n = 1 -> 2.5, restoring n = 0 -> 2. Quadratic damping multiplies
#: |nu_j| nu_j ~ L^(2 (1 - r_j)) T^-2 = L^(1 - 2 r_j), so its entry scales as
#: L^(3 + r_i - 1 + 2 r_j) = L^(2 + r_i + 2 r_j): not symmetric in i and j.
MATRIX_EXPONENTS: dict[str, tuple[float, float, float]] = {
    "mass": (3.0, 1.0, 1.0),
    "linear_damping": (2.5, 1.0, 1.0),
    "restoring": (2.0, 1.0, 1.0),
    "quadratic_damping": (2.0, 1.0, 2.0),
}

#: r_i: 0 for the translational DOF (surge, sway, heave), 1 for the rotational ones.
ROTATIONAL = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0])


def scale_factor(kind: str, lam: float, rho_ratio: float = 1.0) -> float:
    """Factor that takes a scalar quantity of ``kind`` from one Froude scale to another.

    Parameters
    ----------
    kind : str
        One of ``length, area, volume, time, period, frequency, velocity, acceleration,
        angle, angular_velocity, angular_acceleration, density, mass, inertia, force, moment,
        pressure, energy, power, stiffness, linear_damping, quadratic_damping, line_mass,
        axial_stiffness``.
    lam : float
        Length ratio L_to / L_from (> 0). [-]
    rho_ratio : float
        Water density ratio rho_to / rho_from. [-]

    Returns
    -------
    float
        ``rho_ratio**d * lam**e`` (thesis eq. 2.39: e.g. force lam^3, moment lam^4, time
        lam^0.5).
    """
    try:
        e, d = _QUANTITY_EXPONENTS[kind]
    except KeyError:
        raise ValueError(
            f"scale_factor: kind={kind!r} is not known; allowed: {sorted(_QUANTITY_EXPONENTS)}"
        ) from None
    _check_lam(lam, rho_ratio)
    return float(rho_ratio**d * lam**e)


def matrix_exponents(k: float | str, col_power: float = 1.0) -> Array:
    """The 6x6 lambda exponents ``k + r_i + col_power r_j`` of a matrix (errata 12).

    Parameters
    ----------
    k : float or str
        Base exponent, or a kind from :data:`MATRIX_EXPONENTS` (``"mass"``,
        ``"linear_damping"``, ``"restoring"``, ``"quadratic_damping"``), which then also sets
        ``col_power``.
    col_power : float
        Multiplier of r_j (2 for quadratic damping coefficients, else 1).
    """
    row_power = 1.0
    if isinstance(k, str):
        try:
            k, row_power, col_power = MATRIX_EXPONENTS[k]
        except KeyError:
            raise ValueError(
                f"matrix kind {k!r} is not known; allowed: {sorted(MATRIX_EXPONENTS)} or a number"
            ) from None
    return float(k) + row_power * ROTATIONAL[:, None] + col_power * ROTATIONAL[None, :]


def scale_matrix(
    M: Array, lam: float, rho_ratio: float, k: float | str, col_power: float = 1.0
) -> Array:
    """Froude-scale a 6x6 matrix entry by entry (errata 12).

    Entry (i, j) is multiplied by ``rho_ratio * lam**(k + r_i + col_power * r_j)``.

    Parameters
    ----------
    M : (6, 6) array
        Matrix in the units of load i per state j. [SI]
    lam : float
        Length ratio L_to / L_from. [-]
    rho_ratio : float
        rho_to / rho_from. [-]
    k : float or str
        3 for mass (M_RB, M_A), 2.5 for linear damping, 2 for restoring, or a kind name from
        :data:`MATRIX_EXPONENTS`; ``"quadratic_damping"`` is k = 2 with ``col_power = 2``,
        because D_Q multiplies ``|nu_j| nu_j``.
    col_power : float
        Multiplier of r_j when ``k`` is a number.

    Returns
    -------
    (6, 6) array
    """
    _check_lam(lam, rho_ratio)
    M = np.asarray(M, dtype=float)
    if M.shape != (6, 6):
        raise ValueError(f"scale_matrix: M has shape {M.shape}; allowed: (6, 6)")
    return M * rho_ratio * lam ** matrix_exponents(k, col_power)


def scale_vector(v: Array, lam: float, rho_ratio: float, k: float) -> Array:
    """Froude-scale a 6-vector whose entry i scales as ``rho_ratio * lam**(k + r_i)``.

    E.g. a load vector (k = 3: forces lam^3, moments lam^4), excitation per unit wave
    amplitude (k = 2), mean drift per amplitude squared (k = 1).
    """
    _check_lam(lam, rho_ratio)
    return np.asarray(v, dtype=float) * rho_ratio * lam ** (k + ROTATIONAL)


def scale_vessel(vessel: Vessel, lam: float, rho_to: float | None = None) -> Vessel:
    """A copy of ``vessel`` at another Froude scale (and water density).

    Parameters
    ----------
    vessel : Vessel
    lam : float
        Length ratio L_to / L_from: 100 takes the 1:100 CyberRig I to full scale, 0.01 back.
    rho_to : float or None
        Water density of the result [kg/m^3]; None keeps ``vessel.rho``.

    Returns
    -------
    Vessel
        Matrices scaled entry by entry (errata 12), mass, r_g, draught and wind areas
        scaled, ``scale = vessel.scale / lam``, ``rho = rho_to``; ``source`` records the step.
        ``extras`` are copied unscaled: their meaning belongs to the blocks that read them.
    """
    rho_to = vessel.rho if rho_to is None else float(rho_to)
    rr = rho_to / vessel.rho
    _check_lam(lam, rr)
    wind = None
    if vessel.wind is not None:
        w = vessel.wind
        wind = WindAreas(
            frontal_area=w.frontal_area * lam**2,
            lateral_area=w.lateral_area * lam**2,
            frontal_height=w.frontal_height * lam,
            lateral_height=w.lateral_height * lam,
            length_overall=w.length_overall * lam,
            coefficients=w.coefficients,
        )
    source = dict(vessel.source)
    steps = list(source.get("scaling", []))
    steps.append(
        f"Froude-scaled by lambda = {lam:g} (scale {vessel.scale:g} -> {vessel.scale / lam:g}),"
        f" rho {vessel.rho:g} -> {rho_to:g} kg/m^3, matrices entry by entry (errata 12)"
    )
    source["scaling"] = steps
    return dataclasses.replace(
        vessel,
        mass=vessel.mass * rr * lam**3,
        r_g=np.asarray(vessel.r_g, dtype=float) * lam,
        M_RB=scale_matrix(vessel.M_RB, lam, rr, "mass"),
        M_A=scale_matrix(vessel.M_A, lam, rr, "mass"),
        D_L=scale_matrix(vessel.D_L, lam, rr, "linear_damping"),
        D_Q=scale_matrix(vessel.D_Q, lam, rr, "quadratic_damping"),
        G=scale_matrix(vessel.G, lam, rr, "restoring"),
        rho=rho_to,
        scale=vessel.scale / lam,
        wind=wind,
        draught=vessel.draught * lam,
        extras=dict(vessel.extras),
        source=source,
    )


def scale_hydro(db: HydroDatabase, lam: float, rho_to: float | None = None) -> HydroDatabase:
    """A copy of a hydrodynamic database at another Froude scale (and water density).

    Frequencies scale as lam^-0.5, A(omega) and A(0), A(inf) as mass (k = 3), B(omega) as
    linear damping (k = 2.5), C as restoring (k = 2), the excitation per unit wave amplitude
    as a load per length (force lam^2, moment lam^3; the phase is kept), the mean drift per
    amplitude squared as force lam^1, moment lam^2, water depth as length and the
    displaced volume as lam^3. Headings are unchanged.

    Parameters
    ----------
    db : HydroDatabase
    lam : float
        Length ratio L_to / L_from. [-]
    rho_to : float or None
        Water density of the result [kg/m^3]; None keeps ``db.rho``.
    """
    rho_to = db.rho if rho_to is None else float(rho_to)
    rr = rho_to / db.rho
    _check_lam(lam, rr)
    e_mass = rr * lam ** matrix_exponents("mass")
    e_damp = rr * lam ** matrix_exponents("linear_damping")
    attrs = dict(db.attrs)
    attrs["scaling"] = (
        str(attrs.get("scaling", "")) + f" Froude-scaled by lambda = {lam:g}, "
        f"rho {db.rho:g} -> {rho_to:g} kg/m^3;"
    ).strip()

    def opt(a, f):
        return None if a is None else np.asarray(a) * f

    return HydroDatabase(
        omega=np.asarray(db.omega, dtype=float) / np.sqrt(lam),
        heading=np.array(db.heading, dtype=float),
        added_mass=np.asarray(db.added_mass) * e_mass,
        damping=np.asarray(db.damping) * e_damp,
        restoring=scale_matrix(db.restoring, lam, rr, "restoring"),
        excitation=np.asarray(db.excitation) * (rr * lam ** (2.0 + ROTATIONAL)),
        drift=opt(db.drift, rr * lam ** (1.0 + ROTATIONAL)),
        added_mass_zero=opt(db.added_mass_zero, e_mass),
        added_mass_inf=opt(db.added_mass_inf, e_mass),
        rho=rho_to,
        g=db.g,
        water_depth=db.water_depth * lam,
        displaced_volume=None if db.displaced_volume is None else db.displaced_volume * lam**3,
        attrs=attrs,
        radiation=_scale_radiation(db.radiation, lam, e_mass, e_damp),
    )


def _scale_radiation(model, lam: float, e_mass: Array, e_damp: Array):
    """The fluid-memory model at the new scale: K'(j w') = e_damp K(j w' sqrt(lam)), so with
    K = C (sI - A)^-1 B the realisation becomes A / sqrt(lam), B / sqrt(lam), e_damp C."""
    if model is None:
        return None
    import dataclasses

    r = np.sqrt(lam)
    pairs = [
        dataclasses.replace(p, A=p.A / r, B=p.B / r, C=p.C * e_damp[p.i, p.j]) for p in model.pairs
    ]
    lo, hi = model.omega_range
    return dataclasses.replace(
        model,
        pairs=pairs,
        added_mass_inf=model.added_mass_inf * e_mass,
        omega_range=(lo / r, hi / r),
        attrs=dict(model.attrs, scaling=f"Froude-scaled by lambda = {lam:g}"),
    )


def _check_lam(lam: float, rho_ratio: float) -> None:
    if not (np.isfinite(lam) and lam > 0):
        raise ValueError(f"lambda = {lam!r}; allowed: a finite number > 0")
    if not (np.isfinite(rho_ratio) and rho_ratio > 0):
        raise ValueError(f"density ratio = {rho_ratio!r}; allowed: a finite number > 0")


def scale_scenario(scenario, lam: float, rho_to: float | None = None):
    """Deprecated here: use :func:`posmoor.simulation.scaling.scale_scenario` (same arguments).

    Scaling a whole scenario resolves its vessel and wave band through the engine, so it lives
    above the vessel in the layers (issue 10). This name warns and goes in the release after
    next.
    """
    warnings.warn(
        "posmoor.vessel.scaling.scale_scenario moved to posmoor.simulation.scaling; the old "
        "name goes in the release after next",
        DeprecationWarning,
        stacklevel=2,
    )
    from posmoor.simulation.scaling import scale_scenario as scale

    return scale(scenario, lam, rho_to)
