"""Sea-state estimation: RAOs against their quasi-static limit, Hs/Tp/direction from motions
of synthetic seas (linear superposition) and of a posmoor time-domain run, and from a radar."""

import math

import numpy as np
import pytest

from posmoor.environment.spectra import jonswap
from posmoor.environment.waves import realise_waves
from posmoor.hydro import load_database
from posmoor.supervision.config import SeaStateConfig
from posmoor.supervision.seastate import (
    SeaStateEstimator,
    elevation_spectrum,
    linear_response,
    motion_rao,
)
from posmoor.vessel.io import load_vessel

HS, TP = 6.0, 11.0  # [m], [s]
DIRECTION = math.radians(200.0)  # going to, clockwise from North
PSI = math.radians(30.0)  # rig heading: relative heading 170 deg, near head sea


@pytest.fixture(scope="module")
def rig():
    v = load_vessel("cyberrig1")
    db = load_database(v.hydro)
    return v, db, motion_rao(v, db, omega=np.linspace(0.03, 2.5, 989))


@pytest.fixture(scope="module")
def estimator(rig):
    return SeaStateEstimator(SeaStateConfig(window=1800.0), rig[2])


def _sea(seed, n=400, spreading=None):
    spec = lambda w: jonswap(w, HS, TP)
    return realise_waves(spec, n, 0.2, 2.0, DIRECTION, np.random.default_rng(seed), spreading)


def test_heave_rao_tends_to_one_in_long_waves(rig):
    # omega -> 0: the rig follows the surface, heave = X3/C33 = rho g A_wp / C33 = 1
    _, _, rao = rig
    assert abs(rao.H[0, 0, 2]) == pytest.approx(1.0, abs=0.03)
    # and the rig filters short waves out: heave RAO below 1 % at 2 rad/s
    assert abs(rao.at(np.array([2.0]), math.pi)[0, 2]) < 0.01


def test_hs_tp_direction_from_motions_of_synthetic_seas(rig, estimator):
    t = np.arange(0.0, 1800.0, 1.0)
    est = []
    for seed in range(6):
        y = linear_response(rig[2], _sea(seed), PSI, t)
        est.append(estimator.estimate_window(y, np.full(t.size, PSI)))
    est = np.array(est)
    # stated tolerance (30-min window, heave/roll/pitch): Hs each within 20 %, mean within
    # 5 %; Tp within 10 %; direction within 3 deg (measured spread: Hs ~7 %, Tp ~1.5 %)
    assert np.all(np.abs(est[:, 0] / HS - 1.0) < 0.20)
    assert abs(est[:, 0].mean() / HS - 1.0) < 0.05
    assert np.all(np.abs(est[:, 1] / TP - 1.0) < 0.10)
    err = np.degrees(np.angle(np.exp(1j * (est[:, 2] - DIRECTION))))
    assert np.all(np.abs(err) < 3.0)


def test_wave_radar_gives_hs_and_tp_and_motions_the_direction(rig, estimator):
    t = np.arange(0.0, 1800.0, 1.0)
    sea = _sea(1)
    zeta = sea.elevation(t)
    hs_realised = 4.0 * math.sqrt(0.5 * np.sum(sea.amplitude**2))
    y = linear_response(rig[2], sea, PSI, t)
    hs, tp, d, _ = estimator.estimate_window(y, np.full(t.size, PSI), zeta)
    assert hs == pytest.approx(hs_realised, rel=0.08)
    assert tp == pytest.approx(TP, rel=0.05)
    assert abs(math.degrees(np.angle(np.exp(1j * (d - DIRECTION))))) < 3.0
    # the radar's own Hm0 is the direct 4 sqrt(m0) of the record
    assert elevation_spectrum(zeta, 1.0, 200.0, 0.3)[2] == pytest.approx(hs, rel=1e-12)


def test_short_crested_sea_with_a_spread_model(rig):
    est = SeaStateEstimator(SeaStateConfig(window=1800.0, spreading_s=8.0), rig[2])
    t = np.arange(0.0, 1800.0, 1.0)
    r = []
    for seed in range(3):
        y = linear_response(rig[2], _sea(seed, spreading=8.0), PSI, t)
        r.append(est.estimate_window(y, np.full(t.size, PSI)))
    r = np.array(r)
    assert abs(r[:, 0].mean() / HS - 1.0) < 0.15
    err = np.degrees(np.angle(np.exp(1j * (r[:, 2] - DIRECTION))))
    assert np.all(np.abs(err) < 10.0)


def test_windowed_step_latency_and_heading_conversion(rig):
    cfg = SeaStateConfig(window=1200.0, update_interval=300.0, sample_time=1.0)
    est = SeaStateEstimator(cfg, rig[2])
    t = np.arange(0.0, 1800.0, 1.0)
    y = linear_response(rig[2], _sea(2), PSI, t)
    eta = np.zeros((t.size, 6))
    eta[:, 2:5] = y
    times = []
    for k, tk in enumerate(t):
        e = est.step(tk, eta[k], PSI)
        if k < 1199:
            assert np.all(np.isnan(e))  # no estimate before one full window
        if est.t_estimate == tk:
            times.append(tk)
    assert times == [1199.0, 1499.0, 1799.0]  # then every update_interval
    err = math.degrees(np.angle(np.exp(1j * (est.estimate[2] - DIRECTION))))
    assert abs(err) < 3.0 and est.estimate[0] == pytest.approx(HS, rel=0.2)


@pytest.mark.slow
def test_hs_from_the_motions_of_a_posmoor_time_domain_run(rig):
    """Independent of the estimator's linear model: the 6-DOF plant with quadratic damping,
    catenaries, slow drift, wind and current (the default scenario, Hs 6 m Tp 11 s)."""
    import posmoor

    sc = posmoor.load_scenario("default", ["waves.hs=6", "waves.tp=11", "waves.gamma=null"])
    ds = posmoor.simulate(sc, duration=2000.0, seed=3).dataset
    keep = ds.time.values >= 200.0
    eta = ds.eta.values[keep][::5]  # output every 0.4 s -> 2 s samples
    zeta = ds.wave_elevation.values[keep][::5]
    est = SeaStateEstimator(SeaStateConfig(window=1800.0, sample_time=2.0), rig[2])
    n = est.nbuf
    hs, tp, d, _ = est.estimate_window(eta[:n, 2:5], eta[:n, 5])
    hs_radar = elevation_spectrum(zeta[:n], 2.0, 200.0, 0.3)[2]
    assert hs == pytest.approx(6.0, rel=0.10)
    assert hs == pytest.approx(hs_radar, rel=0.10)
    assert tp == pytest.approx(11.0, rel=0.10)
    assert abs(math.degrees(np.angle(np.exp(1j * (d - math.pi))))) < 5.0  # going south


def test_cross_spectra_match_scipy_csd(estimator):
    from scipy.signal import csd

    rng = np.random.default_rng(0)
    y = rng.standard_normal((1800, 3)).cumsum(axis=0) * 0.01 + rng.standard_normal((1800, 3))
    P = estimator.measured_cross_spectra(y)
    for i in range(3):
        for j in range(3):
            _, p = csd(y[:, i], y[:, j], fs=1.0, nperseg=estimator.nseg, detrend="linear")
            ref = p[estimator.band] / (2.0 * np.pi)
            assert np.allclose(P[:, i, j], ref, rtol=1e-10, atol=1e-14 * np.abs(ref).max())


def _weighted(est, P, Wm=None):
    """The fit's weights (or Wm) and weighted spectra (SeaStateEstimator.fit), full and
    packed."""
    if Wm is None:
        scale = 1.0 / np.sqrt(np.maximum(np.einsum("fii->i", P).real, 1e-300))
        Wm = scale[:, None] * scale[None, :]
    Pw = P * Wm
    return Wm, Pw, float(np.sum(np.abs(Pw) ** 2)), est._pack(Wm * (1.0 + 1.0j)), est._pack(Pw)


def _numpy_misfit(est, tp, g, beta, Wm, Pw, norm):
    """Best Hs^2 and misfit of the numpy model (the definition, no compiled kernel)."""
    G = est._model(tp, g, beta) * Wm
    a = max(float(np.sum((np.conj(G) * Pw).real)) / float(np.sum(np.abs(G) ** 2)), 0.0)
    return a, float(np.sum(np.abs(Pw - a * G) ** 2)) / norm


def _window(rig, seed, hs=HS, tp=TP):
    t = np.arange(0.0, 1800.0, 1.0)
    sea = realise_waves(
        lambda w: jonswap(w, hs, tp), 400, 0.2, 2.0, DIRECTION, np.random.default_rng(seed)
    )
    return linear_response(rig[2], sea, PSI, t), np.full(t.size, PSI)


def test_compiled_misfit_equals_the_numpy_model(estimator):
    from posmoor.environment.spectra import jonswap as jonswap_np
    from posmoor.supervision import _kernels as K

    w = np.linspace(0.2, 2.0, 50)
    for tp, g in ((8.0, 1.0), (11.0, 1.8), (15.0, 5.0)):
        ref = jonswap_np(w, 1.0, tp, g)
        assert np.allclose([K.jonswap_unit(x, tp, g) for x in w], ref, rtol=1e-12)
    rng = np.random.default_rng(0)
    est = estimator
    nd = len(est.dofs)
    P = est._model(10.0, 2.0, 2.0) * 4.0 + 1e-3 * rng.standard_normal((est.omega.size, nd, nd))
    P = 0.5 * (P + np.conj(np.swapaxes(P, 1, 2)))  # cross-spectra are Hermitian
    Wm, Pw, norm, Wp, Pp = _weighted(est, P, np.ones((nd, nd)) / np.abs(P).max())
    # the distinct frequencies stand for the whole smoothing grid (quarter bins)
    assert est._wu.size < est._wf.size / 4
    assert np.allclose(est._wu[est._inv], est._wf, rtol=1e-14, atol=0.0)
    for tp, g, beta in ((9.0, 1.5, 1.0), (10.0, 2.0, 2.0), (14.0, 3.3, 5.9)):
        a, r = _numpy_misfit(est, tp, g, beta, Wm, Pw, norm)
        ak, rk = est._solve_at(tp, g, beta, Wp, Pp, norm)
        assert ak == pytest.approx(a, rel=1e-12) and rk == pytest.approx(r, rel=1e-9, abs=1e-14)


def test_compiled_nelder_mead_takes_scipys_steps(rig, estimator):
    """The compiled search against scipy.optimize.minimize(method="Nelder-Mead") with the
    same options on the same objective: the same vertices, so the same optimum."""
    from scipy.optimize import minimize

    from posmoor.environment.spectra import dnv_gamma

    est = estimator
    c = est.config
    y, psi = _window(rig, 11)
    Wm, Pw, norm, Wp, Pp = _weighted(est, est.measured_cross_spectra(y))

    def objective(x, hs_g):
        tp, beta = x
        if not c.tp_min <= tp <= c.tp_max:
            return 1e3
        return est._solve_at(tp, dnv_gamma(max(hs_g, 0.1), tp), beta, Wp, Pp, norm)[1]

    n_iter = []
    starts = (
        ([11.0, 3.0], (0.5, 0.1), 6.0),
        ([9.0, 2.5], (0.5, 0.1), 4.0),
        ([19.8, 3.1], (0.5, 0.1), 6.0),  # next to tp_max: the penalty
        ([11.2, 2.95], (0.1, 0.02), 5.8),
    )
    for x0, d, hs_g in starts:
        sim0 = np.array([x0, [x0[0] + d[0], x0[1]], [x0[0], x0[1] + d[1]]])
        r = minimize(
            objective, x0=x0, args=(hs_g,), method="Nelder-Mead",
            options={"xatol": 0.01, "fatol": 1e-8, "initial_simplex": sim0},
        )  # fmt: skip
        mine = est._search(sim0, hs_g, math.nan, Wp, Pp, norm)
        assert mine == [float(r.x[0]), float(r.x[1])]
        n_iter.append(r.nit)
    assert min(n_iter) > 5  # real searches, not a first-step stop


def test_fit_equals_the_scipy_and_numpy_fit_it_replaced(rig, estimator):
    """The whole fit (coarse grid, gamma fixed point) with the compiled search and misfit
    against the same fit on SciPy's Nelder-Mead and the numpy model (the previous
    implementation). Stated tolerance: Hs and Tp within 1e-6 relative, the heading within
    1e-6 rad (measured: equal to about 1e-12; the misfits differ only in rounding)."""
    from scipy.optimize import minimize

    from posmoor.environment.spectra import dnv_gamma

    class Reference(SeaStateEstimator):
        def _search(self, sim0, hs_g, gamma_fix, Wp, Pp, norm):
            c = self.config
            Wm, Pw = self._ref_w

            def objective(x):
                tp, beta = x
                if not c.tp_min <= tp <= c.tp_max:
                    return 1e3
                g = c.gamma if c.gamma is not None else dnv_gamma(max(hs_g, 0.1), tp)
                return _numpy_misfit(self, tp, g, beta, Wm, Pw, norm)[1]

            r = minimize(
                objective, x0=sim0[0], method="Nelder-Mead",
                options={"xatol": 0.01, "fatol": 1e-8, "initial_simplex": sim0},
            )  # fmt: skip
            return [float(r.x[0]), float(r.x[1])]

        def _solve_at(self, tp, gamma, beta, Wp, Pp, norm):
            return _numpy_misfit(self, tp, gamma, beta, *self._ref_w, norm)

    ref = Reference(estimator.config, rig[2])
    for seed, hs, tp in ((21, 3.0, 8.0), (22, 6.0, 11.0), (23, 10.0, 14.0)):
        y, psi = _window(rig, seed, hs, tp)
        Wm, Pw, *_ = _weighted(ref, ref.measured_cross_spectra(y))
        ref._ref_w = (Wm, Pw)
        a = estimator.estimate_window(y, psi)
        b = ref.estimate_window(y, psi)
        assert a[0] == pytest.approx(b[0], rel=1e-6) and a[1] == pytest.approx(b[1], rel=1e-6)
        assert abs(np.angle(np.exp(1j * (a[2] - b[2])))) < 1e-6
        assert a[3] == pytest.approx(b[3], rel=1e-6, abs=1e-12)


def test_documented_latency_a_step_in_hs_shows_fully_one_window_later(rig):
    """Hs 3 m until t = 1200 s, then 6 m: half-way (in variance) at window/2, full at window."""
    cfg = SeaStateConfig(window=1200.0)
    est = SeaStateEstimator(cfg, rig[2])
    t = np.arange(0.0, 2400.0, 1.0)
    calm = realise_waves(
        lambda w: jonswap(w, 3.0, TP), 400, 0.2, 2.0, DIRECTION, np.random.default_rng(21)
    )
    y = np.where(
        (t < 1200.0)[:, None],
        linear_response(rig[2], calm, PSI, t),
        linear_response(rig[2], _sea(22), PSI, t),
    )
    psi = np.full(t.size, PSI)
    hs = [est.estimate_window(y[e - 1200 : e], psi[:1200])[0] for e in (1200, 1800, 2400)]
    assert hs[0] == pytest.approx(3.0, rel=0.2)
    assert hs[1] == pytest.approx(math.sqrt(0.5 * (3.0**2 + HS**2)), rel=0.2)
    assert hs[2] == pytest.approx(HS, rel=0.2)
