"""The closed-loop study (docs/closed-loop-study.md, posmoor issue 6) at short durations.

Full scale (thesis-study): PID removes the mean offset and most of the slow surge; with the
observer and a drifting DGNSS it raises the low-frequency roll above the passive rig, and
RPD takes part of that back; true states put the wave-frequency motion into the demand.
Model scale (model-tank-rpd): a 1.5 s camera delay puts the observer's rate estimate more
than 90 deg late at the roll/pitch resonance, so RPD on it removes damping, while the gyro
rates stay within 45 deg and damp; the linear analysis with the same lag as a delay agrees.
"""

import numpy as np
import pytest

from posmoor.analysis.linear import LinearSystem
from posmoor.analysis.spectra import response_spectrum
from posmoor.control.blocks import design_control
from posmoor.control.stability import StabilityModel
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import build_plant
from posmoor.simulation.scaling import scale_scenario
from posmoor.studies.compare import run_variants

FULL = ["duration=1500", "output.interval=0.8"]
LINEAR = {"type": "linear", "natural_periods": {"surge": 166.4, "sway": 157.6, "yaw": 139.2}}


def _band_std(t, x, lo, hi, t0):
    k = t >= t0
    w, S = response_spectrum(t[k], x[k], nperseg=min(1024, int(k.sum())))
    b = (w >= lo) & (w < hi)
    return float(np.sqrt(np.trapezoid(S[b], w[b])))


def test_study_scenarios_are_the_thesis_sea_states():
    sc = load_scenario("thesis-study")
    assert (sc.waves.hs, sc.waves.tp, sc.waves.gamma) == (5.0, 7.854, 3.3)
    assert 2 * np.pi / sc.waves.tp == pytest.approx(0.8, rel=1e-4)  # errata 5
    assert sc.mooring.type == "quasi-static" and sc.mooring.layout == "north-sea"
    assert sc.control.mode == "pid+rpd" and sc.thrusters.method == "qp"
    harsh = load_scenario("thesis-study-harsh")
    assert harsh.waves.hs == 9.5 and harsh.waves.tp == 13.5
    assert harsh.wind.speed > sc.wind.speed and harsh.current.speed > sc.current.speed


def test_model_tank_rpd_is_the_froude_scaled_study():
    """The YAML's numbers are scale_scenario / froude_scaled of thesis-study (linear slot)."""
    full = load_scenario("thesis-study")
    d = full.model_dump()
    d["mooring"] = dict(LINEAR)
    d["sensors"] = d["observer"] = d["control"] = None
    scaled = scale_scenario(type(full).model_validate(d), 0.01)
    tank = load_scenario("model-tank-rpd")
    assert tank.scale == scaled.scale == 100.0
    assert tank.dt == pytest.approx(scaled.dt) and tank.duration == pytest.approx(scaled.duration)
    for ax in ("surge", "sway", "yaw"):
        assert getattr(tank.mooring.natural_periods, ax) == pytest.approx(
            getattr(scaled.mooring.natural_periods, ax)
        )
    assert tank.thrusters.allocation_sample_time == pytest.approx(
        scaled.thrusters.allocation_sample_time
    )
    ctl = full.control.froude_scaled(100.0)
    for ax in ("surge", "sway", "yaw"):
        assert getattr(tank.control.pid, ax).period == pytest.approx(getattr(ctl.pid, ax).period)
        assert getattr(tank.control.reference, ax).period == pytest.approx(
            getattr(ctl.reference, ax).period
        )
    assert tank.control.sample_time == pytest.approx(ctl.sample_time)
    assert tank.sensors.position.latency_samples * tank.dt == pytest.approx(1.5)


@pytest.fixture(scope="module")
def full_scale():
    return run_variants(
        "thesis-study",
        [
            "passive:control.mode=passive,thrusters.enabled=false,sensors=null,observer=null",
            "pid:control.mode=pid",
            "pid+rpd:control.mode=pid+rpd",
            "pid true:control.mode=pid,control.feedback=true-state,sensors=null,observer=null",
        ],
        FULL,
    )


def test_pid_removes_the_mean_offset_and_most_slow_surge(full_scale):
    out = {}
    for name, res in full_scale.items():
        ds = res.dataset
        t, x = ds.time.values, ds.eta.sel(dof="surge").values
        out[name] = (float(np.mean(x[t > 600])), _band_std(t, x, 0.0, 0.1, 300.0))
    print({k: tuple(round(v, 3) for v in vals) for k, vals in out.items()})
    assert out["passive"][0] < -5.0  # the rig sits on its lines downstream of the loads
    assert abs(out["pid"][0]) < 1.5  # the integral brings it back to the setpoint
    assert out["pid"][1] < 0.6 * out["passive"][1]


def test_observer_and_dgnss_drift_excite_roll_and_rpd_takes_some_back(full_scale):
    band = {}
    for name, res in full_scale.items():
        ds = res.dataset
        t = ds.time.values
        band[name] = [
            _band_std(t, np.rad2deg(ds.eta.sel(dof=d).values), 0.1, 0.25, 300.0)
            for d in ("roll", "pitch")
        ]
    print({k: [round(v, 4) for v in vals] for k, vals in band.items()})
    assert band["pid"][0] > 5 * band["passive"][0]  # roll near its 39 s resonance
    assert band["pid+rpd"][0] < 0.85 * band["pid"][0]
    assert band["pid+rpd"][1] < 0.9 * band["pid"][1]


def test_true_states_feed_the_wave_motion_to_the_thrusters(full_scale):
    wf = {}
    for name in ("pid", "pid true"):
        ds = full_scale[name].dataset
        t = ds.time.values
        wf[name] = _band_std(t, ds.tau_demand.sel(dof="surge").values, 0.4, 2.0, 300.0)
    print({k: f"{v / 1e3:.0f} kN" for k, v in wf.items()})
    assert wf["pid true"] > 5 * wf["pid"]


def _delayed_rates(tau: float, sections: int = 8) -> LinearSystem:
    """nu_hat = nu with p, q delayed by tau (all-pass cascade); else exact."""
    a = 2 * sections / tau
    n = 2 * sections
    A, B, C = np.zeros((n, n)), np.zeros((n, 18)), np.zeros((12, n))
    D = np.hstack([np.eye(12), np.zeros((12, 6))])
    for j, col in enumerate((9, 10)):
        o = j * sections
        for k in range(sections):  # section k: x' = -a x + u_k, y_k = 2 a x - u_k
            A[o + k, o + k] = -a
            # u_k = y_{k-1} = 2 a x_{k-1} - u_{k-1}, unrolled down to the input nu
            for m in range(k):
                A[o + k, o + m] += 2 * a * (-1.0) ** (k - 1 - m)
            B[o + k, col] = (-1.0) ** k
        C[col, o : o + sections] = [2 * a * (-1.0) ** (sections - 1 - m) for m in range(sections)]
        D[col, col] = (-1.0) ** sections
    return LinearSystem(A, B, C, D)


def test_delay_hook_is_a_pure_delay():
    from posmoor.navigation.model import freq_response

    h = _delayed_rates(1.2)
    for w in (0.3, 1.0, 1.6):
        g = freq_response(h.A, h.B[:, 9], h.C[9], np.array([w]), h.D[9, 9])[0]
        assert abs(g) == pytest.approx(1.0, abs=1e-9)
        assert -np.angle(g) == pytest.approx(w * 1.2, abs=0.02)


def test_linear_analysis_camera_delay_destabilises_and_gyro_lag_damps():
    sc = load_scenario("model-tank-rpd")
    plant = build_plant(sc, 1)
    design = design_control(sc.control, sc, plant)
    model = StabilityModel.from_design(design, plant.vessel)
    assert model.build().stable and model.build(D_rpd=np.zeros((3, 2))).stable
    # lag 122 deg at 1.63 rad/s (observer + 1.5 s camera delay): equivalent delay 1.31 s
    assert not model.build(observer=_delayed_rates(1.31)).stable
    base = model.build(D_rpd=np.zeros((3, 2)))
    z0 = max(base.mode(d).damping_ratio for d in ("roll", "pitch"))
    ev0 = np.linalg.eigvals(base.A)
    for tau, z_min in ((0.0, z0 + 0.15), (0.29, z0 + 0.25)):  # no delay; gyro lag 27 deg
        loop = model.build(observer=_delayed_rates(tau) if tau else None)
        ev = np.linalg.eigvals(loop.A)
        # the roll and pitch pairs are the oscillatory eigenvalues the RPD moved
        moved = [e for e in ev if 0.5 < e.imag < 5.0 and np.min(np.abs(ev0 - e)) > 1e-7 * abs(e)]
        assert len(moved) == 2
        assert all(-e.real / abs(e) > z_min for e in moved), moved


def test_model_tank_observer_rates_lag_past_90_deg_and_gyro_rpd_damps_more():
    from scipy.signal import csd

    res = run_variants(
        "model-tank-rpd", ["observer-RPD:", "gyro-RPD:observer.rate_source=gyro"], ["duration=150"]
    )
    band, lag = {}, {}
    for name, r in res.items():
        ds = r.dataset
        t = ds.time.values
        k = t >= 20.0
        fs = 1.0 / float(t[1] - t[0])
        wn = 2 * np.pi / r.plant.natural_periods["roll"]
        f, P = csd(ds.nu.values[k, 3], ds.nu_hat.values[k, 3], fs=fs, nperseg=int(40 * fs))
        lag[name] = -np.rad2deg(np.angle(P[int(np.argmin(np.abs(2 * np.pi * f - wn)))]))
        band[name] = _band_std(t, np.rad2deg(ds.eta.sel(dof="roll").values), 1.0, 2.5, 20.0)
    print({k: round(v, 1) for k, v in lag.items()}, {k: round(v, 4) for k, v in band.items()})
    assert lag["observer-RPD"] > 90.0 and abs(lag["gyro-RPD"]) < 45.0
    assert band["gyro-RPD"] < 0.75 * band["observer-RPD"]
