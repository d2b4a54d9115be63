"""Third-order reference model (thesis eq. 3.51-3.52; Fossen 2021 sec. 12.1) with saturations.

A first-order prefilter on the setpoint drives a mass-damper-spring whose velocity and
acceleration are limited inside the model, so that eta_d, its rate and acceleration stay
consistent (the limits shape the trajectory instead of clipping it afterwards).
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.signals import U_ACC3, U_POS3, U_POS6, U_VEL3, Bus, Port, Signal
from posmoor.vessel.kinematics import wrap_angle

Array = NDArray[np.float64]


def _h_signal(units: str, long_name: str) -> Signal:
    """A recorded horizontal 3-vector [x, y, psi] (dimension ``dof_h``)."""
    return Signal((3,), ("dof_h",), units, long_name)


def reference_step(
    state: Array,
    eta_r: Array,
    h: float,
    omega: Array,
    zeta: Array,
    t_f: Array,
    v_max: Array,
    a_max: Array,
) -> Array:
    """One step h of the saturated reference model; returns a_d. [m/s^2, rad/s^2]

    ``x_ref' = (eta_r - x_ref) / t_f`` (3.51c, integrated exactly),
    ``a = sat_a(Gamma (x_ref - eta_d) - Omega v_d)`` (3.51b with Gamma = diag w^2,
    Omega = diag 2 zeta w, 3.52), ``v_d <- sat_v(v_d + h a)``, ``eta_d <- eta_d + h v_d``
    (semi-implicit Euler: symplectic for the spring, so a step h << 1/w adds no numerical
    damping worth mentioning). The heading differences are wrapped so that the model turns
    the short way.

    Parameters
    ----------
    state : (9,) array
        [x_ref (3), eta_d (3), v_d (3)] in NED, updated in place. [m, rad, m/s, rad/s]
    eta_r : (3,) array
        Setpoint [x, y, psi]. [m, m, rad]
    h : float
        Step. [s]
    omega, zeta, t_f, v_max, a_max : (3,) arrays
        Natural frequency [rad/s], damping ratio [-], prefilter time [s], limits
        [m/s, rad/s], [m/s^2, rad/s^2].
    """
    x_ref, eta_d, v_d = state[0:3], state[3:6], state[6:9]
    dr = np.asarray(eta_r, dtype=float) - x_ref
    dr[2] = float(wrap_angle(dr[2]))
    x_ref += dr * -np.expm1(-h / t_f)  # exact for a setpoint held over the step
    de = x_ref - eta_d
    de[2] = float(wrap_angle(de[2]))
    a = np.clip(omega**2 * de - 2.0 * zeta * omega * v_d, -a_max, a_max)
    v_new = np.clip(v_d + h * a, -v_max, v_max)
    a = (v_new - v_d) / h  # the acceleration the limited velocity actually had
    v_d[:] = v_new
    eta_d += h * v_d
    return a


@njit(cache=True)
def _wrap(a):
    """[-pi, pi) like :func:`posmoor.vessel.kinematics.wrap_angle`. [rad]"""
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@njit(cache=True)
def reference_update(eta_r_in, state, a_d, phi, par, n_sub, h, work):
    """One sample of :class:`ReferenceModel`, compiled, in place on ``state`` and ``a_d``.

    The exact step ``phi @ [state, eta_r]`` when it stays inside the limits, else ``n_sub``
    steps of :func:`reference_step` (same arithmetic, its constants precomputed), then the
    heading states folded into [-pi, pi) together.

    Parameters
    ----------
    eta_r_in : (3,) array
        Setpoint [x, y, psi]. [m, m, rad]
    state : (9,) array
        [x_ref, eta_d, v_d]. [m, rad, m/s, rad/s]
    a_d : (3,) array
        Written: desired acceleration. [m/s^2, rad/s^2]
    phi : (9, 12) array
        Exact step matrix of the unlimited model.
    par : (6, 3) array
        Rows omega^2 [1/s^2], 2 zeta omega [1/s], v_max, a_max, -expm1(-h / t_f) [-] of the
        sub-step, (unused). Per axis.
    n_sub : int
    h : float
        Sub-step. [s]
    work : (12,) array
        Scratch.
    """
    w2, c2, v_max, a_max, kf = par[0], par[1], par[2], par[3], par[4]
    for i in range(9):
        work[i] = state[i]
    work[9] = eta_r_in[0]
    work[10] = eta_r_in[1]
    # the linear model is shift-invariant: unwrap the heading setpoint next to x_ref
    work[11] = state[2] + _wrap(eta_r_in[2] - state[2])
    new = np.dot(phi, work)
    ok = True
    for i in range(3):
        a_new = w2[i] * (new[i] - new[3 + i]) - c2[i] * new[6 + i]
        a_old = w2[i] * (state[i] - state[3 + i]) - c2[i] * state[6 + i]
        if not (abs(new[6 + i]) <= v_max[i] and abs(a_new) <= a_max[i] and abs(a_old) <= a_max[i]):
            ok = False
    if ok:
        for i in range(3):
            a_d[i] = w2[i] * (new[i] - new[3 + i]) - c2[i] * new[6 + i]
        for i in range(9):
            state[i] = new[i]
    else:  # reference_step, n_sub times
        for _ in range(n_sub):
            for i in range(3):
                dr = work[9 + i] - state[i]
                if i == 2:
                    dr = _wrap(dr)
                state[i] = state[i] + dr * kf[i]
            for i in range(3):
                de = state[i] - state[3 + i]
                if i == 2:
                    de = _wrap(de)
                a = min(max(w2[i] * de - c2[i] * state[6 + i], -a_max[i]), a_max[i])
                v_new = min(max(state[6 + i] + h * a, -v_max[i]), v_max[i])
                a_d[i] = (v_new - state[6 + i]) / h
                state[6 + i] = v_new
                state[3 + i] = state[3 + i] + h * state[6 + i]
    # keep the heading states in [-pi, pi) together (a whole turn changes nothing)
    turn = state[5] - _wrap(state[5])
    state[2] = state[2] - turn
    state[5] = state[5] - turn


class ReferenceModel:
    """Discrete block writing ``eta_d``, ``nu_d``, ``a_d`` (3,).

    ``eta_d = [x_d, y_d, psi_d]`` (NED), ``nu_d = eta_d_dot`` (earth-fixed velocity, the v_d
    of eq. 3.51) and ``a_d`` its derivative. The setpoint is ``eta_r`` (3,) when a
    setpoint-chasing block produces it, else the operator's. The model starts at rest at the
    rig's position read from ``position_input`` (``eta_hat``; ``eta`` when the scenario says
    ``control.feedback: true-state``).

    Away from the limits a sample is one exact step of the linear model (its matrix
    exponential); when the exact step would end beyond a speed or acceleration limit the
    sample is redone with :func:`reference_step` sub-steps, where the limits act.

    Parameters
    ----------
    setpoint : (3,) array
        Operator's [x, y, psi]. [m, m, rad]
    periods, zetas, filter_times : (3,) arrays
        Per axis: 2 pi / omega_i [s], zeta_i [-], t_i [s].
    v_max, a_max : (3,) arrays
        Limits [m/s, m/s, rad/s] and [m/s^2, m/s^2, rad/s^2].
    sample_time : float
        [s]
    position_input : str
        The signal the start position is read from: ``"eta_hat"`` or ``"eta"``.
    """

    name = "reference_model"
    #: numpy-array attributes holding the block's state between samples: [x_ref, eta_d,
    #: v_d] (9,) [m, rad, m/s, rad/s] and a_d (3,) [m/s^2, rad/s^2]
    STATE = ("state", "a_d")

    def __init__(
        self,
        setpoint: Array,
        periods: Array,
        zetas: Array,
        filter_times: Array,
        v_max: Array,
        a_max: Array,
        sample_time: float,
        position_input: str = "eta_hat",
    ):
        self.setpoint = np.asarray(setpoint, dtype=float)
        self.position_input = position_input
        self.omega = 2.0 * np.pi / np.asarray(periods, dtype=float)
        self.zeta = np.asarray(zetas, dtype=float)
        self.t_f = np.asarray(filter_times, dtype=float)
        self.v_max = np.asarray(v_max, dtype=float)
        self.a_max = np.asarray(a_max, dtype=float)
        self.sample_time = float(sample_time)
        # sub-steps keep h below 1/300 of the fastest time scale: the semi-implicit Euler
        # step then lags the exact response by about h/2, well under 0.5 % of a step
        fastest = min(float(np.min(1.0 / self.omega)), float(np.min(self.t_f)))
        self.n_sub = max(1, int(np.ceil(self.sample_time / (fastest / 300.0))))
        self.state = np.zeros(9)
        self.a_d = np.zeros(3)
        self._phi = np.ascontiguousarray(self._exact_step_matrix())
        # constants of the compiled step (reference_update), in NumPy's arithmetic
        self._h = self.sample_time / self.n_sub
        self._par = np.zeros((6, 3))
        self._par[0] = self.omega**2
        self._par[1] = 2.0 * self.zeta * self.omega
        self._par[2] = self.v_max
        self._par[3] = self.a_max
        self._par[4] = -np.expm1(-self._h / self.t_f)
        self._work = np.zeros(12)
        self.inputs = {
            position_input: Port((6,), U_POS6),
            # the setpoint of a setpoint-chasing block, when there is one
            "eta_r": Port((3,), U_POS3, optional=True),
        }
        self.outputs = {
            "eta_d": _h_signal(U_POS3, "desired NED position and heading"),
            "nu_d": _h_signal(U_VEL3, "desired earth-fixed velocity (eta_d rate)"),
            "a_d": Signal((3,), ("dof_h",), U_ACC3, "desired acceleration", record=False),
        }

    def _exact_step_matrix(self) -> Array:
        """(9, 12) map [state, eta_r] -> state one sample later, for the unlimited model."""
        import scipy.linalg

        w, z, tf = self.omega, self.zeta, self.t_f
        A = np.zeros((12, 12))
        A[0:3, 0:3] = -np.diag(1.0 / tf)
        A[0:3, 9:12] = np.diag(1.0 / tf)
        A[3:6, 6:9] = np.eye(3)
        A[6:9, 0:3] = np.diag(w**2)
        A[6:9, 3:6] = -np.diag(w**2)
        A[6:9, 6:9] = -np.diag(2.0 * z * w)
        return scipy.linalg.expm(A * self.sample_time)[:9]

    def reset(self, t0: float, bus: Bus) -> None:
        start = bus[self.position_input][[0, 1, 5]]
        self._chased = "eta_r" in bus
        self.state[:] = 0.0
        self.state[0:3] = start
        self.state[3:6] = start
        self.a_d[:] = 0.0
        # the bus arrays read and written every sample (they never move during a run)
        self._eta_r = bus["eta_r"] if self._chased else self.setpoint
        self._dst = (bus["eta_d"], bus["nu_d"], bus["a_d"])
        self._write(bus)

    def update(self, t: float, bus: Bus) -> None:
        reference_update(
            self._eta_r, self.state, self.a_d, self._phi, self._par, self.n_sub, self._h, self._work
        )
        eta_d, nu_d, a_d = self._dst
        eta_d[:] = self.state[3:6]
        nu_d[:] = self.state[6:9]
        a_d[:] = self.a_d

    def _write(self, bus: Bus) -> None:
        bus["eta_d"] = self.state[3:6]
        bus["nu_d"] = self.state[6:9]
        bus["a_d"] = self.a_d


def reference_model_from_config(
    ref, setpoint: NDArray, sample_time: float, position_input: str
) -> ReferenceModel:
    """The reference model a scenario's ``control.reference`` section describes.

    Parameters
    ----------
    ref : posmoor.control.config.ReferenceConfig
        Per-axis (surge, sway, yaw) period [s], damping ratio [-] and filter time [s], speed
        and acceleration limits ([m/s], [m/s^2]; yaw in [deg/s], [deg/s^2]).
    setpoint : ndarray, shape (3,)
        Initial setpoint (north [m], east [m], heading [rad]).
    sample_time : float
        Update interval. [s]
    position_input : str
        Name of the position signal the model starts from.
    """
    axes = (ref.surge, ref.sway, ref.yaw)
    return ReferenceModel(
        setpoint,
        [a.period for a in axes],
        [a.damping_ratio for a in axes],
        [a.filter_time for a in axes],
        [ref.max_speed, ref.max_speed, np.deg2rad(ref.max_yaw_rate_deg)],
        [ref.max_acceleration, ref.max_acceleration, np.deg2rad(ref.max_yaw_acceleration_deg)],
        sample_time,
        position_input=position_input,
    )
