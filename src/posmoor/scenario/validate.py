"""One validation path for ``posmoor run`` and ``posmoor scenario check``.

:func:`prepare` builds everything a run builds (vessel, database, plant, mooring, every block
and their wiring) without integrating, and adds the cross-checks that need the built plant
(depths against draught and fairleads, sensor rates against the run, wave band against the
database, rate sources that exist). ``scenario check`` calls it and stops; ``run`` calls it and
integrates. So the two refuse the same inputs, before any work, naming the field.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from posmoor.errors import (
    InputError,
    OutputPathError,
    PosmoorError,
    ResourceLimitError,
    ScenarioError,
    excerpt,
)
from posmoor.scenario.models import Scenario

__all__ = [
    "DEFAULT_MAX_STEPS",
    "Prepared",
    "check_output_dir",
    "default_output_dir",
    "max_memory_mb",
    "max_steps",
    "recording_bytes",
    "prepare",
    "safe_name",
]

DEFAULT_MAX_STEPS = 5_000_000
"""Most plant steps a run may take without ``--allow-long`` (``POSMOOR_MAX_STEPS``) [-]."""

STEPS_PER_SECOND = 2.0e3
"""Rough throughput for the estimate in the refusal: the default storm (quasi-static lines,
dt 0.2 s) ran at 370x real time, 1 850 steps/s, on the 2-core development machine [1/s]."""

DEFAULT_MAX_MEMORY_MB = 4096
"""Largest memory a run's preallocated records may take (``POSMOOR_MAX_MEMORY_MB``) [MB]."""

MAX_PATH_BYTES = 4096
MAX_NAME_BYTES = 255
RESULT_FILES = ("results.nc", "summary.json")


@dataclass
class Prepared:
    """A scenario built and checked, ready to run."""

    scenario: Scenario
    simulation: object
    warnings: list[str] = field(default_factory=list)


def max_steps() -> int:
    """The step limit: :data:`DEFAULT_MAX_STEPS` or ``POSMOOR_MAX_STEPS`` from the environment."""
    raw = os.environ.get("POSMOOR_MAX_STEPS")
    if raw is None:
        return DEFAULT_MAX_STEPS
    try:
        v = int(float(raw))
    except ValueError:
        raise InputError(
            f"environment variable POSMOOR_MAX_STEPS = {excerpt(raw)}: allowed: a whole number > 0"
        ) from None
    if v <= 0:
        raise InputError(f"environment variable POSMOOR_MAX_STEPS = {raw}: allowed: > 0")
    return v


def max_memory_mb() -> float:
    """The memory limit: :data:`DEFAULT_MAX_MEMORY_MB` or ``POSMOOR_MAX_MEMORY_MB``. [MB]"""
    raw = os.environ.get("POSMOOR_MAX_MEMORY_MB")
    if raw is None:
        return float(DEFAULT_MAX_MEMORY_MB)
    try:
        v = float(raw)
    except ValueError:
        raise InputError(
            f"environment variable POSMOOR_MAX_MEMORY_MB = {excerpt(raw)}: allowed: a number > 0"
        ) from None
    if not (np.isfinite(v) and v > 0):
        raise InputError(f"environment variable POSMOOR_MAX_MEMORY_MB = {raw}: allowed: > 0")
    return v


def recording_bytes(sc: Scenario, sim=None) -> int:
    """Estimated memory of a run's records [bytes]: the recorder's preallocated rows (state,
    loads, wave elevation, line tensions, recorded bus signals; without ``sim``: state, loads
    and elevation only, a lower bound), counted twice because writing the results copies
    them, plus the plant's per-step arrays (wind at every half step)."""
    from posmoor.simulation.kernel import N_LOADS

    n = int(round(sc.duration / sc.dt))
    stride = int(round((sc.output.interval or sc.dt) / sc.dt))
    n_out = n // stride + 1
    per_row = 12 + N_LOADS * 6 + 1
    if sim is not None:
        n_lines = int(sim.plant.ml[2].size) if sim.plant.ml else 0
        per_row += sim.bus.n_recorded + 2 * n_lines
    return int(8 * (2 * n_out * per_row + 2 * n + 3))


def _check_memory(sc: Scenario, sim=None) -> None:
    need = recording_bytes(sc, sim) / 1e6
    limit = max_memory_mb()
    if need > limit:
        raise ResourceLimitError(
            f"duration = {sc.duration} s with dt = {sc.dt} s and output.interval = "
            f"{sc.output.interval} s records {need:.4g} MB (estimate: the preallocated "
            f"results, twice for writing them, and the plant's per-step wind), more than the "
            f"limit of {limit:.4g} MB; allowed: a coarser output.interval or a shorter run, "
            "or raise POSMOOR_MAX_MEMORY_MB (--allow-long does not lift it)",
            sc.name,
        )


def _check_steps(sc: Scenario, allow_long: bool) -> None:
    n = int(round(sc.duration / sc.dt))
    limit = max_steps()
    if n > limit and not allow_long:
        secs = n / STEPS_PER_SECOND
        raise ResourceLimitError(
            f"duration = {sc.duration} s with dt = {sc.dt} s is {n:.3g} plant steps, more "
            f"than the limit of {limit:.3g} (about {_human(secs)} of wall time at "
            f"~{STEPS_PER_SECOND:.0e} steps/s as with quasi-static lines); "
            "allowed: pass --allow-long (or Python allow_long=True), or raise POSMOOR_MAX_STEPS",
            sc.name,
        )


def _human(seconds: float) -> str:
    if seconds < 120:
        return f"{seconds:.0f} s"
    if seconds < 7200:
        return f"{seconds / 60:.0f} min"
    if seconds < 2 * 86400:
        return f"{seconds / 3600:.1f} h"
    return f"{seconds / 86400:.1f} days"


def _late_events(sc: Scenario) -> list[str]:
    """Faults and failures timed at or after the end of the run (they never happen)."""
    out = []
    T = sc.duration
    for i, f in enumerate(sc.mooring.failures):
        if f.time is not None and f.time >= T:
            out.append(
                f"mooring.failures[{i + 1}].time = {f.time} s is at or after the end "
                f"of the run (duration = {T} s): line {f.line} never breaks"
            )
    if sc.thrusters is not None:
        for i, f in enumerate(sc.thrusters.failures):
            if f.time >= T:
                out.append(
                    f"thrusters.failures[{i + 1}].time = {f.time} s is at or after the "
                    f"end of the run (duration = {T} s): thruster {f.thruster} never fails"
                )
    if sc.sensors is not None:
        for name in ("position", "gyro", "wind", "tension"):
            s = getattr(sc.sensors, name, None)
            for i, w in enumerate(getattr(s, "faults", []) or []):
                if w.start >= T:
                    out.append(
                        f"sensors.{name}.faults[{i + 1}].start = {w.start} s is at or "
                        f"after the end of the run (duration = {T} s): it never happens"
                    )
    return out


def _rate_sources(sc: Scenario) -> list[str]:
    """Roll-pitch damping reading a rate source that is not in the loop (raise at build)."""
    ctl = sc.control
    if ctl is None or not getattr(ctl, "rpd_on", False):
        return []
    src = ctl.rpd.rate_source
    if src == "gyro" and (sc.sensors is None or not sc.sensors.gyro.enabled):
        return [
            "control.rpd.rate_source = 'gyro' but the rate gyros are off; allowed: set "
            "sensors.gyro.enabled: true, or rate_source observer or true"
        ]
    if src == "observer" and (sc.observer is None or sc.observer.kind == "none"):
        return [
            "control.rpd.rate_source = 'observer' but there is no observer; allowed: set "
            "observer.kind passive or ekf, or rate_source gyro or true"
        ]
    return []


def _thruster_depths(sc: Scenario, vessel) -> list[str]:
    """Thrusters must be under water (z down): a propeller in air gives no thrust."""
    out = []
    ctl = sc.control
    if ctl is not None and ctl.thruster_depth is not None and ctl.thruster_depth <= 0:
        out.append(
            f"control.thruster_depth = {ctl.thruster_depth} m puts the thrusters at or above "
            "the waterline (z is down); allowed: > 0 m below the waterline"
        )
    if sc.thrusters is not None and sc.thrusters.enabled:
        units = ((vessel.extras or {}).get("thrusters") or {}).get("units") or []
        for i, u in enumerate(units):
            pos = u.get("position") if isinstance(u, dict) else None
            if isinstance(pos, list | tuple) and len(pos) == 3 and float(pos[2]) <= 0:
                out.append(
                    f"vessel {excerpt(sc.vessel)}: extras.thrusters.units[{i + 1}].position z = "
                    f"{pos[2]} m is at or above the waterline (z down); allowed: > 0"
                )
    return out


RK4_REAL_LIMIT = 2.78
"""|lambda h| beyond which classical RK4 is unstable on the negative real axis [-]."""


def _observer_stability(sim) -> list[str]:
    """The passive observer's error dynamics: stable, and stable at its RK4 sample time.

    With the plant equal to the observer's model, the estimation error obeys
    ``e' = F e`` with ``F`` the Jacobian of the observer's right-hand side (thesis eq. 3.1)
    in its own state; a gain of the wrong sign (``observer.raw.K1 = -1e6``) gives an
    eigenvalue with a positive real part, an excessive one an eigenvalue beyond RK4's
    stability bound at the observer's sample time. Found here, before the run, instead of a
    quadratic-programme failure minutes into it.
    """
    from posmoor.navigation.model import N_STATE, npo_rhs
    from posmoor.navigation.observers import PassiveObserver

    out = []
    for b in sim.blocks:
        if not isinstance(b, PassiveObserver):
            continue
        n = N_STATE  # xi (12), eta, b, nu (6 each)
        y, have, tau = np.zeros(6), np.ones(6), np.zeros(6)
        args = (y, have, tau, b.gains, b.model, b.Minv, b.Aw)
        F = np.empty((n, n))
        for j in range(n):
            dx = np.zeros(n)
            dx[j] = 1e-6
            F[:, j] = (npo_rhs(dx, *args) - npo_rhs(-dx, *args)) / 2e-6
        lam = np.linalg.eigvals(F)
        scale = float(np.max(np.abs(lam))) if lam.size else 0.0
        worst = lam[int(np.argmax(lam.real))]
        if worst.real > 1e-6 * max(scale, 1.0):
            out.append(
                f"observer gains: the estimation error grows (eigenvalue {worst.real:.3g} "
                f"{worst.imag:+.3g}j 1/s of the error dynamics, thesis eq. 3.1); check the signs "
                "and sizes of observer.raw K1..K4; allowed: gains whose error dynamics decay"
            )
        elif scale * b.sample_time > RK4_REAL_LIMIT:
            out.append(
                f"observer gains: fastest error mode {scale:.3g} 1/s is too fast for the "
                f"observer's RK4 step {b.sample_time} s (|lambda h| = {scale * b.sample_time:.3g}"
                f" > {RK4_REAL_LIMIT}); allowed: smaller gains (observer.raw) or a shorter "
                f"observer.sample_time (<= {RK4_REAL_LIMIT / scale:.3g} s)"
            )
    return out


def _initial_state(sc: Scenario, plant) -> list[str]:
    """An initial state beyond the divergence bounds is an input error, not a divergence."""
    x0 = np.concatenate(
        [sc.initial.position, np.deg2rad(sc.initial.angles_deg), sc.initial.velocity]
    )
    bound = np.asarray(plant.bound, dtype=float)
    fields = (
        [("initial.position", i, "m") for i in range(3)]
        + [("initial.angles_deg", i, "deg") for i in range(3)]
        + [("initial.velocity", i, "m/s or rad/s") for i in range(6)]
    )
    out = []
    for k, (name, i, unit) in enumerate(fields):
        if abs(x0[k]) >= bound[k]:
            given = sc.initial.angles_deg[i] if "angles" in name else x0[k]
            limit = np.rad2deg(bound[k]) if "angles" in name else bound[k]
            out.append(
                f"{name}[{i + 1}] = {given:.6g} {unit}: beyond the bound {limit:.3g} {unit} at "
                "which a run is declared diverged; allowed: |value| < the bound"
            )
    return out


def _built_checks(sc: Scenario, sim) -> tuple[list[str], list[str]]:
    """Cross-checks that need the built plant: (problems, warnings)."""
    plant = sim.plant
    v = plant.vessel
    problems: list[str] = (
        _initial_state(sc, plant) + _thruster_depths(sc, v) + _observer_stability(sim)
    )
    warnings: list[str] = []
    draught = float(getattr(v, "draught", 0.0) or 0.0)
    if draught > 0 and sc.water_depth <= draught:
        problems.append(
            f"water_depth = {sc.water_depth} m is not below the vessel's draught "
            f"({draught:.4g} m); allowed: water_depth > {draught:.4g} m"
        )
    system = plant.mooring_system
    if system is not None:
        zf = float(np.max(system.fairleads_body[:, 2]))
        if sc.water_depth <= zf:
            problems.append(
                f"water_depth = {sc.water_depth} m is not below the fairleads "
                f"({zf:.4g} m below the waterline); allowed: water_depth > {zf:.4g} m"
            )
        if abs(system.depth - sc.water_depth) > 0.01 * sc.water_depth:
            problems.append(
                f"water_depth = {sc.water_depth} m but the layout "
                f"{excerpt(sc.mooring.layout)} puts its anchors at {system.depth:.4g} "
                "m; allowed: the same depth within 1 % (edit one of them)"
            )
    for b in sim.blocks:
        st = float(getattr(b, "sample_time", 0.0))
        if st > sc.duration / 2:
            problems.append(
                f"block {getattr(b, 'name', type(b).__name__)}: sample_time = {st} s "
                f"gives fewer than 2 samples in duration = {sc.duration} s; allowed: "
                f"sample_time <= {sc.duration / 2:.6g} s"
            )
    if plant.hydro is not None:
        for msg in _hydro_consistency(sc, v, plant.hydro):
            (warnings if sc.hydro_consistency == "warn" else problems).append(msg)
    waves_asked = sc.waves.spectrum != "none" and sc.waves.hs > 0
    if waves_asked and plant.waves is None:
        warnings.append(
            f"waves.hs = {sc.waves.hs} m but the vessel has no hydrodynamic database "
            "(hydro: null): the run has no wave loads"
        )
    if waves_asked and plant.waves is not None:
        comps = plant.waves
        hm0 = 4.0 * float(np.sqrt(0.5 * np.sum(np.asarray(comps.amplitude) ** 2)))
        if not (np.isfinite(hm0) and hm0 >= 0.5 * sc.waves.hs):
            db = plant.hydro
            band = f"{comps.omega.min():.3f} .. {comps.omega.max():.3f}"
            dbb = (
                f"; the database covers {float(db.omega.min()):.3f} .. "
                f"{float(db.omega.max()):.3f} rad/s"
                if db is not None
                else ""
            )
            problems.append(
                f"waves: the components ({band} rad/s) carry Hm0 = {hm0:.3g} m of "
                f"the requested hs = {sc.waves.hs} m{dbb}; allowed: a band holding "
                "the spectrum's energy (check waves.tp, omega_min, omega_max, hydro)"
            )
    return problems, warnings


def _hydro_consistency(sc: Scenario, vessel, db) -> list[str]:
    """Database against vessel: displacement and waterplane area (heave restoring).

    Both are at the scenario's scale and density here. Roll and pitch restoring are not
    compared: databases differ in whether C44/C55 hold the gravity term m g z_G.
    """
    from posmoor.scenario.models import HYDRO_TOLERANCE as tol

    out = []
    name = excerpt(sc.hydro or vessel.hydro)
    fix = "allowed: a database of this hull (or hydro_consistency: warn)"
    if db.displaced_volume is not None:
        disp_db = db.rho * db.displaced_volume
        if abs(disp_db - vessel.mass) > tol * vessel.mass:
            out.append(
                f"hydro = {name}: displacement rho V = {disp_db:.5g} kg differs from the "
                f"vessel's mass {vessel.mass:.5g} kg by {100 * abs(disp_db / vessel.mass - 1):.1f} "
                f"% (> {100 * tol:g} %); {fix}"
            )
    c33_db, c33_v = float(db.restoring[2, 2]), float(vessel.G[2, 2])
    if c33_v > 0 and abs(c33_db - c33_v) > tol * c33_v:
        rg = db.rho * db.g
        out.append(
            f"hydro = {name}: waterplane area C33 / (rho g) = {c33_db / rg:.5g} m^2 differs "
            f"from the vessel's {c33_v / rg:.5g} m^2 (heave restoring {c33_db:.5g} vs "
            f"{c33_v:.5g} N/m, > {100 * tol:g} %); {fix}"
        )
    return out


def prepare(sc: Scenario, *, allow_long: bool = False) -> Prepared:
    """Build and check everything a run needs, without integrating.

    Parameters
    ----------
    sc : Scenario
        A validated scenario.
    allow_long : bool
        Accept runs of more than :func:`max_steps` plant steps.

    Returns
    -------
    Prepared
        The built :class:`~posmoor.simulation.engine.Simulation` and warnings.

    Raises
    ------
    ScenarioError
        Every problem found, each naming its field; :class:`ResourceLimitError` for a run
        beyond the step limit.
    """
    from posmoor.simulation.engine import Simulation

    _check_steps(sc, allow_long)
    _check_memory(sc)  # a lower bound, before the plant allocates its per-step arrays
    notes = []
    if sc.mooring.type == "none" and sc.mooring.layout is not None:
        # no lines: the (full-scale) layout is not needed at any scale, and not loaded
        notes.append(
            f"mooring.layout = {excerpt(sc.mooring.layout)} is not used with mooring.type none"
        )
        sc = sc.model_copy(
            update={"mooring": sc.mooring.model_copy(update={"layout": None, "fairlead_z": None})}
        )
    problems = _rate_sources(sc)
    if problems:
        raise ScenarioError(problems, sc.name)
    try:
        sim = Simulation(sc)
    except PosmoorError:
        raise
    except (
        ValueError,
        KeyError,
        IndexError,
        TypeError,
        ArithmeticError,
        np.linalg.LinAlgError,
    ) as err:
        # a block refusing its configuration with a plain exception: still the user's input
        raise ScenarioError(
            [f"the run cannot be built: {type(err).__name__}: {excerpt(str(err), 300)}"], sc.name
        ) from None
    _check_memory(sc, sim)  # with every recorded signal, before the recorder allocates them
    problems, warnings = _built_checks(sc, sim)
    if problems:
        raise ScenarioError(problems, sc.name)
    return Prepared(sc, sim, notes + _late_events(sc) + warnings)


_UNSAFE = re.compile(r"[^A-Za-z0-9._-]+")


def safe_name(name: str, limit: int = 80) -> str:
    """A scenario name made safe as one folder name: no separators, no ``..``, bounded length."""
    s = _UNSAFE.sub("_", str(name)).strip("._-")
    s = re.sub(r"\.{2,}", "_", s)[:limit]
    return s or "unnamed"


def default_output_dir(sc: Scenario) -> Path:
    """``posmoor-out-NAME`` in the working folder, from the sanitised scenario name."""
    return Path(f"posmoor-out-{safe_name(sc.name)}")


def check_output_dir(path: Path, overwrite: bool = False) -> None:
    """Refuse an output folder that cannot be written or would overwrite results, before a run.

    Raises
    ------
    OutputPathError
        The path is a file, too long, under a file, not writable, or a folder holding
        ``results.nc`` / ``summary.json`` (unless ``overwrite``).
    """
    p = Path(path)
    src = "--output"
    raw = os.fsencode(str(p))
    if len(raw) > MAX_PATH_BYTES or any(len(part) > MAX_NAME_BYTES for part in raw.split(b"/")):
        raise OutputPathError(
            f"{excerpt(str(p))}: too long; allowed: at most {MAX_NAME_BYTES} "
            f"bytes per name and {MAX_PATH_BYTES} in all",
            src,
        )
    if p.exists() and not p.is_dir():
        raise OutputPathError(f"{excerpt(str(p))} is a file; allowed: a folder (new or empty)", src)
    if p.is_dir():
        held = [f for f in RESULT_FILES if (p / f).exists()]
        if held and not overwrite:
            raise OutputPathError(
                f"{excerpt(str(p))} already holds results ({', '.join(held)}); "
                "allowed: a new folder, or pass --overwrite",
                src,
            )
        target = p
    else:
        target = p.parent if str(p.parent) else Path(".")
        while not target.exists() and target != target.parent:
            target = target.parent
        if target.exists() and not target.is_dir():
            raise OutputPathError(
                f"{excerpt(str(p))}: {target} is a file, not a folder; "
                "allowed: a path under a folder",
                src,
            )
    if not os.access(target, os.W_OK | os.X_OK):
        raise OutputPathError(
            f"{excerpt(str(p))}: the folder {target} is not writable; "
            "allowed: a folder you can write to",
            src,
        )
