"""The radar's slow drift in the line-break residual (issue 13, windward breaks): the window
estimate of :class:`RadarWaveDrift` against the mean of Newman's slow-drift load of the same
sea by the plant's reference formula (:func:`posmoor.hydro.loads.slow_drift_load`), in NED
axes at a heading; opt-in and refused without its sensors, with the field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from posmoor.environment.waves import WaveComponents
from posmoor.errors import ScenarioError
from posmoor.hydro.loads import slow_drift_load
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.engine import Simulation
from posmoor.simulation.plant import build_plant
from posmoor.supervision.line_residual import RadarWaveDrift
from posmoor.vessel.kinematics import rzyx_entries

WINDOW = 40  # [samples] at 1 s


@pytest.fixture(scope="module")
def hydro():
    return build_plant(load_scenario("fault-line-break", []), 10).hydro


def _sea(beta: float, bins=(5.0, 8.0), amp=(2.0, 1.5)) -> WaveComponents:
    """Components on the window's frequency bins (5 and 8 cycles in 40 s: 0.79 and
    1.26 rad/s, apart by more than the Hann window's three bins), one going-to direction."""
    omega = 2.0 * math.pi * np.asarray(bins) / WINDOW
    n = omega.size
    return WaveComponents(
        omega=omega,
        amplitude=np.asarray(amp, dtype=float),
        phase=np.array([0.3, 2.1])[:n],
        direction=np.full(n, beta),
        wavenumber=omega**2 / 9.81,
        d_omega=np.full(n, 0.05),
    )


def _newman_mean_ned(hydro, sea, psi):
    """Mean of Newman's slow drift by the plant's reference formula, over many difference
    periods, rotated to NED. [N, N, N m]"""
    body = slow_drift_load(np.arange(0.0, 40.0 * WINDOW, 0.25), sea, hydro, psi).mean(axis=0)
    r = rzyx_entries(0.0, 0.0, psi)
    return np.array([r[0] * body[0] + r[1] * body[1], r[3] * body[0] + r[4] * body[1], body[5]])


@pytest.mark.parametrize("psi_deg, beta_deg", [(0.0, 180.0), (25.0, 200.0)])
def test_window_estimate_is_the_mean_newman_slow_drift_in_ned(hydro, psi_deg, beta_deg):
    """A component on bin k leaves 2/3 of its energy there and 1/6 in each neighbour (the
    periodic Hann window), so the estimate must be Newman's mean drift of the same sea with
    each component's energy shared so: a^2 (2/3 D(omega) + 1/6 D(omega -+ d_omega))."""
    psi, beta = math.radians(psi_deg), math.radians(beta_deg)
    sea = _sea(beta)
    t = np.arange(float(WINDOW))
    # three radar points 80-95 m ahead: same amplitudes, their own phases
    pts = [(80.0, 0.0), (95.0, 0.0), (87.5, 13.0)]
    z = np.array(
        [
            np.cos(np.outer(t, sea.omega) + sea.phase
                   - sea.wavenumber * (x * math.cos(beta) + y * math.sin(beta))) @ sea.amplitude
            for x, y in pts
        ]
    ).T  # fmt: skip
    est = RadarWaveDrift(hydro, WINDOW, 1.0).load(z, beta, psi)
    ref = np.zeros(3)
    for b, a in ((5.0, 2.0), (8.0, 1.5)):
        for db, share in ((-1.0, 1 / 6), (0.0, 2 / 3), (1.0, 1 / 6)):
            one = _sea(beta, bins=(b + db,), amp=(a * math.sqrt(share),))
            ref += _newman_mean_ned(hydro, one, psi)
    assert abs(ref[0]) > 1e5  # a real load: hundreds of kN
    np.testing.assert_allclose(est, ref, rtol=1e-6, atol=1e-6 * np.abs(ref).max())
    # ... which is the sea's own mean drift to within the smoothing of D over 0.16 rad/s
    # (up to a quarter of the largest component here)
    own = _newman_mean_ned(hydro, sea, psi)
    np.testing.assert_allclose(est, own, atol=0.3 * np.abs(own).max())


def test_missing_radar_samples_leave_the_point_out(hydro):
    beta = math.pi
    z = np.tile(np.cos(2 * math.pi * 5 * np.arange(WINDOW) / WINDOW)[:, None], (1, 3))
    drift = RadarWaveDrift(hydro, WINDOW, 1.0)
    full = drift.load(z, beta, 0.0)
    z[7, 1] = np.nan
    np.testing.assert_allclose(drift.load(z, beta, 0.0), full, rtol=1e-12)
    z[:, :] = np.nan
    assert np.all(np.isnan(drift.load(z, beta, 0.0)))


def test_radar_drift_refused_without_its_sensors_with_the_field():
    """fault-line-break has the radar, its sea state and wave_drift: radar; taking one away
    is refused with the field."""
    bad = [
        (["sensors.wave_radar.enabled=false", "detection.sea_state_radar=null"],
         r"wave_drift = 'radar' needs the wave radar"),
        (["detection.sea_state_radar=null"], r"detection.sea_state_radar"),
        (["sensors.wave_radar.sample_time=2.0"], r"sensors.wave_radar.sample_time"),
        (["detection.line_break_residual.wave_drift_window=10.5"], r"wave_drift_window"),
    ]  # fmt: skip
    for ov, match in bad:
        with pytest.raises(ScenarioError, match=match):
            Simulation(load_scenario("fault-line-break", ["duration=10", *ov]))
    # without wave_drift the radar is not needed
    sc = load_scenario(
        "fault-line-break",
        ["duration=10", "sensors.wave_radar.enabled=false", "detection.sea_state_radar=null",
         "detection.line_break_residual.wave_drift=null"],
    )  # fmt: skip
    assert "line_break_residual" in [b.name for b in Simulation(sc).blocks]
