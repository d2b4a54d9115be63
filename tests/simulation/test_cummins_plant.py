"""Cummins' equation in the engine's plant (issue 17): fluid memory as plant states.

Checked against the frequency-domain RAO of the same database (``posmoor.analysis.rao``, an
independent linear solve with A(omega), B(omega)), the low-frequency added mass the fit keeps
(natural period of a decay), and the scenario switch's validation.
"""

from __future__ import annotations

import numpy as np
import pytest

import posmoor
from posmoor.errors import ScenarioError
from posmoor.hydro import load_database, save
from posmoor.hydro.cummins import harmonic_fit
from posmoor.hydro.radiation import fit_radiation
from posmoor.simulation.engine import Simulation
from posmoor.simulation.plant import _low_frequency_added_mass
from posmoor.simulation.rao import scenario_rao
from posmoor.vessel.io import load_vessel


@pytest.fixture(scope="module")
def fitted_db(tmp_path_factory) -> str:
    """The built-in cyberrig1 database with its radiation fit, as ``posmoor hydro
    fit-radiation`` stores it."""
    db = load_database("cyberrig1")
    db.radiation = fit_radiation(db)
    if db.added_mass_inf is None:
        db.added_mass_inf = db.radiation.added_mass_inf
    path = tmp_path_factory.mktemp("hydro") / "cyberrig1-fit.nc"
    save(db, path)
    return str(path)


def _rao_overrides(db: str, mode: str, duration: float) -> list[str]:
    """A soft-moored rig (the default linear slot) in a broad, low sea of first-order loads
    only, oblique so that heave, roll and pitch all respond."""
    return [
        f"hydro={db}",
        f"hydro_radiation={mode}",
        "waves.second_order=false",
        "wind.speed=0",
        "current.speed=0",
        "waves.hs=1",
        "waves.tp=35",
        "waves.gamma=1",
        "waves.n_components=30",
        "waves.omega_min=0.12",
        "waves.omega_max=0.8",
        "waves.direction_deg=225",
        f"duration={duration}",
        "output.interval=null",
    ]


def _rao_errors(db: str, mode: str, duration: float, t_skip: float):
    """Time-domain RAO (harmonic fit at the component frequencies) over the frequency-domain
    one, minus 1, for heave, roll and pitch; and the frequency-domain RAO amplitudes."""
    sc = posmoor.load_scenario("default", _rao_overrides(db, mode, duration))
    sim = Simulation(sc)
    assert sim.plant.radiation_mode == mode
    ds = sim.run().dataset
    t = ds.time.values
    keep = t >= t_skip  # the start from rest has decayed (heave damping ~1 % critical)
    w, a, ph = sim.plant.omega, sim.plant.amp, sim.plant.phase
    c = harmonic_fit(t[keep], ds.eta.values[keep][:, 2:5], w)
    td = np.abs(c / (a * np.exp(1j * ph))[:, None])
    fd = np.abs(scenario_rao(sc, omega=w).rao.values[:, 2:5])
    return w, td / fd - 1.0, fd


@pytest.mark.slow
def test_memory_plant_reproduces_frequency_domain_rao(fitted_db):
    w, err, fd = _rao_errors(fitted_db, "memory", 6000.0, 2500.0)
    # around resonance: where the RAO is at least half its peak in the band
    for k, name in enumerate(("heave", "roll", "pitch")):
        near = fd[:, k] >= 0.5 * fd[:, k].max()
        assert near.sum() >= 3, name
        worst = np.max(np.abs(err[near, k]))
        assert worst < 0.05, f"{name}: {worst:.3f} at {w[near][np.argmax(np.abs(err[near, k]))]}"


@pytest.mark.slow
def test_constant_added_mass_plant_is_far_from_the_database_rao(fitted_db):
    # the vessel's calibrated M_A puts heave at 22 s, the database's A(omega) at 30 s
    w, err, fd = _rao_errors(fitted_db, "constant", 3000.0, 800.0)
    near = fd[:, 0] >= 0.5 * fd[:, 0].max()
    assert np.max(np.abs(err[near, 0])) > 0.5
    assert np.max(np.abs(err[:, 1])) > 0.3 and np.max(np.abs(err[:, 2])) > 0.3


def _surge_period(db: str, mode: str) -> tuple[float, dict]:
    """Period of a surge decay from 2 m in still water (zero up-crossings of the last two
    periods), and the plant's natural periods."""
    sc = posmoor.load_scenario(
        "default",
        [
            f"hydro={db}",
            f"hydro_radiation={mode}",
            "waves.spectrum=none",
            "wind.speed=0",
            "current.speed=0",
            "initial.position=[2, 0, 0]",
            "duration=700",
            "dt=0.5",
            "output.interval=null",
        ],
    )
    sim = Simulation(sc)
    ds = sim.run().dataset
    t, x = ds.time.values, ds.eta.values[:, 0]
    up = np.nonzero((x[:-1] < 0) & (x[1:] >= 0))[0]
    tc = t[up] - x[up] * (t[up + 1] - t[up]) / (x[up + 1] - x[up])
    assert tc.size >= 3
    return float(np.mean(np.diff(tc[-3:]))), sim.plant.natural_periods


def test_slow_modes_keep_low_frequency_added_mass(fitted_db):
    """With memory the plant's inertia is M_RB + A_inf, yet a slow surge decay oscillates with
    the low-frequency added mass A(omega) of its own frequency, which the fit keeps: its
    period solves omega^2 = k / (m + A11(omega)), 5 % longer than with A_inf alone."""
    db = load_database(fitted_db)
    model = db.radiation
    a0 = _low_frequency_added_mass(db)  # this database has no A(0): A at 0.03 rad/s
    # the fit follows the data's slow added mass (surge, sway, heave, roll, pitch; 5 %: the
    # surge-surge fit of this database stops at 4.2 % max error A, its largest order)
    a_fit = model.added_mass(db.omega[:1])[0]
    for i in range(5):
        assert abs(a_fit[i, i] / a0[i, i] - 1) < 0.05, i
    T, periods = _surge_period(fitted_db, "memory")
    m = load_vessel("cyberrig1").M_RB[0, 0]
    # the plant's undamped period uses M_RB + a0: the stiffness of the 1-DOF equivalent
    k = (m + a0[0, 0]) * (2 * np.pi / periods["surge"]) ** 2
    w = 2 * np.pi / T
    for _ in range(30):  # omega = sqrt(k / (m + A11(omega))), fixed point
        w = np.sqrt(k / (m + model.added_mass(np.array([w]))[0][0, 0]))
    assert abs(T * w / (2 * np.pi) - 1) < 0.005, (T, 2 * np.pi / w)
    T_inf = 2 * np.pi * np.sqrt((m + model.added_mass_inf[0, 0]) / k)
    assert T / T_inf - 1 > 0.04, (T, T_inf)


def test_memory_without_fit_is_refused_naming_the_field():
    sc = posmoor.load_scenario("default", ["hydro_radiation=memory", "duration=10"])
    with pytest.raises(ScenarioError, match=r"hydro\.radiation = 'memory'.*no radiation fit"):
        Simulation(sc)


def test_hydro_mapping_takes_radiation_and_default_stays_constant(tmp_path):
    # the built-in database has no fit: the default (golden) plant is the constant one
    assert Simulation(posmoor.load_scenario("default", ["duration=10"])).plant.radiation is None
    f = tmp_path / "s.yaml"
    f.write_text("hydro: {database: cyberrig1, radiation: constant}\nduration: 10\n")
    sc = posmoor.load_scenario(str(f))
    assert sc.hydro == "cyberrig1" and sc.hydro_radiation == "constant"
    f.write_text("hydro: {database: cyberrig1, radiaton: memory}\nduration: 10\n")
    with pytest.raises(ScenarioError, match="radiation"):
        posmoor.load_scenario(str(f))


def test_memory_time_step_checked_against_the_radiation_poles(fitted_db):
    sc = posmoor.load_scenario(
        "default",
        [
            f"hydro={fitted_db}",
            "waves.omega_max=0.6",
            "dt=1.0",
            "duration=10",
            "output.interval=null",
        ],
    )
    with pytest.raises(ScenarioError, match=r"dt = 1\.0 s: too long for the fluid-memory"):
        Simulation(sc)
