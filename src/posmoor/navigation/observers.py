"""Observer blocks: nonlinear passive observer (thesis eq. 3.1), EKF, gyro-aided rates.

Both observers run at the position sensor's rate on the control plant model of
:mod:`posmoor.navigation.model`, read ``y_position`` (NaN: no fix) and the held thrust
``tau_thrusters`` (one sample late; zero without thrusters), and write ``eta_hat``, ``nu_hat``
(unless :class:`GyroRates` produces it), ``nu_hat_model``, ``bias_hat``, ``eta_wf_hat`` (6,).
``bias_hat`` is ``b`` of eq. 2.33, earth-fixed (rotated by yaw): the body-frame load it stands
for is ``J_psi(psi)^T b_hat``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from posmoor.navigation.model import (
    N_STATE,
    S_B,
    S_ETA,
    S_NU,
    S_XI,
    ControlPlantModel,
    PassiveGains,
    innovation,
    npo_angle_columns,
    npo_arrays,
    npo_predict,
    npo_step,
    wrap_angle,
)
from posmoor.signals import U_LOAD6, U_POS6, U_VEL6, Bus, Port, Signal
from posmoor.vessel.kinematics import J6, Jpsi

Array = NDArray[np.float64]
_U6 = U_POS6
_UV = U_VEL6
_UF = U_LOAD6
_UGYRO = "rad/s (p, q, r; u, v, w are NaN)"


def _inputs() -> dict:
    return {
        "y_position": Port((6,), U_POS6),
        # the thrust held since the last thruster update; zero in a run without thrusters
        "tau_thrusters": Port((6,), U_LOAD6, delayed=True, optional=True, default=0.0),
    }


def _outputs(gyro_aided: bool = False) -> dict:
    out = {
        "eta_hat": Signal((6,), ("dof",), _U6, "observer: low-frequency position estimate"),
        "nu_hat": Signal(
            (6,),
            ("dof",),
            _UV,
            "observer: low-frequency velocity estimate "
            "(p, q from the gyros when rate_source = gyro)",
        ),
        "nu_hat_model": Signal(
            (6,), ("dof",), _UV, "observer: velocity estimate of the observer model itself"
        ),
        "bias_hat": Signal(
            (6,),
            ("dof",),
            _UF,
            "observer: bias estimate b (earth-fixed, rotated by yaw; body load J_psi^T b)",
        ),
        "eta_wf_hat": Signal((6,), ("dof",), _U6, "observer: wave-frequency motion estimate"),
    }
    if gyro_aided:  # GyroRates produces nu_hat from nu_hat_model and the gyros
        del out["nu_hat"]
    return out


class _ObserverBase:
    """State handling shared by both observers."""

    def __init__(
        self,
        model: ControlPlantModel,
        sample_time: float,
        init_from_first_fix: bool = True,
        x0: Array | None = None,
        gyro_aided: bool = False,
    ):
        self.model = model
        self.gyro_aided = bool(gyro_aided)
        self.sample_time = float(sample_time)
        self.init_from_first_fix = init_from_first_fix
        self.x0 = None if x0 is None else np.asarray(x0, dtype=float).copy()
        self.Minv = np.linalg.inv(model.M)
        self.inputs = _inputs()
        self.outputs = _outputs(self.gyro_aided)

    #: numpy-array attributes holding the block's state between samples (run --resume):
    #: the observer state x (30,) and ``started`` (0-d bool: the first fix has been taken)
    STATE: tuple[str, ...] = ("x", "started")

    @property
    def _started(self) -> bool:
        return bool(self.started)

    @_started.setter
    def _started(self, value: bool) -> None:
        self.started = np.array(bool(value))

    def reset(self, t0: float, bus: Bus) -> None:
        self.x = np.zeros(N_STATE) if self.x0 is None else self.x0.copy()
        self._started = not self.init_from_first_fix or self.x0 is not None
        self._write(bus)

    @staticmethod
    def _measurement(y: Array) -> tuple[Array, Array]:
        """The fix with NaN set to 0 and the mask (1.0 / 0.0) of DOFs that have one."""
        have = np.isfinite(y)
        return np.where(have, y, 0.0), have.astype(float)

    def _first_fix(self, y: Array) -> None:
        if not self._started and np.isfinite(y).any():
            have = np.isfinite(y)
            self.x[S_ETA][have] = y[have]
            self._started = True

    def set_mooring_stiffness(self, G_mo: Array) -> None:
        """Replace the model's linear mooring stiffness during a run (line-break recovery,
        issue 13): the model and the compiled step's copy. [N/m, N m/rad]"""
        from dataclasses import replace

        G = np.array(G_mo, dtype=float)
        self.model = replace(self.model, G_mo=G)
        mats = getattr(self, "_mats", None)
        if mats is not None:
            mats[3][:] = G

    def _write(self, bus: Bus) -> None:
        bus["eta_hat"] = self.x[S_ETA]
        if not self.gyro_aided:
            bus["nu_hat"] = self.x[S_NU]
        bus["nu_hat_model"] = self.x[S_NU]
        bus["bias_hat"] = self.x[S_B]
        bus["eta_wf_hat"] = self.x[S_XI][6:]


class PassiveObserver(_ObserverBase):
    """Nonlinear passive observer in 6 DOF (Fossen and Strand 1999; thesis eq. 3.1, errata 17).

    Discretisation: one classical RK4 step of the nonlinear observer ODE per sample, with
    the measurement and the thrust held over the step (zero-order hold); the innovation is
    re-evaluated at every RK4 stage. DOFs
    without a fix (3-DOF reference, dropouts) get no injection: dead reckoning on the model.

    Parameters
    ----------
    model : ControlPlantModel
    gains : PassiveGains
    sample_time : float
        [s]
    init_from_first_fix : bool
        Put eta_hat at the first measured position.
    x0 : (30,) array, optional
        Initial observer state (overrides the first fix).
    """

    name = "passive_observer"
    IN_CHUNK = True  # on in-chunk samples: posmoor.simulation.engine.in_chunk_blocks

    def __init__(
        self,
        model: ControlPlantModel,
        gains: PassiveGains,
        sample_time: float,
        init_from_first_fix: bool = True,
        x0: Array | None = None,
        gyro_aided: bool = False,
    ):
        super().__init__(model, sample_time, init_from_first_fix, x0, gyro_aided)
        self.gains = gains
        self.Aw = gains.Aw

    def reset(self, t0: float, bus: Bus) -> None:
        super().reset(t0, bus)
        # Contiguous copies for the compiled step (npo_step), taken once per run.
        self._Aw = np.ascontiguousarray(self.Aw, dtype=np.float64)
        self._K1 = np.ascontiguousarray(self.gains.K1, dtype=np.float64)
        self._mats, self._vecs = npo_arrays(self.gains, self.model, self.Minv)
        self._work = np.empty((6, N_STATE))
        self._out = np.empty(N_STATE)
        # the bus arrays read and written every sample (they never move during a run)
        self._y, self._tau = bus["y_position"], bus["tau_thrusters"]
        names = ("eta_hat", "nu_hat", "nu_hat_model", "bias_hat", "eta_wf_hat")
        lo = bus.offsets.get(names[0], (0, 0))[0]
        if not self.gyro_aided and all(
            bus.offsets.get(n) == (lo + 6 * j, lo + 6 * j + 6) for j, n in enumerate(names)
        ):
            # the five outputs lie side by side on the bus: the step writes them there
            self._out = bus.buffer[lo : lo + N_STATE]
            self._dst: tuple = ()
            return
        self._dst = tuple(
            (bus[n], self._out[6 * j : 6 * j + 6])
            for j, n in enumerate(names)
            if not (n == "nu_hat" and self.gyro_aided)
        )

    def update(self, t: float, bus: Bus) -> None:
        y = self._y
        if not self.started:
            self._first_fix(y)
        # The state now is the estimate for time t (propagated from t - h); write it, then
        # integrate to t + h with this sample's fix held (RK4, innovation at every stage).
        npo_step(
            self.x,
            y,
            self._tau,
            self.sample_time,
            self._Aw,
            self._K1,
            self._mats,
            self._vecs,
            self._work,
            self._out,
        )
        for dst, src in self._dst:
            dst[:] = src


class ExtendedKalmanFilter(_ObserverBase):
    """Discrete extended Kalman filter on the same control plant model (thesis eq. 2.37).

    Prediction: RK4 of the model without injection; covariance with ``Phi = expm(F h)``
    (4th-order series) of the Jacobian at the estimate and ``Q_d = Q h``. Update with the
    position fix ``y = eta + xi_2 + v`` (eq. 2.37e) in the DOFs that have one; yaw
    innovation wrapped.

    Parameters
    ----------
    model : ControlPlantModel
    omega_o, lam, T_b : (6,) arrays
        Wave model (eq. 2.35) and bias time constants (eq. 2.33), as for the passive observer.
    q_wave, q_bias, q_nu : (6,) arrays
        White-noise intensities driving xi_2 [m^2/s^3, rad^2/s^3], b [N^2/s, (N m)^2/s]
        and nu [(m/s)^2/s, (rad/s)^2/s].
    r : (6,) array
        Measurement noise variances. [m^2, rad^2]
    sample_time : float
        [s]
    """

    name = "ekf"
    IN_CHUNK = True  # on in-chunk samples: posmoor.simulation.engine.in_chunk_blocks
    STATE = ("x", "P", "started")

    def __init__(
        self,
        model: ControlPlantModel,
        omega_o,
        lam,
        T_b,
        q_wave,
        q_bias,
        q_nu,
        r,
        sample_time: float,
        init_from_first_fix: bool = True,
        x0=None,
        P0=None,
        gyro_aided: bool = False,
    ):
        super().__init__(model, sample_time, init_from_first_fix, x0, gyro_aided)
        from posmoor.navigation.model import tune_passive

        # The passive gain set with zero injection carries the wave model into npo_rhs.
        self.gains = tune_passive(omega_o, lam, 1.0, 1.0, T_b, np.ones(6), np.ones(6))
        self.Aw = self.gains.Aw
        self.Q = np.diag(np.concatenate([np.zeros(6), q_wave, np.zeros(6), q_bias, q_nu]))
        self.R = np.asarray(r, dtype=float)
        self.P0 = P0

    def reset(self, t0: float, bus: Bus) -> None:
        super().reset(t0, bus)
        if self.P0 is not None:
            self.P = np.array(self.P0, dtype=float)
        else:
            # Broad prior: position as the measurement noise, everything else generous.
            p = np.concatenate(
                [
                    np.full(12, 1e-2),
                    np.maximum(self.R, 1e-6),
                    (np.diag(self.Q)[18:24] * 100.0) + 1e-6,
                    np.full(6, 1e-4),
                ]
            )
            self.P = np.diag(p)
        self._Aw = np.ascontiguousarray(self.Aw, dtype=np.float64)
        self._K1 = np.ascontiguousarray(self.gains.K1, dtype=np.float64)
        self._mats, self._vecs = npo_arrays(self.gains, self.model, self.Minv)
        self._work = np.empty((6, N_STATE))
        self._cols = np.empty((3, N_STATE))

    def _jacobian(self) -> Array:
        m, x, Minv = self.model, self.x, self.Minv
        eta = x[S_ETA]
        F = np.zeros((N_STATE, N_STATE))
        F[S_XI, S_XI] = self.Aw
        F[S_ETA, S_NU] = J6(eta)
        F[S_B, S_B] = -np.diag(1.0 / self.gains.T_b)
        Jp = Jpsi(eta[5])
        F[S_NU, S_ETA] = Minv @ (-m.G_hs - Jp.T @ m.G_mo)
        F[S_NU, S_B] = Minv @ Jp.T
        F[S_NU, S_NU] = -Minv @ m.D
        # Angle dependence of the rotations: central differences in phi, theta, psi (compiled
        # npo_rhs without injection).
        cols = self._cols
        npo_angle_columns(x, self._Aw, self._K1, self._mats, self._vecs, 1e-6, self._work, cols)
        F[S_ETA, 15:18] = cols[:, S_ETA].T
        F[S_NU, 15:18] = cols[:, S_NU].T
        return F

    def update(self, t: float, bus: Bus) -> None:
        y = bus["y_position"]
        self._first_fix(y)
        ym, have = self._measurement(y)
        yt = innovation(self.x, ym, have)
        # Measurement update (a posteriori estimate for time t).
        if have.any():
            idx = np.flatnonzero(have)
            H = np.zeros((idx.size, N_STATE))
            H[np.arange(idx.size), 12 + idx] = 1.0  # eta
            H[np.arange(idx.size), 6 + idx] = 1.0  # xi_2 (C_w = [0 I])
            S = H @ self.P @ H.T + np.diag(self.R[idx])
            Kk = np.linalg.solve(S, H @ self.P).T
            self.x = self.x + Kk @ yt[idx]
            IKH = np.eye(N_STATE) - Kk @ H
            # Joseph form: keeps P symmetric positive definite in long runs.
            self.P = IKH @ self.P @ IKH.T + Kk @ np.diag(self.R[idx]) @ Kk.T
        self.x[17] = wrap_angle(self.x[17])
        self._write(bus)
        # Prediction to the next sample.
        h = self.sample_time
        tau = bus["tau_thrusters"]
        Phi = _phi(self._jacobian() * h)
        self.x = np.ascontiguousarray(self.x, dtype=np.float64)
        npo_predict(self.x, tau, h, self._Aw, self._K1, self._mats, self._vecs, self._work)
        self.P = Phi @ self.P @ Phi.T + self.Q * h
        self.P = 0.5 * (self.P + self.P.T)


def _phi(Fh: Array) -> Array:
    """Transition matrix ``expm(F h)`` by its 4th-order Taylor series (the order of RK4).

    The observer's ``|F h|`` stays near 1 at its sample rates, where the series agrees with
    the exponential to about 1e-3 and costs four matrix products instead of a Pade solve.
    """
    n = Fh.shape[0]
    term = np.eye(n)
    out = np.eye(n)
    for k in range(1, 5):
        term = term @ Fh / k
        out = out + term
    return out


class GyroRates:
    """Gyro-aided rates: ``nu_hat`` is the observer's ``nu_hat_model`` with p and q replaced by
    low-pass filtered gyro rates (the observer is then built with ``gyro_aided=True``).

    First-order low-pass ``y_dot = omega_lp (u - y)``, discretised exactly (ZOH). Its phase lag
    at frequency w is ``atan(w / omega_lp)`` plus the gyro latency and half a sample; the
    default cut-off (twice the roll / pitch natural frequency) gives 26.6 deg at resonance.
    The price: wave-frequency rates are only attenuated by ``1 / sqrt(1 + (w_wave /
    omega_lp)^2)``, and a gyro bias passes straight through. ``nu_hat_model`` keeps the
    observer's own p and q. Runs after the observer at the observer's rate.
    """

    name = "gyro_rates"
    IN_CHUNK = True  # on in-chunk samples: posmoor.simulation.engine.in_chunk_blocks
    STATE = ("y",)  # mutable state, for checkpoints

    def __init__(self, cutoff: float, sample_time: float):
        self.cutoff = float(cutoff)
        self.sample_time = float(sample_time)
        self.a = float(np.exp(-self.cutoff * self.sample_time))
        self.inputs = {"y_gyro": Port((6,), _UGYRO), "nu_hat_model": Port((6,), U_VEL6)}
        self.outputs = {
            "nu_hat": Signal(
                (6,),
                ("dof",),
                _UV,
                "observer: low-frequency velocity estimate "
                "(p, q from the gyros when rate_source = gyro)",
            )
        }

    def reset(self, t0: float, bus: Bus) -> None:
        self.y = None
        bus["nu_hat"] = bus["nu_hat_model"]

    def update(self, t: float, bus: Bus) -> None:
        g = bus["y_gyro"][3:5]
        if np.all(np.isfinite(g)):
            self.y = g.copy() if self.y is None else self.a * self.y + (1 - self.a) * g
        nu = np.array(bus["nu_hat_model"], dtype=float)
        if self.y is not None:
            nu[3:5] = self.y
        bus["nu_hat"] = nu
