"""The thesis's model-test problem (section 4.4, ch. 5): roll / pitch rate estimates at 1:100.

Set-up: the 1:100 scaled default rig on the linear slot, Table B.2 sea (Hs 0.06 m, Tp 1.25 s),
waves going to 225 deg (quartering, so that roll is excited as well as pitch), a 50 Hz camera
giving 6-DOF position only. The phase of nu_hat behind nu is measured from the cross-spectrum
at the roll / pitch natural frequencies and compared with the linear analysis
(:func:`posmoor.navigation.model.rate_response`).
"""

import numpy as np
import pytest
from scipy.signal import csd

from posmoor.navigation import ControlPlantModel, ObserverConfig, build_blocks
from posmoor.navigation.blocks import gyro_cutoff, resolve_passive_gains
from posmoor.navigation.model import rate_response
from posmoor.sensors import SensorsConfig
from posmoor.simulation.engine import Simulation
from tests.navigation.helpers import model_tank

# Full-scale tuning (omega_o = 0.8 rad/s, T_b = 1000 s, omega_c = 1.1 omega_o as in the MSS
# example) compiled into the model-scale loop without Froude-scaling it: how the thesis ran
# its model test (gains locked at compilation, section 4.4.4).
THESIS_GAINS = dict(
    omega_o=[0.8] * 6,
    omega_c=[0.88] * 6,
    bias_time_constant=[1000.0] * 6,
    omega_4=[0.2] * 6,
    omega_b=[0.08] * 6,
)
CAMERA = {"noise_std": [5e-4] * 3 + [1e-3] * 3}
GYRO = {"enabled": True, "noise_std": [1e-3] * 3}


@pytest.fixture(scope="module")
def tank():
    sc = model_tank(duration=180.0)
    d = sc.model_dump()
    d["waves"]["direction_deg"] = 225.0
    sc = type(sc).model_validate(d)
    return sc, Simulation(sc).plant


def _lags(sc, plant, sensors, observer):
    ds = Simulation(sc, blocks=build_blocks(sensors, observer, sc, plant)).run().dataset
    fs = 1.0 / float(ds.time[1] - ds.time[0])
    n0 = int(20 * fs)
    out = {}
    for i, d in ((3, "roll"), (4, "pitch")):
        wn = 2 * np.pi / plant.natural_periods[d]
        f, P = csd(ds.nu.values[n0:, i], ds.nu_hat.values[n0:, i], fs=fs, nperseg=int(40 * fs))
        k = int(np.argmin(np.abs(2 * np.pi * f - wn)))
        out[d] = -np.rad2deg(np.angle(P[k]))  # positive: nu_hat lags nu
    return out


def test_phase_lag_of_roll_and_pitch_rates(tank):
    sc, plant = tank
    model = ControlPlantModel.from_plant(plant)
    cases = {
        "thesis-like (full-scale gains, camera only)": (
            SensorsConfig(position=CAMERA),
            ObserverConfig(**THESIS_GAINS),
        ),
        "Froude-scaled gains, camera only": (SensorsConfig(position=CAMERA), ObserverConfig()),
        "gyro-aided p, q": (
            SensorsConfig(position=CAMERA, gyro=GYRO),
            ObserverConfig(rate_source="gyro"),
        ),
    }
    lags = {}
    for label, (s, o) in cases.items():
        lags[label] = _lags(sc, plant, s, o)
        lin = ""
        if o.rate_source == "observer":
            g = resolve_passive_gains(o, sc, model, check=False)
            lin = ", linear analysis " + ", ".join(
                f"{d} {-np.rad2deg(np.angle(rate_response(g, model, i, np.array([2 * np.pi / plant.natural_periods[d]]))[0])):.1f}"  # noqa: E501
                for i, d in ((3, "roll"), (4, "pitch"))
            )
        print(
            f"{label}: lag of nu_hat behind nu at resonance: roll {lags[label]['roll']:.1f} "
            f"deg, pitch {lags[label]['pitch']:.1f} deg{lin}"
        )
    wc = gyro_cutoff(ObserverConfig(), plant)
    print(
        f"gyro low-pass cut-off {wc:.3f} rad/s: expected lag atan(1/2) = 26.6 deg + half a sample"
    )
    gy = lags["gyro-aided p, q"]
    assert abs(gy["roll"]) < 45 and abs(gy["pitch"]) < 45
    # posmoor's finding: with an exact model and no loop delay the passive observer does NOT
    # lag by 90 deg at roll / pitch resonance, in either tuning (the model-based velocity
    # estimate follows the resonance); see the report and test_delay_needed_for_90_deg.
    for label in list(cases)[:2]:
        assert abs(lags[label]["roll"]) < 90 and abs(lags[label]["pitch"]) < 90


def test_delay_needed_for_90_deg(tank):
    """How much loop delay turns the thesis-like rate estimate 90 deg late (camera latency)."""
    sc, plant = tank
    model = ControlPlantModel.from_plant(plant)
    g = resolve_passive_gains(ObserverConfig(**THESIS_GAINS), sc, model, check=False)
    delays, lags = [], []
    for delay in (0.5, 1.5):
        n = int(round(delay / sc.dt))
        cam = dict(CAMERA, latency_samples=n)
        lag = _lags(sc, plant, SensorsConfig(position=cam), ObserverConfig(**THESIS_GAINS))
        delays.append(n * sc.dt)
        lags.append(lag)
        print(
            f"thesis-like, camera latency {n * sc.dt:.2f} s: lag roll {lag['roll']:.1f} deg, "
            f"pitch {lag['pitch']:.1f} deg"
        )
    for i, d in ((3, "roll"), (4, "pitch")):
        wn = 2 * np.pi / plant.natural_periods[d]
        slope = (lags[1][d] - lags[0][d]) / (delays[1] - delays[0])  # [deg/s]
        tau90 = delays[0] + (90 - lags[0][d]) / slope
        lin = -np.rad2deg(np.angle(rate_response(g, model, i, np.array([wn]))[0]))
        print(
            f"{d}: lag grows {slope:.1f} deg per s of delay (omega_n = {np.rad2deg(wn):.1f} "
            f"deg/s); 90 deg at a delay of {tau90:.2f} s model scale ({10 * tau90:.1f} s full "
            f"scale); linear decoupled analysis without delay {lin:.1f} deg"
        )
        assert abs(slope / np.rad2deg(wn) - 1) < 0.15  # a delay acts almost as a pure lag
        assert 0.5 < tau90 < 1.5
    # the thesis-like set-up with a 1.5 s loop delay: beyond 90 deg, as in the model test
    assert lags[1]["roll"] > 90 and lags[1]["pitch"] > 90
