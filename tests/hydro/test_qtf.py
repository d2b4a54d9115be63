"""Full difference-frequency QTF of the IEA-15 UMaine semi (WAMIT .12d): reader conventions,
O(N^2) slow-drift loads against Newman's approximation and Pinkster's spectrum.

Data: ../shared/data/iea15-umaine-semi (references.md); skipped if the folder is absent.
"""

from pathlib import Path

import numpy as np
import pytest

from posmoor.environment.spectra import jonswap
from posmoor.environment.waves import WaveComponents, wavenumber
from posmoor.hydro.database import HydroDatabase
from posmoor.hydro.loads import slow_drift_load
from posmoor.hydro.qtf import (
    QTF,
    newman_qtf,
    read_wamit_12d,
    slow_drift_load_qtf,
    slow_drift_spectrum_qtf,
)

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
F12D = DATA / "iea15-umaine-semi" / "IEA-15-240-RWT-UMaineSemi.12d"
RHO, G = 1025.0, 9.81

if not DATA.is_dir():
    pytest.skip(f"shared data folder {DATA} is absent", allow_module_level=True)

DW = 0.005  # uniform grid: the sea repeats after 2 pi / DW, so line spectra are exact
W = np.arange(0.3, 2.0 + 1e-9, DW)


@pytest.fixture(scope="module")
def qtf():
    return read_wamit_12d(F12D)


def _sea(seed: int, hs: float = 8.0, tp: float = 12.0) -> WaveComponents:
    a = np.sqrt(2.0 * jonswap(W, hs, tp) * DW)
    eps = np.random.default_rng(seed).uniform(0, 2 * np.pi, W.size)
    z = np.zeros(W.size)
    return WaveComponents(W, a, eps, z, wavenumber(W), np.full(W.size, DW))


def test_reader_grid_symmetry_and_dimensions(qtf):
    assert qtf.omega.size == 46 and qtf.heading.tolist() == [0.0]
    np.testing.assert_allclose(
        qtf.omega[[0, -1]], 2 * np.pi / np.array([25.133, 2.5133]), rtol=1e-4
    )
    v = qtf.values[:, :, 0]
    np.testing.assert_array_equal(v, np.conj(np.swapaxes(v, 0, 1)))  # Hermitian
    d = np.diagonal(v, axis1=0, axis2=1)
    assert np.all(d.imag == 0)  # mean drift is real ...
    assert qtf.attrs["diagonal_imag_max_rel"] < 1e-5  # ... and was so in the file
    # first file line: T = 25.133 s, surge, Re 0.401132 (x rho g L); pitch Re 44.2218 with the
    # z-up -> z-down sign flip (mode 5, rho g L^2)
    assert v[0, 0, 0].real == pytest.approx(0.401132 * RHO * G, rel=1e-5)
    assert v[0, 0, 4].real == pytest.approx(-44.2218 * RHO * G, rel=1e-5)
    # waves going to +x push the rig to +x in the energetic band
    band = (qtf.omega > 0.5) & (qtf.omega < 1.5)
    assert np.all(qtf.diagonal()[band, 0, 0] > 0)


def test_mean_drift_of_full_qtf_equals_newman(qtf):
    waves = _sea(1)
    t = np.linspace(0.0, 2 * np.pi / DW, 1024, endpoint=False)  # one repetition period
    full = slow_drift_load_qtf(t, waves, qtf)
    # posmoor's Newman (loads.py) from a database whose drift is the diagonal of the same
    # interpolated QTF (bilinear in (omega_m, omega_n), as T is used by the full sum)
    Dw = qtf.at(W)[np.arange(W.size), np.arange(W.size)].real  # (N, 6)
    newman = slow_drift_load(t, waves, _drift_db(Dw))
    expected = (waves.amplitude[:, None] ** 2 * Dw).sum(0)
    for i in (0, 2, 4):
        assert full[:, i].mean() == pytest.approx(expected[i], rel=1e-9)
        assert newman[:, i].mean() == pytest.approx(expected[i], rel=1e-9)


def _drift_db(D: np.ndarray) -> HydroDatabase:
    """A database on the grid W carrying only the mean drift D (N, 6), heading 0."""
    n = W.size
    return HydroDatabase(
        omega=W,
        heading=np.array([0.0]),
        added_mass=np.zeros((n, 6, 6)),
        damping=np.zeros((n, 6, 6)),
        restoring=np.zeros((6, 6)),
        excitation=np.zeros((n, 1, 6), complex),
        drift=D[:, None, :],
    )


def test_newman_qtf_is_the_difference_part_of_posmoor_product_form(qtf):
    waves = _sea(2)
    t = np.linspace(0.0, 2 * np.pi / DW, 1024, endpoint=False)  # one repetition period
    Dw = qtf.at(W)[np.arange(W.size), np.arange(W.size)].real
    qn = QTF(W, np.array([0.0]), newman_qtf(Dw)[:, :, None, :].astype(complex))
    db = _drift_db(Dw)
    a = np.fft.rfft(slow_drift_load(t, waves, db)[:, 0])
    b = np.fft.rfft(slow_drift_load_qtf(t, waves, qn)[:, 0])
    low = np.arange(a.size) * DW < W[0]  # below the sum frequencies 2 omega_min
    np.testing.assert_allclose(a[low], b[low], rtol=1e-8, atol=1e-8 * np.abs(a[low]).max())


def test_line_spectrum_of_the_time_series_and_pinkster_formula(qtf):
    # the Fourier coefficient at mu_k = k d_omega is sum_m 2 a_{m+k} a_m T_{m+k,m}
    # e^{i(eps_{m+k} - eps_m)}; its mean square over random phases is Pinkster's spectrum
    T = qtf.at(W)[:, :, 0]
    ks = np.arange(1, 41)
    waves = _sea(3)
    t = np.linspace(0.0, 2 * np.pi / DW, 1024, endpoint=False)  # one repetition period
    f = np.fft.rfft(slow_drift_load_qtf(t, waves, qtf)[:, 0]) * 2 / t.size
    c = waves.amplitude * np.exp(1j * waves.phase)
    direct = np.array(
        [2 * np.sum(c[k:] * np.conj(c[:-k]) * T[k:, np.arange(W.size - k)].diagonal()) for k in ks]
    )
    np.testing.assert_allclose(f[ks], direct, rtol=1e-8, atol=1e-9 * np.abs(direct).max())
    ms = np.zeros(ks.size)
    n_seeds = 60
    for seed in range(n_seeds):
        w = _sea(100 + seed)
        c = w.amplitude * np.exp(1j * w.phase)
        ms += (
            np.abs(
                [2 * np.sum(c[k:] * np.conj(c[:-k]) * np.diagonal(T[k:, : W.size - k])) for k in ks]
            )
            ** 2
        )
    ms /= n_seeds
    S = jonswap(W, 8.0, 12.0)
    pink = slow_drift_spectrum_qtf(ks * DW, W, S, T)
    # variance of the band: sum |c|^2 / 2 = sum S_F d_mu (std of the average of 60 x 40
    # exponential variables ~ 2 %)
    assert ms.sum() / 2 == pytest.approx(pink.sum() * DW, rel=0.08)


def test_full_qtf_against_newman_spectrum(qtf):
    """Newman equals the full QTF as mu -> 0 and falls behind as mu grows.

    Newman's T_mn = sqrt(D_m D_n) uses only the diagonal. The IEA file's QTF (first-order
    quadratic products plus the second-order potential) departs from it off the diagonal:
    in surge the two spectra agree within 1 % at the lowest difference frequency and within
    15 % at the surge resonance (~0.045 rad/s), but the full QTF carries 2.4 times Newman's
    slow-drift variance up to 0.4 rad/s; in heave and pitch, whose resonances lie at 0.2-0.3
    rad/s, Newman misses most of it. So Newman stays the fast default for the horizontal
    slow drift of a moored rig, not for second-order heave/pitch.
    """
    T = qtf.at(W)
    Tn = newman_qtf(T[np.arange(W.size), np.arange(W.size)].real)
    S = jonswap(W, 8.0, 12.0)
    mu = np.arange(1, 81) * DW
    full = slow_drift_spectrum_qtf(mu, W, S, T[:, :, 0])
    newm = slow_drift_spectrum_qtf(mu, W, S, Tn[:, :, 0])
    assert full[0] / newm[0] == pytest.approx(1.0, abs=0.01)
    k = int(round(0.045 / DW)) - 1
    assert full[k] / newm[k] == pytest.approx(1.0, abs=0.15)
    assert 2.0 < full.sum() / newm.sum() < 3.0
    for i in (2, 4):
        f = slow_drift_spectrum_qtf(mu, W, S, T[:, :, i])
        n = slow_drift_spectrum_qtf(mu, W, S, Tn[:, :, i])
        assert f[0] / n[0] == pytest.approx(1.0, abs=0.01)
        assert f[-1] / n[-1] > 4.0


def test_short_crested_sea_is_refused(qtf):
    w = _sea(4)
    w.direction = np.linspace(0, 0.5, W.size)
    with pytest.raises(ValueError, match="direction"):
        slow_drift_load_qtf(np.zeros(1), w, qtf)


def test_bad_file_is_refused(tmp_path):
    p = tmp_path / "x.12d"
    p.write_text("1 2 3\n")
    with pytest.raises(ValueError, match="9 columns"):
        read_wamit_12d(p)
