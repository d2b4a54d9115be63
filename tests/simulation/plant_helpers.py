"""Drive the compiled plant kernel directly, with no environment (for numerical checks)."""

import numpy as np

from posmoor.simulation import kernel as K


def free_integrate(M_RB, M_A, D_L, D_Q, G, x0, dt, n_steps, G_mo=None, stride=1):
    """Integrate the unforced plant; returns (t, states (n_out, 12))."""
    mats = np.zeros((K.N_MATS, 6, 6))
    mats[K.I_MINV] = np.linalg.inv(M_RB + M_A)
    mats[K.I_MRB] = M_RB
    mats[K.I_MA] = M_A
    mats[K.I_DL] = D_L
    mats[K.I_DQ] = D_Q
    mats[K.I_G] = G
    if G_mo is not None:
        mats[K.I_GMO] = G_mo
    sc = np.zeros(K.N_SC)
    z = np.zeros(0)
    e3 = np.zeros((0, 1, 6))
    n_out = n_steps // stride + 1
    out_x = np.full((n_out, 12), np.nan)
    out_l = np.zeros((n_out, K.N_LOADS, 6))
    out_z = np.zeros(n_out)
    x = np.array(x0, dtype=float)
    status = K.integrate(
        x,
        0.0,
        0,
        n_steps,
        dt,
        stride,
        np.zeros(2 * n_steps + 3),
        mats,
        0.5 * (M_A + M_A.T),
        sc,
        z,
        z,
        z,
        z,
        z,
        z,
        z,
        np.zeros(1),
        e3,
        e3,
        e3,
        np.array([0.0, 2 * np.pi]),
        np.zeros((6, 2)),
        np.zeros(6),
        out_x,
        out_l,
        out_z,
        np.full(12, np.inf),
        K.mooring_lines(None),
        np.zeros((n_out, 0, 2)),
        np.zeros(2),
    )
    assert status == -1
    if n_steps % stride == 0:
        out_x[-1] = x
    return np.arange(n_out) * dt * stride, out_x
