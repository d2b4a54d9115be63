"""Wave radar: the undisturbed incident wave elevation at points around the rig (issue 13),
from the run's own wave components (thesis eq. 2.9), with noise and dropouts.

A marine X-band or microwave wave radar measures the sea surface some tens of metres from the
hull, where the rig's own radiated and diffracted waves are small; the model therefore gives
the incident elevation ``zeta(t, x, y) = sum_k a_k cos(omega_k t - kappa_k (x cos beta_k +
y sin beta_k) + eps_k)`` at NED points, exactly as the plant's kernel evaluates it (its
``wave_elevation_at``), plus white noise. The components are the plant's arrays themselves,
read at every sample, so a ``weather`` history that rewrites their amplitudes in place is
followed.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from posmoor.seeding import rng_for
from posmoor.sensors.base import FaultState
from posmoor.sensors.config import WaveRadarConfig
from posmoor.signals import U_POS6, Bus, Port, Signal

Array = NDArray[np.float64]


def check_points(cfg: WaveRadarConfig, field: str = "sensors.wave_radar") -> Array:
    """The radar points as an (n, 2) array, or a ValueError naming the first one inside the
    hull's plan-view rectangle (body frame only: an earth-fixed point is met by the moving
    rig only in an excursion, which the model cannot refuse beforehand). [m]"""
    p = np.asarray(cfg.points, dtype=float)
    if cfg.frame == "body":
        half = 0.5 * np.asarray(cfg.hull_footprint, dtype=float)
        for i, (x, y) in enumerate(p):
            if abs(x) < half[0] and abs(y) < half[1]:
                raise ValueError(
                    f"{field}.points[{i}] = [{x:g}, {y:g}] m lies inside the hull "
                    f"(|x| < {half[0]:g} m and |y| < {half[1]:g} m, hull_footprint "
                    f"{cfg.hull_footprint}); allowed: points outside the hull, where the radar "
                    "sees the incident sea"
                )
    return p


def incident_elevation(
    t: float,
    x: Array,
    y: Array,
    omega: Array,
    amp: Array,
    phase: Array,
    cosb: Array,
    sinb: Array,
    kappa: Array,
) -> Array:
    """Incident wave elevation (positive up) at NED points, thesis eq. 2.9 (errata 4). [m]

    Parameters
    ----------
    t : float
        [s]
    x, y : (n,) arrays
        NED points. [m]
    omega, amp, phase, cosb, sinb, kappa : (N,) arrays
        The components: frequency [rad/s], amplitude [m], phase [rad], cos and sin of the
        going-to direction [-], wavenumber [rad/m].
    """
    arg = omega[None, :] * t - kappa[None, :] * (
        np.asarray(x)[:, None] * cosb[None, :] + np.asarray(y)[:, None] * sinb[None, :]
    )
    return np.cos(arg + phase[None, :]) @ amp


class WaveRadar:
    """Discrete block writing ``y_wave_radar`` (n_points,) [m], the measured elevation.

    Reads the true ``eta`` (for rig-fixed points: ``x_n = x + cos(psi) x_b - sin(psi) y_b``,
    ``y_n = y + sin(psi) x_b + cos(psi) y_b``). Each sample adds white noise ``noise_std``;
    each point's sample is missing (NaN) with ``dropout_probability``; fault windows
    (dropout, freeze) act on all points.

    Parameters
    ----------
    cfg : WaveRadarConfig
    sample_time : float
        [s]
    seed : int
        Scenario seed; the stream is ``sensors.wave_radar``.
    components : tuple of (N,) arrays
        ``(omega, amp, phase, cosb, sinb, kappa)`` of the plant (held by reference).
    """

    name = "wave_radar"
    STATE = ("_rng", "_faults")  # mutable state, for checkpoints

    def __init__(
        self,
        cfg: WaveRadarConfig,
        sample_time: float,
        seed: int,
        components: tuple,
    ):
        self.cfg = cfg
        self.points = check_points(cfg)
        self.n = self.points.shape[0]
        self.sample_time = float(sample_time)
        self.seed = int(seed)
        self.components = components
        self.inputs = {"eta": Port((6,), U_POS6)}
        self.outputs = {
            "y_wave_radar": Signal(
                (self.n,),
                ("radar_point",),
                "m",
                "wave radar: measured incident wave elevation at each point (positive up)",
            )
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self._rng = rng_for(self.seed, "sensors.wave_radar")
        self._faults = FaultState(self.cfg.faults, self.n)
        bus["y_wave_radar"] = np.full(self.n, np.nan)

    def positions(self, eta: Array) -> tuple[Array, Array]:
        """NED positions of the points at the rig's position ``eta``. [m]"""
        px, py = self.points[:, 0], self.points[:, 1]
        if self.cfg.frame == "earth":
            return px, py
        c, s = math.cos(eta[5]), math.sin(eta[5])
        return eta[0] + c * px - s * py, eta[1] + s * px + c * py

    def update(self, t: float, bus: Bus) -> None:
        x, y = self.positions(bus["eta"])
        z = incident_elevation(t, x, y, *self.components)
        cfg = self.cfg
        noise = self._rng.standard_normal(self.n)
        drop = self._rng.random(self.n)
        z = z + cfg.noise_std * noise
        z[drop < cfg.dropout_probability] = np.nan
        bus["y_wave_radar"] = self._faults.apply(t, z, bus, self.name)


def wave_radar_block(cfg: WaveRadarConfig, scenario: Any, plant: Any) -> WaveRadar:
    """The :class:`WaveRadar` of a scenario (``sensors.wave_radar``), or a ValueError naming
    the field: a sample time that is not a multiple of dt, a point inside the hull, a run
    without waves (nothing to measure)."""
    from posmoor.sensors.config import resolve_sample_time

    h = resolve_sample_time(cfg.sample_time, scenario.dt, "sensors.wave_radar.sample_time")
    if np.size(plant.omega) == 0:
        raise ValueError(
            "sensors.wave_radar.enabled = true in a run without waves (waves.spectrum none, "
            "hs 0 or no hydrodynamic database): the radar has no sea to measure; allowed: "
            "enabled false"
        )
    comps = (plant.omega, plant.amp, plant.phase, plant.cosb, plant.sinb, plant.kappa)
    return WaveRadar(cfg, h, scenario.seed, comps)
