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
    n_out = n_steps // stride + 1
    out_x = np.full((n_out, 12), np.nan)
    x = np.array(x0, dtype=float)
    data = K.pack(
        mats=mats,
        MA_sym=0.5 * (M_A + M_A.T),
        sc=np.zeros(K.N_SC),
        wind_half=np.zeros(2 * n_steps + 3),
        bound=np.full(12, np.inf),
        ml=K.mooring_lines(None),
        out_x=out_x,
        out_loads=np.zeros((n_out, K.N_LOADS, 6)),
        out_zeta=np.zeros(n_out),
    )
    status = K.integrate(x, 0.0, 0, n_steps, dt, stride, data)
    assert status == -1
    if n_steps % stride == 0:
        out_x[-1] = x
    return np.arange(n_out) * dt * stride, out_x
