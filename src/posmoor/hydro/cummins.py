"""Cummins' equation of a free-floating (or linearly restrained) rig with fluid memory.

(M + A_inf) eta_ddot + mu + (B_ext) eta_dot + C eta = tau_wave, mu = Cr x, x_dot = Ar x + Br
eta_dot (Cummins 1962; Perez and Fossen 2008), linear kinematics (small motions about the
still-water position, eta_dot = nu). A fixed-step RK4 in numba that the engine's plant can
reuse; the memory-free variant is the same integrator with no radiation states.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit
from numpy.typing import NDArray

from posmoor.hydro.database import HydroDatabase

Array = NDArray[np.float64]


@njit(cache=True)
def _deriv(t, z, Minv, Cres, Bext, rad, jin, iout, omega, amp, phase, Xre, Xim, dz):
    """dz/dt of [eta, nu, x]; rad = (6, nx) rows diag, up, lo, b, c of the modal radiation
    model (RadiationModel.sparse_state_space), jin/iout its input and output DOFs."""
    nx = rad.shape[1]
    tau = np.zeros(6)
    for k in range(omega.size):
        ph = omega[k] * t + phase[k]
        c = amp[k] * np.cos(ph)
        s = amp[k] * np.sin(ph)
        for i in range(6):
            tau[i] += Xre[k, i] * c - Xim[k, i] * s
    for i in range(6):
        acc = tau[i]
        for j in range(6):
            acc -= Cres[i, j] * z[j] + Bext[i, j] * z[6 + j]
        tau[i] = acc
    # memory load mu = Cr x and the states' derivatives, O(nx)
    for m in range(nx):
        xm = z[12 + m]
        tau[iout[m]] -= rad[4, m] * xm
        a = rad[0, m] * xm + rad[3, m] * z[6 + jin[m]]
        if m + 1 < nx:
            a += rad[1, m] * z[13 + m]
        if m > 0:
            a += rad[2, m] * z[11 + m]
        dz[12 + m] = a
    for i in range(6):
        dz[i] = z[6 + i]
        a = 0.0
        for j in range(6):
            a += Minv[i, j] * tau[j]
        dz[6 + i] = a


@njit(cache=True)
def cummins_rk4(dt, n_steps, Minv, Cres, Bext, rad, jin, iout, omega, amp, phase, Xre, Xim, z0):
    """Integrate Cummins' equation with RK4; returns eta and nu at every step.

    Parameters
    ----------
    dt : float
        Time step. [s]
    n_steps : int
    Minv : (6, 6) array
        (M_RB + A_inf)^-1 (or (M_RB + A)^-1 without memory).
    Cres, Bext : (6, 6) arrays
        Restoring and linear (non-radiation) damping. [N/m, N s/m, ...]
    rad : (5, nx) array
        Rows diag, up, lo, b, c of :meth:`RadiationModel.sparse_state_space`; nx = 0 for no
        memory.
    jin, iout : (nx,) int arrays
        Input and output DOF of each radiation state.
    omega, amp, phase : (N,) arrays
        Incident wave components at CO: zeta = sum a_k cos(omega_k t + phase_k).
    Xre, Xim : (N, 6) arrays
        Excitation per unit amplitude at omega_k (posmoor convention). [N/m, N]
    z0 : (12 + nx,) array
        Initial [eta, nu, x].

    Returns
    -------
    (n_steps + 1, 12) array
        [eta, nu] at t = 0, dt, ... [m, rad, m/s, rad/s]
    """
    n = z0.size
    out = np.empty((n_steps + 1, 12))
    z = z0.copy()
    k1 = np.empty(n)
    k2 = np.empty(n)
    k3 = np.empty(n)
    k4 = np.empty(n)
    zt = np.empty(n)
    out[0] = z[:12]
    args = (Minv, Cres, Bext, rad, jin, iout, omega, amp, phase, Xre, Xim)
    for step in range(n_steps):
        t = step * dt
        _deriv(t, z, *args, k1)
        for i in range(n):
            zt[i] = z[i] + 0.5 * dt * k1[i]
        _deriv(t + 0.5 * dt, zt, *args, k2)
        for i in range(n):
            zt[i] = z[i] + 0.5 * dt * k2[i]
        _deriv(t + 0.5 * dt, zt, *args, k3)
        for i in range(n):
            zt[i] = z[i] + dt * k3[i]
        _deriv(t + dt, zt, *args, k4)
        for i in range(n):
            z[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
        out[step + 1] = z[:12]
    return out


@dataclass
class CumminsResult:
    """Time series of a Cummins run: t (nt,) [s]; eta, nu (nt, 6) [m, rad, m/s, rad/s]."""

    t: Array
    eta: Array
    nu: Array


def simulate_free_floating(
    db: HydroDatabase,
    mass: Array,
    omega: Array,
    amplitude: Array,
    phase: Array,
    heading: float,
    duration: float,
    dt: float,
    *,
    memory: bool = True,
    damping_extra: Array | None = None,
    restoring_extra: Array | None = None,
    constant_added_mass: Array | None = None,
    constant_damping: Array | None = None,
    eta0: Array | None = None,
) -> CumminsResult:
    """Response of the rig (no mooring unless ``restoring_extra``) to long-crested waves.

    Parameters
    ----------
    db : HydroDatabase
        With ``db.radiation`` (fit_radiation) when ``memory``.
    mass : (6, 6) array
        Rigid-body mass matrix about CO. [kg, kg m, kg m^2]
    omega, amplitude, phase : (N,) arrays
        Wave components at CO, zeta = sum a_k cos(omega_k t + phase_k). [rad/s, m, rad]
    heading : float
        Relative wave heading (0 following, pi head sea). [rad]
    duration, dt : float
        [s]
    memory : bool
        True: Cummins with A_inf and the radiation states. False: constant added mass and
        damping (``constant_added_mass`` default A(omega_min), the plant's low-frequency
        value; ``constant_damping`` default zero).
    damping_extra, restoring_extra : (6, 6) arrays or None
        Linear viscous damping and extra stiffness (mooring). [N s/m, ..., N/m, ...]
    eta0 : (6,) array or None
        Initial displacement (a decay test), at rest. [m, rad]

    Returns
    -------
    CumminsResult

    Raises
    ------
    ValueError
        ``memory`` without a fitted model; dt not below a fifth of the shortest wave period;
        a diverging run (non-finite state), with the time it happened.
    """
    omega = np.ascontiguousarray(omega, dtype=float)
    if omega.size == 0:  # still water (a decay test)
        omega = np.array([1.0])
        amplitude, phase = np.zeros(1), np.zeros(1)
    if not dt > 0 or dt > 0.2 * 2 * np.pi / omega.max():
        raise ValueError(
            f"dt = {dt!r} s; allowed: 0 < dt <= {0.2 * 2 * np.pi / omega.max():.4g} s "
            "(a fifth of the shortest wave period)"
        )
    X = db.excitation_at(omega, np.full(omega.size, heading))
    Cres = np.asarray(db.restoring, dtype=float).copy()
    if restoring_extra is not None:
        Cres = Cres + restoring_extra
    Bext = np.zeros((6, 6)) if damping_extra is None else np.asarray(damping_extra, float)
    if memory:
        if db.radiation is None:
            raise ValueError("memory=True needs db.radiation: run fit_radiation first")
        diag, up, lo, b, jin, c, iout = db.radiation.sparse_state_space()
        rad = np.ascontiguousarray(np.stack([diag, up, lo, b, c]))
        Mtot = mass + db.radiation.added_mass_inf
        fastest = float(np.abs(np.linalg.eigvals(db.radiation.state_space()[0])).max())
        if fastest * dt > 2.5:
            raise ValueError(
                f"dt = {dt} s too long for the radiation states (fastest |pole| "
                f"{fastest:.3g} 1/s; RK4 needs |pole| dt < 2.8)"
            )
    else:
        rad = np.zeros((5, 0))
        jin = iout = np.zeros(0, dtype=np.int64)
        am = db.added_mass[0] if constant_added_mass is None else constant_added_mass
        Mtot = mass + am
        if constant_damping is not None:
            Bext = Bext + constant_damping
    n_steps = int(round(duration / dt))
    z0 = np.zeros(12 + rad.shape[1])
    if eta0 is not None:
        z0[:6] = eta0
    out = cummins_rk4(
        float(dt),
        n_steps,
        np.ascontiguousarray(np.linalg.inv(Mtot)),
        np.ascontiguousarray(Cres),
        np.ascontiguousarray(Bext),
        rad,
        jin,
        iout,
        omega,
        np.ascontiguousarray(amplitude, dtype=float),
        np.ascontiguousarray(phase, dtype=float),
        np.ascontiguousarray(X.real),
        np.ascontiguousarray(X.imag),
        z0,
    )
    bad = ~np.isfinite(out).all(axis=1)
    if bad.any():
        k = int(np.argmax(bad))
        raise ValueError(f"Cummins integration diverged at t = {k * dt:.4g} s (non-finite state)")
    t = np.arange(n_steps + 1) * dt
    return CumminsResult(t, out[:, :6], out[:, 6:])


def harmonic_fit(t: Array, y: Array, omega: Array) -> NDArray[np.complex128]:
    """Complex amplitudes c_k with y(t) ~ m + s t + sum_k Re{c_k e^{i omega_k t}} (least squares).

    The mean and trend columns absorb the free drift of DOFs without restoring.

    Parameters
    ----------
    t : (nt,) array [s]
    y : (nt,) or (nt, m) array
    omega : (N,) array [rad/s]

    Returns
    -------
    (N,) or (N, m) complex array
    """
    ph = np.outer(t, omega)
    G = np.concatenate([np.ones((t.size, 1)), (t - t.mean())[:, None], np.cos(ph), -np.sin(ph)], 1)
    sol = np.linalg.lstsq(G, y, rcond=None)[0]
    n = omega.size
    return sol[2 : 2 + n] + 1j * sol[2 + n :]
