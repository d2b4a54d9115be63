"""Fuel burnt by the diesel-electric power plant for a thruster (and hotel) load.

Specific fuel oil consumption (SFOC) of the generator sets against their load share.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.thrusters.azimuth.data import ThrusterData, propeller_power

Array = NDArray[np.float64]

# Part-load SFOC of a typical medium-speed four-stroke diesel generator set on marine diesel
# oil, referred to electrical output: illustrative values with the usual shape (best near
# 80-85 % load, rising steeply below 25 %), not a particular engine's test-bed curve. Replace
# with the maker's figures (ISO 3046 conditions) for a real rig. [load fraction, g/kWh]
SFOC_LOAD = np.array([0.10, 0.25, 0.50, 0.75, 0.85, 1.00])
SFOC_G_PER_KWH = np.array([330.0, 235.0, 207.0, 197.0, 195.0, 198.0])
# Fuel flow of a running, unloaded set as a share of its full-load flow (idling losses); the
# flow is interpolated linearly from here to the 10 % point, where SFOC is still finite.
IDLE_FLOW_FRACTION = 0.08


class FuelRate(NamedTuple):
    """Fuel consumption of the running generator sets.

    Attributes
    ----------
    kg_per_s : ndarray
        Total fuel mass flow. [kg/s]
    tonnes_per_day : ndarray
        The same in t/day (86 400 s, 1000 kg). [t/day]
    load : ndarray
        Load share of each set, P_total / (n rating); above 1 means overload, where SFOC is
        held at its 100 % value. [-]
    sfoc : ndarray
        SFOC at that load (infinite at zero load). [g/kWh]
    """

    kg_per_s: Array
    tonnes_per_day: Array
    load: Array
    sfoc: Array


def _flow_per_rating(load: Array) -> Array:
    """Fuel flow of one set per kW of its rating, SFOC(load) * load. [g/h per kW]"""
    full_flow = SFOC_G_PER_KWH[-1]
    low = SFOC_LOAD[0]
    idle = IDLE_FLOW_FRACTION * full_flow
    flow_low = SFOC_G_PER_KWH[0] * low
    x = np.minimum(load, 1.0)
    part = np.where(
        x < low, idle + (flow_low - idle) * x / low, np.interp(x, SFOC_LOAD, SFOC_G_PER_KWH) * x
    )
    # an overloaded set (load > 1) burns at the 100 % SFOC for the power it delivers
    return np.asarray(np.where(load > 1.0, full_flow * load, part), dtype=np.float64)


def sfoc(load: ArrayLike) -> Array:
    """SFOC at a generator load share, interpolated in the part-load table. [g/kWh]

    Below 10 % load the fuel flow (not the SFOC) is interpolated to the idle flow, so SFOC
    grows without bound as the load goes to zero; above 100 % it stays at the 100 % value.

    Parameters
    ----------
    load : array_like
        Load share of one set, >= 0. [-]
    """
    x = np.asarray(load, dtype=np.float64)
    flow = _flow_per_rating(x)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(x > 0.0, flow / np.where(x > 0.0, x, 1.0), np.inf)


def fuel_rate(
    p_total: ArrayLike, n_generators: int, rating: float, efficiency: float = 1.0
) -> FuelRate:
    """Fuel burnt by ``n_generators`` equal sets sharing ``p_total`` symmetrically.

    Fuel mass flow = n * SFOC(load) * rating * load with load = P_el / (n rating) and
    P_el = p_total / efficiency (SFOC here is per kWh of electrical output).

    Parameters
    ----------
    p_total : array_like
        Power demand: thruster shaft power plus hotel load; a time series is fine. [W]
    n_generators : int
        Sets online, >= 1.
    rating : float
        Electrical rating of one set. [W]
    efficiency : float
        Efficiency from the switchboard to where ``p_total`` is measured (motor, converter;
        e.g. 0.93 for shaft power). [-]

    Returns
    -------
    FuelRate
    """
    if int(n_generators) < 1:
        raise ValueError(f"n_generators = {n_generators!r}: must be >= 1")
    if not rating > 0.0:
        raise ValueError(f"rating = {rating!r}: must be > 0 W")
    if not 0.0 < efficiency <= 1.0:
        raise ValueError(f"efficiency = {efficiency!r}: must be in (0, 1]")
    p = np.asarray(p_total, dtype=np.float64)
    if np.any(p < 0.0) or not np.all(np.isfinite(p)):
        raise ValueError(f"p_total = {p_total!r}: must be finite and >= 0 W")
    n = int(n_generators)
    load = p / efficiency / (n * rating)
    # g/h = (g/h per kW of rating) * kW of rating, per set
    kg_s = n * _flow_per_rating(load) * (rating / 1e3) / 1e3 / 3600.0
    return FuelRate(kg_per_s=kg_s, tonnes_per_day=kg_s * 86400.0 / 1e3, load=load, sfoc=sfoc(load))


def equal_share_power(tau: ArrayLike, unit: ThrusterData, n_thrusters: int) -> Array:
    """Shaft power of a horizontal load shared equally by ``n_thrusters`` identical units.

    Each unit gives |[X, Y]| / n along the load and takes the bollard |T|^(3/2) power of
    :func:`~posmoor.thrusters.azimuth.propeller_power` (thesis eq. 2.28e-2.29): a lower bound
    of what an allocator needs (no yaw moment, no thrust lost to interaction), used by the
    reliability study as a power proxy of a demand record.

    Parameters
    ----------
    tau : array_like, shape (n, >= 2)
        Load records, surge X and sway Y first. [N]
    unit : ThrusterData
        One thruster (e.g. the 4 MW unit of ``cyberrig1_thrusters()``).
    n_thrusters : int
        Units sharing the load (>= 1).

    Returns
    -------
    ndarray, shape (n,)
        Total shaft power. [W]
    """
    if int(n_thrusters) < 1:
        raise ValueError(f"n_thrusters = {n_thrusters!r}: must be >= 1")
    t = np.asarray(tau, dtype=np.float64)
    share = np.hypot(t[:, 0], t[:, 1]) / int(n_thrusters)
    return int(n_thrusters) * propeller_power(share, unit)


class PowerLimit:
    """Power-management limit on a horizontal thrust demand [X, Y, N] (opt-in, issue 13).

    A diesel-electric rig's power management system (PMS) keeps the thrusters' consumption
    below the power it has made available by scaling the thrust demand down (thrust or power
    limitation; Radan 2008, integrated control of marine electrical power systems, NTNU;
    Sørensen 2011, a survey of DP control systems, Annu. Rev. Control 35). Here the
    steady shaft power of a demand is estimated from its minimum-norm distribution over the
    thrusters as free force vectors (the extended-thrust pseudo-inverse, each unit's
    ``f_i = (f_x, f_y)`` from ``tau = A f``), each at the bollard ``|T|^(3/2)`` law of
    :func:`~posmoor.thrusters.azimuth.propeller_power` (thesis eq. 2.28e-2.29):
    ``P(tau) = sum_i c_i |f_i(tau)|^(3/2)``. Because ``f`` is linear in ``tau``, P is
    homogeneous of degree 3/2, so ``s = min(1, (P_max / P(tau))^(2/3))`` gives
    ``P(s tau) = min(P(tau), P_max)`` exactly: the demand keeps its direction and loses only
    what exceeds the limit. Written here because no library models a rig's PMS limit; the
    pseudo-inverse is NumPy's.

    The estimate is the steady power of the best spread of the load (no thrust lost to
    azimuth angles on their way, to interaction or to a shaft accelerating); the delivered
    power of an allocator and the thruster dynamics can sit above it, so a limit is set with
    a margin under the figure it must respect (the fuel study uses 0.40 for a 0.50 target).

    Parameters
    ----------
    thrusters : sequence of ThrusterData
        The rig's units (positions about CO in body axes [m], propeller data).
    share : float
        Limit as a share of the installed power (sum of ``max_power``), in (0, 1]. [-]
    """

    def __init__(self, thrusters: Sequence[ThrusterData], share: float):
        units = list(thrusters)
        if not units:
            raise ValueError("power limit: the rig has no thrusters (allowed: >= 1 unit)")
        if not 0.0 < float(share) <= 1.0:
            raise ValueError(f"power_limit = {share!r}: must be in (0, 1] of installed power")
        n = len(units)
        a = np.zeros((3, 2 * n))
        for i, u in enumerate(units):
            x, y = float(u.position[0]), float(u.position[1])
            a[0, 2 * i], a[1, 2 * i + 1] = 1.0, 1.0
            a[2, 2 * i], a[2, 2 * i + 1] = -y, x  # N = x f_y - y f_x about CO
        self._pinv = np.linalg.pinv(a)  # (2n, 3): tau -> minimum-norm unit forces
        self._c = np.array([float(propeller_power(1.0, u)) for u in units])  # [W / N^1.5]
        self.installed = float(sum(u.max_power for u in units))  # [W]
        self.share = float(share)
        self.limit = self.share * self.installed  # [W]

    def power(self, tau: ArrayLike) -> float:
        """Steady shaft power of the demand ``tau`` = [X, Y, N] (class docstring). [W]"""
        f = (self._pinv @ np.asarray(tau, dtype=np.float64)).reshape(-1, 2)
        return float(self._c @ np.hypot(f[:, 0], f[:, 1]) ** 1.5)

    def scale(self, tau: ArrayLike) -> Array:
        """``tau`` scaled down so that :meth:`power` is at most the limit. [N, N, N m]"""
        t = np.asarray(tau, dtype=np.float64)
        p = self.power(t)
        if p <= self.limit:
            return t.copy()
        return np.asarray(t * (self.limit / p) ** (2.0 / 3.0), dtype=np.float64)
