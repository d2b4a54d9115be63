"""The chasing objective (thesis eq. 3.48, errata 21), its optimum (eq. 3.46, 3.49) and the
static closed loop (for analysis and tests).

Part of :mod:`posmoor.guidance.setpoint_chasing` (split along its seams, issue 10 item 6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy import optimize

from posmoor.guidance.setpoint_chasing.reliability import (
    LinearisedReliability,
    _eta6,
)
from posmoor.mooring.system import MooringSystem

Array = NDArray[np.float64]

# --------------------------------------------------------------------------------------------
# Objective (eq. 3.48, errata 21) and its optimum (eq. 3.46, 3.49)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChasingObjective:
    """The setpoint-chasing objective of eq. 3.48, re-derived (errata 21), with a thrust term.

    For an increment ``dz`` of the rig's mean position from the working point z0::

        L(dz) = sum_i alpha_i (delta_c,i - delta_i(dz))^2  +  w_T |W r(dz)|^2        (3.48)
        delta_i(dz) = delta0_i + grad_i . dz                                          (3.45)
        r(dz) = -(f_env + f_moor(z0)) + K dz

    The first sum is eq. 3.48a with the margin ``delta_m,i = delta_c,i - delta_i``: the
    weighted squared shortfall of each line's index from its target (the printed 3.48b,
    ``sum alpha_i (delta_c,i^2 - delta_i^2)``, misplaces the square). With the target at or
    above every index, the lines of lowest index have the largest shortfall and dominate, so
    minimising L raises the smallest index (the weights alpha_i can stress them more).
    ``r`` is the mean thrust (NED [X, Y, N]) that holds the rig against the mean
    environmental load f_env and the mooring, linearised with the stiffness K; ``W =
    diag(1, 1, 1 / L_ref) / F_ref``. With w_T = 0 this is Fang and Blanke's objective; w_T > 0
    trades reliability for thrust (the mooring carries more of the load).

    L is the quadratic ``dz^T A dz + 2 b^T dz + c`` with

        A = sum_i alpha_i grad_i grad_i^T + w_T K^T W^2 K
        b = -sum_i alpha_i e_i grad_i + w_T K^T W^2 r0,      e_i = delta_c,i - delta0_i

    and its stationary point ``dz* = -A^-1 b`` is the closed-form optimum. In 2 DOF with
    w_T = 0 and the polar form ``dz = dr [cos beta, sin beta]`` it is eq. 3.46 with the
    constants of eq. 3.49 (see :func:`polar_optimum`).

    Attributes
    ----------
    lin : LinearisedReliability
    target : (n,) array
        delta_c,i. [-]
    weights : (n,) array
        alpha_i (0 for broken lines). [-]
    r0 : (m,) array
        Mean thrust at the working point, NED. [N, N m]
    K : (m, m) array
        d r / d z: the NED mooring stiffness. [N/m, N/rad, N m/m, N m/rad]
    w_thrust : float
        w_T. [-]
    W : (m,) array
        Diagonal of W. [1/N, 1/(N m)]
    """

    lin: LinearisedReliability
    target: Array
    weights: Array
    r0: Array
    K: Array
    w_thrust: float
    W: Array

    @property
    def shortfall0(self) -> Array:
        """e_i = delta_c,i - delta0_i (0 for broken lines). [-]"""
        return np.where(self.lin.active, self.target - self.lin.delta0, 0.0)

    def value(self, dz: ArrayLike) -> float:
        """L(dz), evaluated line by line (not through A, b: an independent path). [-]"""
        dz = np.asarray(dz, dtype=float)
        g = self.lin.grad
        m = self.shortfall0 - g @ dz
        r = (self.r0 + self.K @ dz) * self.W
        return float(np.sum(self.weights * m * m) + self.w_thrust * (r @ r))

    def gradient(self, dz: ArrayLike) -> Array:
        """dL/d dz, line by line. [1/m, 1/rad]"""
        dz = np.asarray(dz, dtype=float)
        g = self.lin.grad
        m = self.shortfall0 - g @ dz
        r = (self.r0 + self.K @ dz) * self.W
        return -2.0 * (self.weights * m) @ g + 2.0 * self.w_thrust * self.K.T @ (self.W * r)

    def quadratic(self) -> tuple[Array, Array, float]:
        """(A, b, c) with L = dz^T A dz + 2 b^T dz + c."""
        g, a, e = self.lin.grad, self.weights, self.shortfall0
        W2 = self.W**2
        A = (g * a[:, None]).T @ g + self.w_thrust * self.K.T @ (W2[:, None] * self.K)
        b = -(a * e) @ g + self.w_thrust * self.K.T @ (W2 * self.r0)
        c = float(np.sum(a * e * e) + self.w_thrust * np.sum(W2 * self.r0**2))
        return A, b, c

    def stationary_point(self) -> Array:
        """Closed-form optimum dz* = -A^-1 b of the quadratic. [m, rad]"""
        A, b, _ = self.quadratic()
        return -np.linalg.solve(A, b)


def chasing_objective(
    lin: LinearisedReliability,
    *,
    target: ArrayLike | None = None,
    weights: ArrayLike | None = None,
    f_env: ArrayLike | None = None,
    system: MooringSystem | None = None,
    thrust_weight: float = 0.0,
    thrust_scale: float = 1e6,
    yaw_moment_arm: float = 50.0,
) -> ChasingObjective:
    """Build the objective of eq. 3.48 at a linearisation.

    Parameters
    ----------
    lin : LinearisedReliability
    target : float or (n,) array_like, optional
        delta_c; default the largest index of the intact lines at the working point.
    weights : (n,) array_like, optional
        alpha_i; default 1 (broken lines get 0 whatever is given).
    f_env : (3,) array_like, optional
        Mean environmental load [X, Y, N] in NED axes (needed with ``thrust_weight`` > 0).
        [N, N m]
    system : MooringSystem, optional
        For the mooring load and stiffness at the working point (thrust term).
    thrust_weight, thrust_scale, yaw_moment_arm : float
        w_T [-], F_ref [N], L_ref [m].

    Returns
    -------
    ChasingObjective
    """
    n, m = lin.grad.shape
    act = lin.active
    tgt = (
        np.full(n, np.nanmax(lin.delta0))
        if target is None
        else np.broadcast_to(np.asarray(target, float), (n,)).copy()
    )
    a = np.ones(n) if weights is None else np.asarray(weights, dtype=float).copy()
    if a.shape != (n,):
        raise ValueError(f"weights: {a.size} values for {n} lines; one alpha_i per line")
    a = np.where(act, a, 0.0)
    idx = [0, 1, 5][:m]
    W = (np.array([1.0, 1.0, 1.0 / yaw_moment_arm]) / thrust_scale)[:m]
    if thrust_weight > 0.0:
        if system is None or f_env is None:
            raise ValueError("thrust_weight > 0 needs the mooring system and f_env")
        f_moor = system.force_earth(lin.eta0, act)[idx]
        K = system.stiffness(lin.eta0, act)[np.ix_(idx, idx)]
        r0 = -(np.asarray(f_env, dtype=float)[:m] + f_moor)
    else:
        r0, K = np.zeros(m), np.zeros((m, m))
    return ChasingObjective(lin, tgt, a, r0, K, float(thrust_weight), W)


def polar_optimum(obj: ChasingObjective) -> tuple[float, float]:
    """The 2-DOF optimum in the thesis' polar form, eq. 3.46 with eq. 3.49 corrected.

    With ``c_i``, ``beta_i0`` of eq. 3.45 (:class:`LinearisedReliability`), ``sigma_i = s_i``
    and ``e_i = delta_c,i - delta_i`` (w_T = 0)::

        K11 = sum_i alpha_i c_i / sigma_i e_i cos beta_i0        (3.49a, bracket corrected)
        K12 = sum_i alpha_i c_i / sigma_i e_i sin beta_i0        (3.49b, bracket corrected)
        K21 = sum_i alpha_i c_i^2 / sigma_i^2 cos^2 beta_i0      (3.49c)
        K22 = sum_i alpha_i c_i^2 / sigma_i^2 sin beta_i0 cos beta_i0   (3.49d, squared c_N)
        K23 = sum_i alpha_i c_i^2 / sigma_i^2 sin^2 beta_i0      (3.49e)
        beta = atan2(K11 K23 - K12 K22, K21 K12 - K11 K22)       (3.46b, quadrant by atan2)
        dr = -(K11 sin beta + K12 cos beta)
             / (K21 sin^2 beta + 2 K22 sin beta cos beta + K23 cos^2 beta)   (3.46a)

    ``dL/d dr = 0`` at fixed beta gives 3.46a; the minus sign is there because delta falls as
    the tension rises (eq. 3.47): with it, dr > 0 along the 3.46b direction whenever the
    objective improves. The N-th terms the thesis writes apart are the same as the others.

    Returns
    -------
    (float, float)
        dr [m] and beta [rad] (NED, from the x-axis); ``dr [cos beta, sin beta]`` equals
        ``obj.stationary_point()`` for w_T = 0.
    """
    if obj.lin.grad.shape[1] != 2:
        raise ValueError("polar_optimum: the polar form is the 2-DOF (no yaw) case")
    if obj.w_thrust != 0.0:
        raise ValueError("polar_optimum: eq. 3.46 has no thrust term (thrust_weight = 0)")
    lin, a, e = obj.lin, obj.weights, obj.shortfall0
    c_s = np.where(lin.active, lin.c / lin.scale, 0.0)
    cb, sb = np.cos(lin.beta0), np.sin(lin.beta0)
    K11 = np.sum(a * c_s * e * cb)
    K12 = np.sum(a * c_s * e * sb)
    K21 = np.sum(a * c_s**2 * cb**2)
    K22 = np.sum(a * c_s**2 * sb * cb)
    K23 = np.sum(a * c_s**2 * sb**2)
    beta = math.atan2(K11 * K23 - K12 * K22, K21 * K12 - K11 * K22)
    s, c = math.sin(beta), math.cos(beta)
    dr = -(K11 * s + K12 * c) / (K21 * s * s + 2.0 * K22 * s * c + K23 * c * c)
    return float(dr), float(beta)


def optimal_increment(
    obj: ChasingObjective, center: ArrayLike | None = None, radius: float = math.inf
) -> Array:
    """Closed-form optimum of the quadratic objective with the position inside a circle.

    Minimise L(dz) subject to ``|dz_h - center| <= radius`` (dz_h the [x, y] part; a heading
    part is free). The heading is eliminated first (its optimum is linear in dz_h: Schur
    complement of A), which leaves a 2-D trust-region problem
    ``min y^T A_s y + 2 g^T y, |y| <= R`` in ``y = dz_h - center``; its solution is the
    stationary point if that lies inside, else ``y = -(A_s + lambda I)^-1 g`` with the one
    ``lambda > 0`` giving ``|y| = R`` (Moré and Sorensen 1983: ``|y(lambda)|`` falls
    monotonically for A_s positive definite), found by Brent's method.

    Parameters
    ----------
    obj : ChasingObjective
    center : (2,) array_like, optional
        Centre of the circle relative to the working point (the operating point minus z0). [m]
    radius : float
        Safety radius. [m]

    Returns
    -------
    (m,) ndarray
        dz. [m, rad]
    """
    A, b, _ = obj.quadratic()
    m = b.size
    ctr = np.zeros(2) if center is None else np.asarray(center, dtype=float)
    # Reduce the heading: for fixed dz_h, dL/dpsi = 0 gives psi = -(b_p + A_ph dz_h) / A_pp.
    if m == 3:
        App, Aph, bp = A[2, 2], A[2, :2], b[2]
        As = A[:2, :2] - np.outer(Aph, Aph) / App
        bs = b[:2] - Aph * bp / App
    else:
        As, bs = A, b
    g = bs + As @ ctr
    y = -np.linalg.solve(As, g)
    if np.hypot(*y) > radius:
        lam_min = float(np.linalg.eigvalsh(As)[0])
        f = lambda lam: float(np.hypot(*np.linalg.solve(As + lam * np.eye(2), g))) - radius
        hi = max(1.0, np.linalg.norm(g) / radius)
        while f(hi) > 0.0:
            hi *= 2.0
        lam = optimize.brentq(f, max(0.0, -lam_min) + 0.0, hi, xtol=1e-14 * hi, rtol=1e-15)
        y = -np.linalg.solve(As + lam * np.eye(2), g)
    dzh = ctr + y
    if m == 3:
        return np.array([dzh[0], dzh[1], -(bp + Aph @ dzh) / App])
    return dzh


def numerical_optimum(
    obj: ChasingObjective, center: ArrayLike | None = None, radius: float = math.inf
) -> Array:
    """The same optimum by a general-purpose minimiser (SLSQP), to check the closed form.

    Works on ``obj.value`` and ``obj.gradient`` (line by line, not through A and b), with the
    circle as an inequality constraint; the variables are scaled by the working point's index
    sensitivity so that the tolerances are relative. [m, rad]
    """
    m = obj.lin.grad.shape[1]
    ctr = np.zeros(2) if center is None else np.asarray(center, dtype=float)
    # Scale: one unit of u changes the most sensitive index by about 1.
    sc = 1.0 / np.maximum(np.max(np.abs(obj.lin.grad), axis=0), 1e-12)
    fun = lambda u: obj.value(u * sc)
    jac = lambda u: obj.gradient(u * sc) * sc
    cons = []
    if math.isfinite(radius):
        cons = [
            {
                "type": "ineq",
                "fun": lambda u: (radius**2 - np.sum((u[:2] * sc[:2] - ctr) ** 2)) / radius**2,
                "jac": lambda u: (
                    np.r_[-2.0 * (u[:2] * sc[:2] - ctr) * sc[:2], np.zeros(m - 2)] / radius**2
                ),
            }
        ]
    res = optimize.minimize(
        fun,
        np.zeros(m),
        jac=jac,
        method="SLSQP",
        constraints=cons,
        options={"ftol": 1e-16, "maxiter": 500},
    )
    # SLSQP stops on the objective's change; a BFGS polish on the exact gradient
    # (BFGS from its answer) brings the unconstrained point to machine-level agreement.
    if not cons:
        res = optimize.minimize(fun, res.x, jac=jac, method="BFGS", options={"gtol": 1e-13})
    return res.x * sc


# --------------------------------------------------------------------------------------------
# Static closed loop (for analysis and tests)
# --------------------------------------------------------------------------------------------


def steady_position(
    system: MooringSystem,
    f_env: ArrayLike,
    setpoint: ArrayLike,
    stiffness: ArrayLike | None = None,
    active: ArrayLike | None = None,
    tol: float = 1e-6,
) -> Array:
    """Mean rig position [x, y, psi] under a mean load with a positioning loop on a setpoint.

    ``stiffness`` None: a loop with integral action holds the rig at the setpoint. Otherwise
    the loop is a proportional (PD) one, ``f_thr = K_c (setpoint - z)`` in NED, and the rig
    sits where ``f_moor(z) + f_env + K_c (setpoint - z) = 0``; solved as a fixed point of
    ``MooringSystem.equilibrium`` under the load ``f_env + f_thr(z)`` (it contracts by
    ``K_c / (K_moor + K_c)`` per iteration).

    Parameters
    ----------
    system : MooringSystem
    f_env : (3,) array_like
        Mean environmental load [X, Y, N], NED. [N, N m]
    setpoint : (3,) array_like
        [x, y, psi]. [m, rad]
    stiffness : (3,) or (3, 3) array_like, optional
        K_c. [N/m, N/m, N m/rad]

    Returns
    -------
    (3,) ndarray
        [x, y, psi]. [m, rad]
    """
    sp = np.asarray(setpoint, dtype=float)
    if stiffness is None:
        return sp.copy()
    Kc = np.asarray(stiffness, dtype=float)
    Kc = np.diag(Kc) if Kc.ndim == 1 else Kc
    fe = np.asarray(f_env, dtype=float)
    act = None if active is None else np.asarray(active, dtype=bool)
    z = sp.copy()
    for _ in range(200):
        f_ned = fe + Kc @ (sp - z)
        # the load in body axes (the rotation by the heading is the chasing model's own)
        c, s = math.cos(z[2]), math.sin(z[2])
        body = np.array([c * f_ned[0] + s * f_ned[1], -s * f_ned[0] + c * f_ned[1], f_ned[2]])
        e = system.equilibrium(body, frame="body", active=act, eta0=_eta6(z), tol=1e-6)
        z_new = e[[0, 1, 5]]
        if np.max(np.abs(z_new - z)) < tol:
            return z_new
        z = z_new
    raise RuntimeError("steady_position: the fixed point did not converge (K_c too stiff?)")
