"""Frequency-domain RAOs, response spectra and the H1 estimator: against closed forms, the
moored natural periods and a known linear filter."""

import numpy as np
import pytest
from scipy import signal

from posmoor.analysis.rao import h1_estimate, rao, response_spectrum_from_rao
from posmoor.hydro.database import HydroDatabase
from posmoor.simulation.rao import scenario_rao


def _one_dof_db(m_a: float, b: float, c: float, x: float) -> HydroDatabase:
    w = np.linspace(0.05, 2.0, 40)
    A = np.zeros((w.size, 6, 6))
    B = np.zeros((w.size, 6, 6))
    A[:, 2, 2], B[:, 2, 2] = m_a, b
    C = np.eye(6)  # unit stiffness elsewhere keeps the matrix regular
    C[2, 2] = c
    X = np.zeros((w.size, 1, 6), complex)
    X[:, 0, 2] = x
    return HydroDatabase(w, np.array([0.0]), A, B, C, X)


def test_rao_is_the_mass_spring_damper_closed_form():
    m, ma, b, c, x = 5e7, 3e7, 2e6, 1e7, 1e7
    db = _one_dof_db(ma, b, c, x)
    w = np.linspace(0.1, 1.5, 30)
    r = rao(db, np.diag([m] * 6), w, 0.0)[:, 2]
    np.testing.assert_allclose(r, x / (-(w**2) * (m + ma) + 1j * w * b + c), rtol=1e-12)
    S = np.ones(w.size)
    np.testing.assert_allclose(response_spectrum_from_rao(r[:, None], S)[:, 0], np.abs(r) ** 2)


def test_h1_recovers_a_known_filter_with_output_noise():
    rng = np.random.default_rng(0)
    dt = 0.1
    n = 2**16
    t = np.arange(n) * dt
    x = rng.standard_normal(n)
    wn, z = 2 * np.pi / 8.0, 0.1  # 8 s resonance, 10 % damping
    sysc = signal.lti([wn**2], [1, 2 * z * wn, wn**2])
    sysd = sysc.to_discrete(dt, method="bilinear")
    y = signal.dlsim(sysd, x)[1][:, 0]
    y_noisy = y + 0.1 * np.std(y) * rng.standard_normal(n)
    w, H, coh = h1_estimate(t, x, y_noisy, nperseg=4096)
    band = (w > 0.2) & (w < 1.5)
    # bilinear warping: the discrete filter's true response at these frequencies
    _, Hd = signal.freqz(sysd.num, sysd.den, worN=w[band] * dt)
    np.testing.assert_allclose(np.abs(H[band]), np.abs(Hd), rtol=0.05)
    np.testing.assert_allclose(np.angle(H[band] / Hd), 0.0, atol=0.05)
    assert coh[band].min() > 0.8 and coh[band].max() <= 1.0
    # without output noise the coherence is one but for window leakage at the resonance
    _, _, coh0 = h1_estimate(t, x, y, nperseg=4096)
    assert coh0[band].min() > 0.98 and np.median(coh0[band]) > 0.999


@pytest.fixture(scope="module")
def default_rao():
    from posmoor.scenario.loader import load_scenario

    sc = load_scenario("default")
    return sc, scenario_rao(sc, added_mass="vessel")


def test_default_scenario_rao_limits_and_moored_period(default_rao):
    from posmoor.simulation.engine import resolve_vessel_and_database
    from posmoor.simulation.stability import analyse_scenario

    sc, ds = default_rao
    vessel, db = resolve_vessel_and_database(sc)
    _, model = analyse_scenario(sc)
    # heave follows the wave at low frequency, softened by the mooring's vertical stiffness
    g33, gm33 = vessel.G[2, 2], model.G_mo[2, 2]
    x3 = abs(db.excitation_at(ds.omega.values[:1], np.pi)[0, 2])
    assert ds["rao"].sel(dof="heave").values[0] == pytest.approx(x3 / (g33 + gm33), rel=0.02)
    # moored surge resonance at 2 pi sqrt((M11 + MA11) / G_mo11)
    w = ds.omega.values
    k = int(ds["rao"].sel(dof="surge").values.argmax())
    t_n = 2 * np.pi * np.sqrt((vessel.M_RB[0, 0] + vessel.M_A[0, 0]) / model.G_mo[0, 0])
    assert 2 * np.pi / w[k] == pytest.approx(t_n, rel=0.03)
    # head sea: no sway, roll or yaw
    for d in ("sway", "roll", "yaw"):
        assert ds["significant_response"].sel(dof=d) < 1e-10
    # significant response = 4 sqrt(m0) of |RAO|^2 S
    m0 = np.trapezoid(ds["rao"].sel(dof="heave").values ** 2 * ds["wave_spectrum"].values, w)
    assert float(ds["significant_response"].sel(dof="heave")) == pytest.approx(4 * np.sqrt(m0))


def test_controller_impedance_is_the_closed_loop_pid_and_rpd(default_rao):
    import dataclasses

    from posmoor.control.impedance import controller_impedance
    from posmoor.simulation.stability import analyse_scenario

    sc, ds0 = default_rao
    _, model = analyse_scenario(sc)
    m = dataclasses.replace(model, K_acc=None)
    cl = m.build()
    w = 1e3  # Ki / (i w) negligible
    Z = controller_impedance(m, [w])[0]
    # thesis eq. 3.30: the controller's stiffness and damping in G_total and D_total
    Kt = m.G + m.G_mo
    Dt = m.D_L + m.D_mo
    scale_g = np.abs(cl.G_total).max()
    scale_d = np.abs(cl.D_total).max()
    np.testing.assert_allclose(Z.real, cl.G_total - Kt, atol=1e-9 * scale_g)
    np.testing.assert_allclose(Z.imag / w, cl.D_total - Dt, atol=1e-5 * scale_d)
    # the integrator pins the mean position: the controlled surge RAO vanishes as omega -> 0
    ds = scenario_rao(sc, controller=True, added_mass="vessel")
    r0 = ds["rao"].sel(dof="surge").values[0]
    assert r0 < 0.3 * ds0["rao"].sel(dof="surge").values[0]


def test_bad_added_mass_option_is_refused(default_rao):
    sc, _ = default_rao
    with pytest.raises(ValueError, match="added_mass"):
        scenario_rao(sc, added_mass="both")


def test_cli_rao_writes_dataset_and_plot(tmp_path):
    import xarray as xr
    from typer.testing import CliRunner

    from posmoor.cli.app import app

    r = CliRunner().invoke(app, ["rao", "default", "-o", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "rao.png").stat().st_size > 1000
    with xr.open_dataset(tmp_path / "rao.nc", engine="h5netcdf") as ds:
        assert float(ds["significant_response"].sel(dof="heave")) > 0
    r = CliRunner().invoke(app, ["rao", "default", "-o", str(tmp_path), "--added-mass", "x"])
    assert r.exit_code == 2 and "added_mass" in r.output
