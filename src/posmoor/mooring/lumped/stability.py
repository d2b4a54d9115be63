"""Step-size estimate of the explicit midpoint (RK2) scheme of the lumped-mass lines."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from posmoor.constants import RHO_SEA

# --------------------------------------------------------------------------------------------
# Step-size estimate
# --------------------------------------------------------------------------------------------


def _rk2_ok(z: NDArray[np.complex128]) -> bool:
    # Explicit midpoint amplification factor R(z) = 1 + z + z^2/2 must not exceed 1.
    return bool(np.all(np.abs(1.0 + z + 0.5 * z * z) <= 1.0 + 1e-12))


def _seabed_amplification(h: float, w2: float, g: float) -> float:
    # Spectral radius of one ``lumped_advance`` sub-step on x'' = -w2 x - g v (spring explicit,
    # damper implicit), from its 2 x 2 amplification matrix.
    amp = np.empty((2, 2))
    for j, (x, v) in enumerate(((1.0, 0.0), (0.0, 1.0))):
        xm = x + 0.5 * h * v
        vm = (v - 0.5 * h * w2 * x) / (1.0 + 0.5 * h * g)
        amp[0, j] = x + h * vm
        amp[1, j] = (v * (1.0 - 0.5 * h * g) - h * w2 * xm) / (1.0 + 0.5 * h * g)
    return float(np.max(np.abs(np.linalg.eigvals(amp))))


def _bisect_stable(ok, hi: float = 10.0) -> float:
    # Largest h in (0, hi) with ok(h), assuming stability is lost once (true for both tests).
    lo = 0.0
    for _ in range(80):
        mid = 0.5 * (lo + hi)
        if ok(mid):
            lo = mid
        else:
            hi = mid
    return lo


def rk2_stable_dt(
    seg_length: float,
    ea: float,
    ba: float,
    mass: float,
    diam: float,
    can: float,
    cat: float,
    kb: float,
    cb: float,
    rho_w: float = RHO_SEA,
    n_segments: int = 20,
) -> float:
    """Largest sub-step of ``lumped_advance`` that is linearly stable for a line.

    Axial modes of the discretised line (fixed ends) are m_ax x'' + (BA/l0) T x' + (EA/l0) T x
    = 0 with m_ax = (m + rho A Ca_t) l0 and T the second-difference matrix, whose eigenvalues
    are lambda_j = 4 sin^2(j pi / 2n); mode j has omega_j^2 = lambda_j EA/(m_ax l0) and
    damping 2 zeta_j omega_j = lambda_j BA/(m_ax l0) (Kelvin-Voigt damping grows with
    frequency); a slack segment keeps the damper only. Every eigenvalue s of these must lie in
    the explicit-midpoint region |1 + hs + (hs)^2/2| <= 1. A node on the seabed is
    m_n x'' + c_b D l0 x' + k_b D l0 x = 0 with m_n = (m + rho A Ca_n) l0, spring explicit
    and damper implicit; its amplification matrix must have spectral radius <= 1. Both limits
    are found by bisection. Transverse (pendulum and string) modes are orders of magnitude
    slower and drag-damped.

    RK2 amplifies every undamped oscillation (|R(iy)|^2 = 1 + y^4/4), so with BA = 0 or
    c_b = 0 no step is stable in the long run and 0 is returned: the axial and seabed damping
    are what make the explicit scheme usable (as in MoorDyn).

    Parameters
    ----------
    seg_length, ea, ba, mass, diam, can, cat
        Segment length [m], EA [N], BA [N s], mass per length [kg/m], diameter [m], added-mass
        coefficients [-].
    kb, cb : float
        Seabed stiffness [Pa/m] and damping [Pa s/m].
    rho_w : float
        [kg/m^3]
    n_segments : int
        Segments per line (sets the discrete axial spectrum).

    Returns
    -------
    float
        Stable step. [s]
    """
    area = 0.25 * math.pi * diam**2
    j = np.arange(1, n_segments)
    lam = 4.0 * np.sin(j * np.pi / (2 * n_segments)) ** 2
    m_ax = (mass + rho_w * area * cat) * seg_length
    k_ax = lam * ea / seg_length
    c_ax = lam * ba / seg_length
    disc = np.sqrt((c_ax**2 - 4.0 * m_ax * k_ax).astype(complex))
    # A slack segment keeps its damper but loses its spring: the real eigenvalues -c/m (the
    # binding ones for zeta > about 0.55) must be stable too.
    s = np.concatenate(
        ((-c_ax + disc) / (2 * m_ax), (-c_ax - disc) / (2 * m_ax), -c_ax / m_ax + 0j)
    )
    if ba <= 0.0:
        return 0.0
    h_axial = _bisect_stable(lambda h: _rk2_ok(h * s))
    m_n = (mass + rho_w * area * can) * seg_length
    w2 = kb * diam * seg_length / m_n
    g = cb * diam * seg_length / m_n
    if w2 == 0.0:
        return h_axial
    if g == 0.0:
        return 0.0
    h_seabed = _bisect_stable(lambda h: _seabed_amplification(h, w2, g) <= 1.0 + 1e-12)
    return min(h_axial, h_seabed)


# --------------------------------------------------------------------------------------------
