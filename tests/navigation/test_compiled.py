"""The compiled observer steps against the reference Python of thesis eq. 3.1 (npo_rhs)."""

import numpy as np
import pytest

from posmoor.navigation import ControlPlantModel, ObserverConfig, resolve_passive_gains
from posmoor.navigation.model import (
    npo_angle_columns,
    npo_arrays,
    npo_predict,
    npo_rhs,
    npo_step,
    rk4_step,
    wrap_angle,
)
from posmoor.simulation.engine import build_plant
from tests.navigation.helpers import linear_default

SCALE = np.r_[[1.0] * 12, 10, 10, 1, 0.05, 0.05, 3.0, [1e6] * 6, 0.5, 0.5, 0.1, 0.01, 0.01, 0.01]


@pytest.fixture(scope="module")
def setup():
    sc = linear_default()
    model = ControlPlantModel.from_plant(build_plant(sc.model_copy(update={"duration": 10.0}), 10))
    g = resolve_passive_gains(ObserverConfig(), sc, model)
    Minv = np.linalg.inv(model.M)
    mats, vecs = npo_arrays(g, model, Minv)
    return g, model, Minv, mats, vecs


def test_npo_step_is_the_rk4_step_of_eq_3_1_with_dropouts_and_yaw_wrap(setup):
    g, m, Minv, mats, vecs = setup
    rng = np.random.default_rng(3)
    work, out = np.empty((6, 30)), np.empty(30)
    Aw, K1 = np.ascontiguousarray(g.Aw), np.ascontiguousarray(g.K1)
    for k in range(300):
        x = rng.normal(size=30) * SCALE
        y = x[12:18] + rng.normal(size=6)
        y[5] = rng.uniform(-4.0, 4.0)  # yaw innovations on both sides of +-pi
        if k % 3 == 0:
            y[rng.integers(0, 6, 2)] = np.nan  # DOFs without a fix
        tau = rng.normal(size=6) * 1e6
        have = np.isfinite(y)
        ref = rk4_step(
            npo_rhs, x, 0.4, np.where(have, y, 0.0), have.astype(float), tau, g, m, Minv, g.Aw
        )
        ref[17] = wrap_angle(ref[17])
        xc = x.copy()
        npo_step(xc, y, tau, 0.4, Aw, K1, mats, vecs, work, out)
        np.testing.assert_array_equal(out, np.r_[x[12:18], x[24:30], x[24:30], x[18:24], x[6:12]])
        np.testing.assert_allclose(xc, ref, rtol=1e-12, atol=1e-13 * SCALE.max())
        assert -np.pi <= xc[17] < np.pi


def test_ekf_prediction_and_angle_jacobian_match_npo_rhs(setup):
    g, m, Minv, mats, vecs = setup
    rng = np.random.default_rng(4)
    work, cols = np.empty((6, 30)), np.empty((3, 30))
    Aw, K1 = np.ascontiguousarray(g.Aw), np.ascontiguousarray(g.K1)
    z = np.zeros(6)
    for _ in range(50):
        x = rng.normal(size=30) * SCALE
        tau = rng.normal(size=6) * 1e6
        ref = rk4_step(npo_rhs, x, 0.4, z, z, tau, g, m, Minv, g.Aw)  # no injection, no wrap
        xc = x.copy()
        npo_predict(xc, tau, 0.4, Aw, K1, mats, vecs, work)
        np.testing.assert_allclose(xc, ref, rtol=1e-12, atol=1e-13 * SCALE.max())
        npo_angle_columns(x, Aw, K1, mats, vecs, 1e-6, work, cols)
        for j in range(3):
            xp, xm = x.copy(), x.copy()
            xp[15 + j] += 1e-6
            xm[15 + j] -= 1e-6
            d = npo_rhs(xp, z, z, z, g, m, Minv, g.Aw) - npo_rhs(xm, z, z, z, g, m, Minv, g.Aw)
            # a difference quotient: rounding of f (~1e-16 |f|) divided by the 2e-6 step
            f_scale = np.abs(npo_rhs(x, z, z, z, g, m, Minv, g.Aw)) + 1.0
            assert np.all(np.abs(cols[j] - d / 2e-6) <= 1e-8 * f_scale)
