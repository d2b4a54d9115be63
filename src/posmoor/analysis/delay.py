"""A pure time delay as a linear state-space model, for the closed-loop stability analysis
(:mod:`posmoor.control.stability`) of a measurement delay (e.g. the tank's camera).

Moved from the closed-loop study (then ``studies/closed_loop_study.py``, now the notebook
``studies/closed-loop-study.md``).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from posmoor.analysis.linear import LinearSystem

Array = NDArray[np.float64]


def delay_ss(tau: float, sections: int = 8) -> tuple[Array, Array, Array, Array]:
    """SISO (A, B, C, D) of a delay ``tau`` as ``sections`` all-pass sections in series.

    Each section is the first-order Pade approximant (1 - s/a)/(1 + s/a) with
    a = 2 sections / tau, so the cascade has gain 1 at every frequency and phase
    ``-2 n atan(omega tau / (2 n))``, which tends to the delay's ``-omega tau`` for
    omega tau << n.

    Parameters
    ----------
    tau : float
        Delay (> 0). [s]
    sections : int
        Number of sections n (>= 1).

    Returns
    -------
    tuple of ndarray
        A (n, n), B (n, 1), C (1, n), D (1, 1).
    """
    if not (np.isfinite(tau) and tau > 0.0):
        raise ValueError(f"tau = {tau!r}: must be > 0 s")
    if int(sections) < 1:
        raise ValueError(f"sections = {sections!r}: must be >= 1")
    a = 2.0 * int(sections) / tau
    A, B, C, D = np.array([[-a]]), np.array([[1.0]]), np.array([[2.0 * a]]), np.array([[-1.0]])
    A1, B1, C1, D1 = A, B, C, D
    for _ in range(int(sections) - 1):  # series connection: (A1, B1, C1, D1) then one section
        n = A1.shape[0]
        A1 = np.block([[A1, np.zeros((n, 1))], [B @ C1, A]])
        B1 = np.vstack([B1, B @ D1])
        C1 = np.hstack([D @ C1, C])
        D1 = D @ D1
    return A1, B1, C1, D1


def delayed_rates(tau: float, sections: int = 8, gain: float = 1.0) -> LinearSystem:
    """Observer hook of the linear closed-loop model (:mod:`posmoor.control.stability`): the
    roll and pitch rate estimates are ``gain`` times the true rates delayed by ``tau``.

    Everything else passes exactly (eta_hat = eta, the other rates true). Inputs are the
    18 signals of the stability model's observer port (eta, nu and 6 more), outputs the 12
    estimates (eta_hat, nu_hat); ``tau = 0`` gives a static gain.

    Parameters
    ----------
    tau : float
        Delay of p and q (>= 0). [s]
    sections : int
        All-pass sections of the delay (:func:`delay_ss`).
    gain : float
        Gain on p and q. [-]

    Returns
    -------
    LinearSystem
    """
    D = np.zeros((12, 18))
    D[:, :12] = np.eye(12)
    if tau <= 0.0:
        D[9, 9] = D[10, 10] = gain
        return LinearSystem(np.zeros((0, 0)), np.zeros((0, 18)), np.zeros((12, 0)), D)
    a, b, c, d = delay_ss(tau, sections)
    n = a.shape[0]
    A = np.zeros((2 * n, 2 * n))
    B = np.zeros((2 * n, 18))
    C = np.zeros((12, 2 * n))
    for j, col in enumerate((9, 10)):  # nu.roll (p), nu.pitch (q)
        sl = slice(j * n, (j + 1) * n)
        A[sl, sl] = a
        B[sl, col] = b[:, 0]
        C[col, sl] = gain * c[0]
        D[col, col] = gain * d[0, 0]
    return LinearSystem(A, B, C, D)
