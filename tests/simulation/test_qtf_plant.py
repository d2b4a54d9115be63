"""Slow drift from the full QTF inside the engine's plant (``waves.slow_drift: full-qtf``).

Checked against independent evaluations: the library's O(N^2) numpy/BLAS sum
(:func:`posmoor.hydro.qtf.slow_drift_load_qtf`), Newman's product form through the QTF that
represents it (:func:`posmoor.hydro.qtf.newman_qtf`), and the mean drift sum a_m^2 D_m of the
diagonal. QTF: the IEA-15 UMaine semi's WAMIT ``.12d`` (../shared/data), on the cyberrig1
rig and database (the wiring, not a physical pairing: posmoor has no IEA-15 rig).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import posmoor
from posmoor.environment.spectra import jonswap
from posmoor.errors import ScenarioError
from posmoor.hydro.qtf import QTF, newman_qtf, read_wamit_12d, slow_drift_load_qtf
from posmoor.scenario.loader import scenario_from_dict
from posmoor.simulation import kernel as K
from posmoor.simulation.engine import Simulation
from posmoor.simulation.plant import build_plant
from posmoor.simulation.qtf_kernel import qtf_arrays

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
F12D = DATA / "iea15-umaine-semi" / "IEA-15-240-RWT-UMaineSemi.12d"

if not F12D.is_file():
    pytest.skip(f"shared QTF file {F12D} is absent", allow_module_level=True)

BASE = [
    "waves.hs=6",
    "waves.tp=11",
    "waves.direction_deg=0",
    "waves.n_components=60",
    "waves.slow_drift=full-qtf",
    f"waves.qtf={F12D}",
    "wind.speed=0",
    "current.speed=0",
    "duration=400",
    "ramp=50",
    "startup=100",
]


def _scenario(extra=()):
    return posmoor.load_scenario("default", BASE + list(extra))


def _loads_at(data, t, x):
    """The kernel's loads (N_LOADS, 6) at instant t and state x (stage 0: exact phases)."""
    out = np.zeros((K.N_LOADS, 6))
    K.record_state(t, np.asarray(x, float), 0.0, data, out)
    return out


def _state(x=0.0, y=0.0, psi=0.0):
    s = np.zeros(12)
    s[0], s[1], s[5] = x, y, psi
    return s


@pytest.fixture(scope="module")
def qtf():
    return read_wamit_12d(F12D, rho=1025.0)


def test_kernel_load_at_a_fixed_rig_equals_the_library_sum(qtf):
    """(c) the plant's per-step load is the library's O(N^2) sum at the same position and
    heading, to round-off, after the ramp and during it (mean on, fluctuation ramped)."""
    plant = build_plant(_scenario(), 10)
    assert plant.qtf is not None and plant.qtf[1].shape == (1, 60, 60, 6)
    data = plant.pack()
    x, y, psi = 12.0, -7.0, np.deg2rad(2.0)
    t = np.linspace(200.0, 800.0, 61)
    lib = slow_drift_load_qtf(t, plant.waves, qtf, psi=psi, x=x, y=y)
    ker = np.array([_loads_at(data, ti, _state(x, y, psi))[K.L_WAVE2] for ti in t])
    scale = np.abs(lib).max(axis=0)
    assert np.all(scale[[0, 2, 4]] > 0)
    np.testing.assert_allclose(ker, lib, rtol=0, atol=1e-9 * scale.max())
    for i in (0, 2, 4):
        assert np.abs(ker[:, i] - lib[:, i]).max() <= 1e-9 * scale[i]
    # inside the ramp: mean + r (F - mean), r the half-cosine of t / ramp
    ramp = 50.0
    sc = plant.sc.copy()
    sc[K.S_RAMP] = ramp
    data = plant.pack(sc=sc)
    tr = 20.0
    r = 0.5 * (1 - np.cos(np.pi * tr / ramp))
    mean = (plant.amp[:, None] ** 2 * qtf.at(plant.omega)[np.arange(60), np.arange(60)].real).sum(0)
    f = slow_drift_load_qtf([tr], plant.waves, qtf)[0]
    np.testing.assert_allclose(
        _loads_at(data, tr, _state())[K.L_WAVE2],
        mean + r * (f - mean),
        rtol=0,
        atol=1e-9 * np.abs(f).max(),
    )


def test_engine_record_equals_the_library_sum_along_the_moving_rig(qtf):
    """(c) along an engine run (the rig moves and yaws): the recorded slow-drift load is the
    library's sum at the recorded position and heading."""
    sc = _scenario(["duration=240", "output.interval=4"])
    sim = Simulation(sc)
    ds = sim.run().dataset
    t = ds.time.values
    keep = t >= 60.0  # after the ramp
    eta = ds.eta.values[keep]
    rec = ds.tau_wave2.values[keep]
    assert np.ptp(eta[:, 0]) > 0.05 and np.abs(eta[:, 5]).max() > 0
    lib = np.array(
        [
            slow_drift_load_qtf([ti], sim.plant.waves, qtf, psi=e[5], x=e[0], y=e[1])[0]
            for ti, e in zip(t[keep], eta, strict=True)
        ]
    )
    np.testing.assert_allclose(rec, lib, rtol=0, atol=1e-9 * np.abs(lib).max())
    assert "full difference-frequency QTF" in ds.tau_wave2.attrs["long_name"]


def _newman_plant(sc):
    """A full-QTF plant whose QTF is Newman's (T = newman_qtf(D)) and whose database drift D
    is made heading-independent (its value at the sea's relative heading 0), so that both
    slow-drift models see the same D whatever the rig's yaw."""
    plant = Simulation(sc).plant
    j = int(np.argmin(np.abs(np.angle(np.exp(1j * plant.headings)))))
    assert abs(plant.headings[j]) < 1e-12  # the database has heading 0: D exactly there
    D = plant.Dr[:, j, :].copy()
    plant.Dr[:] = D[:, None, :]
    T = newman_qtf(D)[:, :, None, :].astype(complex)
    plant.qtf = qtf_arrays(QTF(plant.omega, np.array([0.0]), T), plant.omega)
    return plant, D


def test_full_qtf_with_newman_qtf_is_newman_without_its_sum_frequencies():
    """(a) The identity of the wiring. posmoor's Newman load is the product
    2 (sum s_k r_k a_k cos phi_k)(sum r_k a_k cos phi_k), r = sqrt|D|, s = sign D
    (kernel.eval_waves) = Re(P conj Q) + Re(P Q) with P = sum s r a e^{i phi}, Q = sum r a
    e^{i phi}: a difference-frequency part, which is the full-QTF sum with T = newman_qtf(D),
    and a sum-frequency part Re(P Q). So, at every state and instant of an engine run, the
    full-QTF kernel load equals the Newman kernel load minus Re(P Q) (numpy), to round-off."""
    sc = _scenario(["duration=200", "output.interval=2"])
    plant, D = _newman_plant(sc)
    sim = Simulation(sc, plant=plant)
    ds = sim.run().dataset
    d_qtf = plant.pack()
    q = plant.qtf
    plant.qtf = None
    d_newman = plant.pack()
    plant.qtf = q
    r = np.sqrt(np.abs(D))
    s = np.where(D >= 0, 1.0, -1.0)
    worst = 0.0
    scale = 0.0
    for ti, e, nu in zip(ds.time.values, ds.eta.values, ds.nu.values, strict=True):
        if ti < sim.ramp:
            continue
        x = np.concatenate([e, nu])
        fq = _loads_at(d_qtf, ti, x)[K.L_WAVE2]
        fn = _loads_at(d_newman, ti, x)[K.L_WAVE2]
        ph = plant.omega * ti - plant.kappa * (e[0] * plant.cosb + e[1] * plant.sinb) + plant.phase
        z = plant.amp * np.exp(1j * ph)
        P = (s * r * z[:, None]).sum(0)
        Q = (r * z[:, None]).sum(0)
        worst = max(worst, np.abs(fq - (fn - (P * Q).real)).max())
        scale = max(scale, np.abs(fq).max())
    assert scale > 0
    assert worst <= 1e-9 * scale, worst / scale
    # and the recorded load of the run is the full-QTF one
    last = np.concatenate([ds.eta.values[-1], ds.nu.values[-1]])
    np.testing.assert_allclose(
        ds.tau_wave2.values[-1],
        _loads_at(d_qtf, ds.time.values[-1], last)[K.L_WAVE2],
        rtol=0,
        atol=1e-9 * scale,
    )


def test_mean_of_the_full_qtf_load_is_newman_mean_drift(qtf):
    """(b) For the file's (complex, non-Newman) QTF: over one repetition period of a sea on a
    uniform grid (omega_k = k d_omega) the engine's full-QTF load averages to sum a_m^2 T_mm,
    the mean drift of Newman's model with D the QTF's diagonal, and Newman's engine load with
    that D averages to the same."""
    dw = 0.01
    w = np.arange(30, 161) * dw
    a = np.sqrt(2 * jonswap(w, 6.0, 11.0) * dw)
    eps = np.random.default_rng(3).uniform(0, 2 * np.pi, w.size)
    data = _scenario().model_dump()
    data["waves"]["given"] = {"omega": w.tolist(), "amplitude": a.tolist(), "phase": eps.tolist()}
    sc = scenario_from_dict(data, "qtf-given")
    plant = Simulation(sc).plant
    Dq = qtf.at(w)[np.arange(w.size), np.arange(w.size)].real  # (N, 6), the diagonal
    plant.Dr[:] = Dq[:, None, :]
    expected = (a[:, None] ** 2 * Dq).sum(0)
    d_qtf = plant.pack()
    plant.qtf = None
    d_newman = plant.pack()
    nt = 1024  # > the highest sum-frequency index 2 * 160: every harmonic averages out
    t = 1000.0 + np.arange(nt) * (2 * np.pi / dw) / nt
    x = _state(5.0, 3.0, 0.0)
    full = np.array([_loads_at(d_qtf, ti, x)[K.L_WAVE2] for ti in t]).mean(0)
    newman = np.array([_loads_at(d_newman, ti, x)[K.L_WAVE2] for ti in t]).mean(0)
    assert np.abs(qtf.at(w)[..., 0].imag).max() > 0.1 * np.abs(Dq[:, 0]).max()  # a real QTF
    for i in (0, 2, 4):
        assert full[i] == pytest.approx(expected[i], rel=1e-9)
        assert newman[i] == pytest.approx(expected[i], rel=1e-9)


@pytest.mark.parametrize(
    ("extra", "match"),
    [
        (["waves.qtf=null"], r"waves\.slow_drift = 'full-qtf' needs waves\.qtf"),
        (["waves.second_order=false"], r"waves\.second_order = false"),
        (["waves.spreading_s=4"], r"waves\.spreading_s = 4.*bidirectional"),
        (["waves.qtf=no-such.12d"], r"waves\.qtf = 'no-such\.12d'"),
        (
            ["waves.omega_min=0.1"],
            r"waves\.qtf = .*outside its band \[0\.25, 2\.5\].*omega_min >= 0\.2499974",
        ),
        (["waves.direction_deg=180"], r"waves\.direction_deg = 180.*not covered.*0 deg, \+-5"),
        (["initial.angles_deg=[0, 0, 30]", "initial.mode=given"], r"relative wave heading -30"),
        (
            [
                "scale=100",
                "mooring.layout=null",
                "mooring.type=linear",
                "mooring.natural_periods={surge: 16, sway: 16, yaw: 14}",
                "waves.hs=0.06",
                "waves.tp=1.1",
                "dt=0.02",
            ],
            r"waves\.slow_drift = 'full-qtf' with scale = 100",
        ),
    ],
)
def test_bad_full_qtf_input_is_refused_naming_the_field(extra, match):
    """(d) refused before any work, naming the field, the value and what is allowed."""
    with pytest.raises(ScenarioError, match=match):
        Simulation(_scenario(extra))


def test_newman_stays_the_default():
    sc = posmoor.load_scenario("default", ["duration=10"])
    assert sc.waves.slow_drift == "newman"
    plant = Simulation(sc).plant
    assert plant.qtf is None
    assert K._qtf_pack(plant.qtf, plant.omega.size)[1].size == 0  # zero-size: Newman branch
