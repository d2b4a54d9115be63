"""Fluid-memory fit: against the WAMIT semisub's A(omega), B(omega), Ogilvie's relations,
stability and passivity, and Cummins time-domain RAOs against the frequency-domain RAO.

Data: ../shared/data/mss-wamit-semisub (references.md); skipped if the folder is absent.
"""

from pathlib import Path

import numpy as np
import pytest

from posmoor.hydro.database import load, save
from posmoor.hydro.radiation import (
    DOF,
    RadiationFitError,
    estimate_added_mass_inf,
    fit_radiation,
    retardation_from_damping,
)
from posmoor.hydro.wamit import read_frc, read_wamit

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
SEMI = DATA / "mss-wamit-semisub" / "semisub"

if not DATA.is_dir():
    pytest.skip(f"shared data folder {DATA} is absent", allow_module_level=True)


@pytest.fixture(scope="module")
def db():
    d = read_wamit(SEMI)
    d.radiation = fit_radiation(d)
    return d


def test_fit_reproduces_added_mass_and_damping_within_5_percent(db):
    m = db.radiation
    A = m.added_mass(db.omega)
    B = m.damping(db.omega)
    Ad = 0.5 * (db.added_mass + np.swapaxes(db.added_mass, 1, 2))
    Bd = 0.5 * (db.damping + np.swapaxes(db.damping, 1, 2))
    fitted = {(p.i, p.j) for p in m.pairs}
    # every diagonal term and the two couplings of a semi with two symmetry planes
    assert {(i, i) for i in range(6)} | {(0, 4), (1, 3)} <= fitted
    for i, j in fitted:
        ea = np.abs(A[:, i, j] - Ad[:, i, j]).max() / np.abs(Ad[:, i, j]).max()
        eb = np.abs(B[:, i, j] - Bd[:, i, j]).max() / np.abs(Bd[:, i, j]).max()
        assert ea < 0.05 and eb < 0.05, (DOF[i], DOF[j], ea, eb)


def test_fit_keeps_zero_frequency_added_mass_and_wamit_a_inf(db):
    m = db.radiation
    a0 = m.added_mass(np.array([1e-5]))[0]
    for i in range(6):
        assert a0[i, i] == pytest.approx(db.added_mass_zero[i, i], rel=1e-3)
    # WAMIT's A_inf, symmetrised (A15 and A51 differ by 0.7 % in the file)
    ainf = 0.5 * (db.added_mass_inf + db.added_mass_inf.T)
    np.testing.assert_allclose(m.added_mass_inf, ainf, rtol=1e-12)
    # K(0) = 0: no memory force at zero velocity
    assert np.abs(m.transfer(np.array([1e-9]))).max() < 1e-3 * np.abs(db.damping).max()


def test_fit_is_stable_and_passive(db):
    m = db.radiation
    assert m.max_real_pole() < 0.0
    w = np.geomspace(1e-3, 50.0, 4000)
    K = m.transfer(w)
    for i in range(6):
        assert K[:, i, i].real.min() >= -1e-6 * np.abs(db.damping[:, i, i]).max()
    # the damping matrix of the model (Hermitian part of K) is positive semi-definite up to
    # the grid-enforcement slack (scaled by the diagonal, see passivity_margin)
    assert m.passivity_margin(w) > -1e-3


def test_impulse_response_is_the_cosine_transform_of_its_damping(db):
    # Ogilvie: k(t) = (2/pi) int_0^inf B(omega) cos(omega t) d omega, for the model itself
    m = db.radiation
    t = np.linspace(0.0, 120.0, 61)
    w = np.linspace(0.0, 50.0, 100001)
    Bm = m.damping(w[1:])
    Bm = np.concatenate([np.zeros((1, 6, 6)), Bm])
    for i, j in [(2, 2), (3, 3), (4, 4), (0, 0), (0, 4)]:
        k_cos = (2 / np.pi) * np.trapezoid(Bm[:, i, j][None, :] * np.cos(np.outer(t, w)), w, axis=1)
        k_ss = m.impulse(t)[:, i, j]
        assert np.abs(k_ss - k_cos).max() < 0.01 * np.abs(k_ss).max(), (i, j)


def test_impulse_response_matches_retardation_from_wamit_damping(db):
    # Heave, roll and pitch damping fall to small values inside the band, so the truncated
    # transform of the data is the retardation function; surge, sway and yaw B are still
    # 20-40 % of their peak at 1.4 rad/s and the truncation alone distorts their k(t).
    t = np.linspace(0.0, 100.0, 201)
    k_data = retardation_from_damping(db, t)
    k_fit = db.radiation.impulse(t)
    for i in (2, 3, 4):
        err = np.abs(k_fit[:, i, i] - k_data[:, i, i]).max() / np.abs(k_data[:, i, i]).max()
        assert err < 0.07, (DOF[i], err)


def test_a_inf_estimated_by_the_joint_fit_agrees_with_wamit(db):
    est = estimate_added_mass_inf(db)
    np.testing.assert_allclose(np.diag(est), np.diag(db.added_mass_inf), rtol=0.06)


def test_model_is_stored_with_the_database(db, tmp_path):
    save(db, tmp_path / "semi.nc")
    back = load(tmp_path / "semi.nc")
    assert back.radiation is not None
    w = np.linspace(0.05, 2.0, 50)
    np.testing.assert_allclose(back.radiation.transfer(w), db.radiation.transfer(w), rtol=1e-12)
    np.testing.assert_array_equal(back.radiation.added_mass_inf, db.radiation.added_mass_inf)


@pytest.mark.parametrize(
    "kwargs, field",
    [({"tol": 0.0}, "tol"), ({"max_order": 1}, "max_order"), ({"omega_max": 0.1}, "omega_max")],
)
def test_bad_options_are_refused_by_name(db, kwargs, field):
    with pytest.raises(RadiationFitError, match=field):
        fit_radiation(db, **kwargs)


@pytest.mark.slow
def test_cummins_rao_matches_frequency_domain_rao(db):
    from posmoor.analysis.rao import rao
    from posmoor.hydro.cummins import harmonic_fit, simulate_free_floating

    frc = read_frc(SEMI.with_suffix(".frc"))
    M = frc["mass"]
    Bx = frc["damping"].copy()  # MSS's roll viscous damping (about 5 % of critical)
    for i in (2, 4):  # heave and pitch: 5 % of critical, same in both models
        Bx[i, i] = 0.1 * np.sqrt((M[i, i] + db.added_mass_zero[i, i]) * db.restoring[i, i])
    # the tabulated frequencies from the roll/pitch resonance (~40 s) past heave (~22 s)
    w = db.omega[(db.omega > 0.1) & (db.omega < 0.75)]
    amp = np.full(w.size, 0.5)
    phase = np.random.default_rng(7).uniform(0, 2 * np.pi, w.size)
    err = {}
    for heading, dofs in ((np.pi, (2, 4)), (np.pi / 2, (3,))):
        r_fd = rao(db, M, w, heading, damping_extra=Bx)
        for memory in (True, False):
            r = simulate_free_floating(
                db, M, w, amp, phase, heading, 4000.0, 0.1, memory=memory, damping_extra=Bx
            )
            keep = r.t > 1500.0  # transients gone (> 10 decay times)
            r_td = harmonic_fit(r.t[keep], r.eta[keep], w) / (amp * np.exp(1j * phase))[:, None]
            for i in dofs:
                err[memory, i] = np.abs(r_td[:, i] - r_fd[:, i]) / np.abs(r_fd[:, i])
    for i in (2, 3, 4):
        assert err[True, i].max() < 0.05, (DOF[i], err[True, i])
        # the constant (low-frequency) added-mass plant is off by more than 10 % in the
        # wave-frequency band, where A(omega) and B(omega) differ most from A(0)
        assert err[False, i].max() > 0.10, (DOF[i], err[False, i])


def test_cli_fit_radiation_writes_the_fit_and_refuses_bad_tol(tmp_path):
    from typer.testing import CliRunner

    from posmoor.cli.app import app

    out = tmp_path / "semi.nc"
    r = CliRunner().invoke(app, ["hydro", "fit-radiation", str(SEMI), "-o", str(out)])
    assert r.exit_code == 0, r.output
    back = load(out)
    assert back.radiation is not None and back.radiation.max_real_pole() < 0
    r = CliRunner().invoke(app, ["hydro", "fit-radiation", str(SEMI), "-o", str(out), "--tol", "2"])
    assert r.exit_code == 2 and "tol = 2.0" in r.output


def test_fit_without_wamit_a_inf_estimates_it_and_still_fits(db):
    import dataclasses

    d = dataclasses.replace(db, added_mass_inf=None, radiation=None)
    m = fit_radiation(d)
    assert m.attrs["added_mass_inf_source"].startswith("estimated")
    np.testing.assert_allclose(np.diag(m.added_mass_inf), np.diag(db.added_mass_inf), rtol=0.06)
    assert max(max(p.error_A, p.error_B) for p in m.pairs) < 0.05
    assert m.max_real_pole() < 0


def test_froude_scaling_carries_the_fit(db):
    from posmoor.vessel.scaling import scale_hydro

    lam = 0.01  # full -> 1:100 model in fresh water
    small = scale_hydro(db, lam, 1000.0)
    m, m1 = db.radiation, small.radiation
    w = db.omega
    # scaled model against the scaled data, as the full-scale model against its data
    ws = w / np.sqrt(lam)
    for k in (2, 3, 4):
        b = small.damping[:, k, k]
        np.testing.assert_allclose(m1.damping(ws)[:, k, k], b, rtol=0, atol=0.05 * np.abs(b).max())
    e = (1000.0 / db.rho) * lam**2.5
    np.testing.assert_allclose(
        m1.transfer(w / np.sqrt(lam))[:, 2, 2], e * m.transfer(w)[:, 2, 2], rtol=1e-10
    )
    np.testing.assert_allclose(m1.added_mass_inf[2, 2], small.added_mass_inf[2, 2], rtol=1e-12)
