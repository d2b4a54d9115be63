"""Slow drift from the full difference-frequency QTF inside the plant's RK4 loop (opt-in).

``waves.slow_drift: full-qtf`` replaces Newman's O(N) product (:func:`posmoor.simulation.
kernel.eval_waves`) by the O(N^2) pair sum of the long-crested sea (Pinkster 1980; WAMIT User
Manual ch. 15), evaluated at every RK4 stage at the rig's position and relative heading:

``F_i = Re sum_m sum_n a_m a_n T_i(omega_m, omega_n) e^{i (phi_m - phi_n)}``

with phi_k = omega_k t - kappa_k (x cos beta + y sin beta) + eps_k, the phase the first-order
and Newman loads use. In the real form, with C_m = a_m cos phi_m and S_m = a_m sin phi_m and T
Hermitian (Re T symmetric, Im T antisymmetric),

``F_i = sum_m Re T_mm (C_m^2 + S_m^2)
       + 2 sum_{m<n} [Re T_mn (C_m C_n + S_m S_n) - Im T_mn (S_m C_n - C_m S_n)]``,

half the pairs of the complex form and no complex arithmetic. The QTF is interpolated onto the
components once, at build time (:func:`qtf_arrays`, the bilinear rule of
:meth:`posmoor.hydro.qtf.QTF.at`, at every tabulated heading); per step it is linear in the
relative heading between tabulated headings (constant with one heading). Written by hand
because the sum must run inside the compiled loop, between RK4 stages, without allocating.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray

Array = NDArray[np.float64]


def qtf_arrays(qtf, omega: Array) -> tuple[Array, Array, Array]:
    """The kernel's tables of a :class:`~posmoor.hydro.qtf.QTF` at the components' frequencies.

    Parameters
    ----------
    qtf : posmoor.hydro.qtf.QTF
        Difference-frequency QTF in posmoor's frame. [N/m^2, N/m]
    omega : (N,) array
        Component frequencies, all inside the QTF's band. [rad/s]

    Returns
    -------
    head : (nb,) array
        Tabulated relative headings, increasing. [rad]
    tre, tim : (nb, N, N, 6) arrays
        Real and imaginary parts of T(omega_m, omega_n) at each heading. [N/m^2, N/m]
    """
    w = np.asarray(omega, float)
    t = np.stack([qtf.at(w, float(h)) for h in qtf.heading])  # (nb, N, N, 6)
    c = np.ascontiguousarray
    return c(qtf.heading, dtype=float), c(t.real), c(t.imag)


def empty_arrays() -> tuple[Array, Array, Array, Array]:
    """Zero-size (head, tre, tim, scratch) of a plant without a full QTF (Newman's slow drift)."""
    e4 = np.zeros((0, 0, 0, 6))
    return np.zeros(0), e4, e4.copy(), np.zeros((2, 6))


@njit(cache=True)
def _heading_weight(head, b):
    """(j0, j1, weight of j1) of relative heading b [rad] on the increasing grid ``head``,
    clamped at its ends (the build checked that the sea starts inside it)."""
    nb = head.size
    if nb == 1:
        return 0, 0, 0.0
    two_pi = 2.0 * np.pi
    b = head[0] + (b - head[0]) % two_pi
    if b >= head[nb - 1]:
        # beyond the last heading: closer to it, or to the first one a turn further
        if b - head[nb - 1] <= head[0] + two_pi - b:
            return nb - 1, nb - 1, 0.0
        return 0, 0, 0.0
    j = 0
    while head[j + 1] <= b:
        j += 1
    return j, j + 1, (b - head[j]) / (head[j + 1] - head[j])


@njit(cache=True)
def qtf_mean(amp, beta, psi, head, tre):
    """Mean of the full-QTF load, ``sum_m a_m^2 Re T_mm`` at relative heading beta - psi.
    [N, N m] (6,)"""
    j0, j1, wgt = _heading_weight(head, beta - psi)
    out = np.zeros(6)
    for m in range(amp.size):
        a2 = amp[m] * amp[m]
        for i in range(6):
            out[i] += a2 * ((1.0 - wgt) * tre[j0, m, m, i] + wgt * tre[j1, m, m, i])
    return out


@njit(cache=True)
def _pair_sum(tre, tim, j, wgt, cs, amp, acc, mean):
    """Add wgt times the real-form pair sum (module docstring) of table j to ``acc`` (6,) and
    wgt times its mean to ``mean`` (6,); C_m, S_m in ``cs[:, 0:2]``."""
    n = amp.size
    for m in range(n):
        cm = cs[m, 0]
        sm = cs[m, 1]
        tr = tre[j, m]
        ti = tim[j, m]
        a2 = wgt * amp[m] * amp[m]
        h = 0.5 * (cm * cm + sm * sm)
        g0 = h * tr[m, 0]
        g1 = h * tr[m, 1]
        g2 = h * tr[m, 2]
        g3 = h * tr[m, 3]
        g4 = h * tr[m, 4]
        g5 = h * tr[m, 5]
        for i in range(6):
            mean[i] += a2 * tr[m, i]
        for q in range(m + 1, n):
            cq = cs[q, 0]
            sq = cs[q, 1]
            cc = cm * cq + sm * sq
            ss = sm * cq - cm * sq
            g0 += tr[q, 0] * cc - ti[q, 0] * ss
            g1 += tr[q, 1] * cc - ti[q, 1] * ss
            g2 += tr[q, 2] * cc - ti[q, 2] * ss
            g3 += tr[q, 3] * cc - ti[q, 3] * ss
            g4 += tr[q, 4] * cc - ti[q, 4] * ss
            g5 += tr[q, 5] * cc - ti[q, 5] * ss
        w2 = 2.0 * wgt
        acc[0] += w2 * g0
        acc[1] += w2 * g1
        acc[2] += w2 * g2
        acc[3] += w2 * g3
        acc[4] += w2 * g4
        acc[5] += w2 * g5


@njit(cache=True)
def slow_drift_qtf(
    t, x, y, psi, omega, amp, phase, cosb, sinb, kappa, head, tre, tim, cs, r, tw1, tw2
):
    """Full-QTF slow drift into ``tw2`` (6,) [N, N m], body axes, with the start-up ramp.

    Parameters
    ----------
    t : float
        Time. [s]
    x, y, psi : float
        NED position of CO [m] and heading [rad] at this RK4 stage.
    omega, amp, phase, cosb, sinb, kappa : (N,) arrays
        The wave components (:class:`~posmoor.simulation.kernel.PlantData`).
    head, tre, tim : arrays
        :func:`qtf_arrays`.
    cs : (N + 2, 6) array
        Scratch: C_m, S_m in columns 0, 1; the sum and its mean in rows N, N + 1.
    r : float
        Ramp factor in [0, 1] (1 after the ramp): ``tw1 *= r`` and ``tw2 = mean + r (F -
        mean)``, the treatment :func:`~posmoor.simulation.kernel._ramp_waves` gives Newman's.
    tw1, tw2 : (6,) arrays
        First-order load (scaled by the ramp) and the slow drift (written).
    """
    n = omega.size
    for k in range(n):
        ph = omega[k] * t - kappa[k] * (x * cosb[k] + y * sinb[k]) + phase[k]
        cs[k, 0] = amp[k] * np.cos(ph)
        cs[k, 1] = amp[k] * np.sin(ph)
    acc = cs[n]
    mean = cs[n + 1]
    acc[:] = 0.0
    mean[:] = 0.0
    # one direction (long-crested, checked at build): the relative heading of component 0
    j0, j1, wgt = _heading_weight(head, np.arctan2(sinb[0], cosb[0]) - psi)
    if j1 == j0 or wgt == 0.0:
        _pair_sum(tre, tim, j0, 1.0, cs, amp, acc, mean)
    else:  # the sum is linear in T: interpolating the loads is interpolating the QTF
        _pair_sum(tre, tim, j0, 1.0 - wgt, cs, amp, acc, mean)
        _pair_sum(tre, tim, j1, wgt, cs, amp, acc, mean)
    if r < 1.0:
        for i in range(6):
            tw1[i] *= r
            tw2[i] = mean[i] + r * (acc[i] - mean[i])
    else:
        for i in range(6):
            tw2[i] = acc[i]
