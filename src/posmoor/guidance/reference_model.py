"""Third-order reference model (thesis eq. 3.51-3.52; Fossen 2021 sec. 12.1) with saturations.

A first-order prefilter on the setpoint drives a mass-damper-spring whose velocity and
acceleration are limited inside the model, so that eta_d, its rate and acceleration stay
consistent (the limits shape the trajectory instead of clipping it afterwards).
"""

from __future__ import annotations

import numpy as np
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
    STATE = ("state", "a_d")  # mutable state, for checkpoints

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
        self._phi = self._exact_step_matrix()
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

    def _accel(self, st: Array) -> Array:
        de = st[0:3] - st[3:6]
        return self.omega**2 * de - 2.0 * self.zeta * self.omega * st[6:9]

    def reset(self, t0: float, bus: Bus) -> None:
        start = bus[self.position_input][[0, 1, 5]]
        self._chased = "eta_r" in bus
        self.state[:] = 0.0
        self.state[0:3] = start
        self.state[3:6] = start
        self.a_d = np.zeros(3)
        self._write(bus)

    def update(self, t: float, bus: Bus) -> None:
        eta_r = (bus["eta_r"] if self._chased else self.setpoint).copy()
        st = self.state
        # the linear model is shift-invariant: unwrap the heading setpoint next to x_ref
        eta_r[2] = st[2] + float(wrap_angle(eta_r[2] - st[2]))
        new = self._phi @ np.concatenate([st, eta_r])
        a = self._accel(new)
        if (
            np.all(np.abs(new[6:9]) <= self.v_max)
            and np.all(np.abs(a) <= self.a_max)
            and np.all(np.abs(self._accel(st)) <= self.a_max)
        ):
            st[:] = new
            self.a_d = a
        else:
            h = self.sample_time / self.n_sub
            for _ in range(self.n_sub):
                self.a_d = reference_step(
                    st, eta_r, h, self.omega, self.zeta, self.t_f, self.v_max, self.a_max
                )
        # keep the heading states in [-pi, pi) together (a whole turn changes nothing)
        turn = st[5] - float(wrap_angle(st[5]))
        st[[2, 5]] -= turn
        self._write(bus)

    def _write(self, bus: Bus) -> None:
        bus["eta_d"] = self.state[3:6]
        bus["nu_d"] = self.state[6:9]
        bus["a_d"] = self.a_d
