"""The time loop's wave tables: the heading cell kept between steps gives the same numbers.

``kernel.prepare_waves_cached`` (the loop's) keeps each component's heading cell and only
interpolates inside it until the rig's yaw leaves it; ``kernel.prepare_waves`` works every
table out afresh. Checked: equal to the bit along a yaw history that crosses cells both ways
and wraps round the circle, with components of several directions; and the Newman and
first-order sums of ``eval_waves`` on those tables against the formula in NumPy.
"""

from __future__ import annotations

import numpy as np

from posmoor.simulation import kernel as K


def _tables(rng, n=40, nh=24):
    headings = np.linspace(0.0, 2.0 * np.pi, nh, endpoint=False)
    direction = np.repeat(rng.uniform(0.0, 2.0 * np.pi, 4), n // 4)  # four directions
    direction[-3:] = rng.uniform(0.0, 2.0 * np.pi, 3)  # and a few of their own
    Xre, Xim, Dr = (rng.normal(size=(n, nh, 6)) for _ in range(3))
    return headings, direction, Xre, Xim, Dr


def test_cached_heading_cells_equal_fresh_tables_along_a_yaw_history():
    rng = np.random.default_rng(3)
    headings, direction, Xre, Xim, Dr = _tables(rng)
    n = direction.size
    wt, fresh = np.zeros((n, K.N_W, 6)), np.zeros((n, K.N_W, 6))
    cell, key = np.zeros((n, K.N_W, 6)), np.full((n, 2), -1, dtype=np.int64)
    # small steps inside cells, jumps across several, and a full turn each way
    psi = np.concatenate(
        [
            np.cumsum(rng.normal(0.0, 0.004, 400)),
            np.linspace(0.0, 2.3 * np.pi, 300),
            np.linspace(2.3 * np.pi, -1.1 * np.pi, 300),
        ]
    )
    kept = 0
    for p in psi:
        before = key.copy()
        K.prepare_waves_cached(p, headings, Xre, Xim, Dr, direction, wt, cell, key)
        K.prepare_waves(p, headings, Xre, Xim, Dr, direction, fresh)
        assert np.array_equal(wt, fresh)
        kept += int(np.all(key == before))
    assert 0 < kept < psi.size  # cells were kept, and left


def test_wave_sums_match_the_formula():
    rng = np.random.default_rng(5)
    headings, direction, Xre, Xim, Dr = _tables(rng)
    n = direction.size
    omega = rng.uniform(0.3, 1.5, n)
    amp = rng.uniform(0.01, 0.3, n)
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    kappa = omega**2 / 9.81
    cosb, sinb = np.cos(direction), np.sin(direction)
    t, x, y, psi = 37.0, 3.0, -2.0, 0.3
    wt = np.zeros((n, K.N_W, 6))
    K.prepare_waves(psi, headings, Xre, Xim, Dr, direction, wt)
    cs = np.zeros((n + 1, 9))
    out1, out2 = np.zeros(6), np.zeros(6)
    K.eval_waves(t, x, y, psi, omega, amp, phase, cosb, sinb, kappa, wt, out1, out2, 0, cs)
    ph = omega * t - kappa * (x * cosb + y * sinb) + phase
    ac, asn = amp * np.cos(ph), amp * np.sin(ph)
    first = (wt[:, K.W_XRE, :] * ac[:, None] - wt[:, K.W_XIM, :] * asn[:, None]).sum(axis=0)
    D = wt[:, K.W_D, :]
    root = np.sqrt(np.abs(D)) * ac[:, None]
    newman = 2.0 * (np.sign(D) * root).sum(axis=0) * root.sum(axis=0)  # thesis eq. 2.10
    scale1, scale2 = np.abs(first).max(), np.abs(newman).max()
    np.testing.assert_allclose(out1, first, rtol=1e-12, atol=1e-12 * scale1)
    np.testing.assert_allclose(out2, newman, rtol=1e-12, atol=1e-12 * scale2)
    # the elevation the loop records from the stage-0 phasors, against the direct sum
    zeta = K.wave_elevation_at(t, x, y, omega, amp, phase, cosb, sinb, kappa)
    assert abs(K._elevation_from_phasors(amp, cs) - zeta) <= 1e-14 * amp.sum()
