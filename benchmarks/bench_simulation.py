"""Real-time factor of the default scenario, where the time goes, and the speed-up over NumPy.

The default scenario: CyberRig I at full scale, 3-hour JONSWAP storm with 256 components (first
order and Newman slow drift), NPD wind gusts, current, linear mooring, RK4 at 0.2 s. The
baseline, run in the same process, is a plain NumPy implementation of the same right-hand
side (vectorised over wave components, one Python call per RK4 stage): what one would write
without a compiled loop. Both are checked to give the same state before timing is reported.

Run: ``python benchmarks/bench_simulation.py``. Prints a table; asserts nothing about speed.
"""

from __future__ import annotations

import time

import numpy as np

import posmoor
from posmoor.simulation import kernel as K
from posmoor.simulation.engine import Simulation
from posmoor.vessel.kinematics import J6, Jpsi, Rzyx
from posmoor.vessel.model import coriolis_added, coriolis_rb


def _numpy_rhs(t, x, p, wind_u):
    """The plant of :mod:`posmoor.simulation.kernel` written with NumPy (baseline)."""
    eta, nu = x[:6], x[6:]
    psi = eta[5]
    R = Rzyx(eta[3], eta[4], psi)
    sc = p.sc
    vcn = sc[K.S_CUR_SPEED] * np.array([np.cos(sc[K.S_CUR_DIR]), np.sin(sc[K.S_CUR_DIR]), 0.0])
    vcb = R.T @ vcn
    nu_r = nu - np.r_[vcb, 0, 0, 0]
    nucdot = np.r_[-np.cross(nu[3:], vcb), 0, 0, 0]
    # waves: heading interpolation and phases for every component
    beta = np.mod(p.direction - psi, 2 * np.pi)
    hb = np.r_[p.headings, p.headings[0] + 2 * np.pi]
    j = np.clip(np.searchsorted(hb, beta, side="right") - 1, 0, p.headings.size - 1)
    j1 = (j + 1) % p.headings.size
    w = ((beta - hb[j]) / (hb[j + 1] - hb[j]))[:, None]
    k = np.arange(p.omega.size)
    Xr = p.Xre[k, j] + w * (p.Xre[k, j1] - p.Xre[k, j])
    Xi = p.Xim[k, j] + w * (p.Xim[k, j1] - p.Xim[k, j])
    D = p.Dr[k, j] + w * (p.Dr[k, j1] - p.Dr[k, j])
    ph = p.omega * t - p.kappa * (eta[0] * p.cosb + eta[1] * p.sinb) + p.phase
    ac, asn = p.amp * np.cos(ph), p.amp * np.sin(ph)
    tw1 = ac @ Xr - asn @ Xi
    sq = np.sqrt(np.abs(D))
    tw2 = 2 * (ac @ (np.sign(D) * sq)) * (ac @ sq)
    cw, sw = np.cos(sc[K.S_WIND_DIR] - psi), np.sin(sc[K.S_WIND_DIR] - psi)
    twind = K.wind_load_kernel(
        nu[0] - wind_u * cw,
        nu[1] - wind_u * sw,
        p.wind_angles,
        p.wind_C,
        *sc[K.S_AF : K.S_RHO_AIR + 1],
    )
    tmoor = -Jpsi(psi).T @ (p.mats[K.I_GMO] @ eta) - p.mats[K.I_DMO] @ nu
    hyd = (
        coriolis_added(p.mats[K.I_MA], nu_r) @ nu_r
        + p.mats[K.I_DL] @ nu_r
        + p.mats[K.I_DQ] @ (np.abs(nu_r) * nu_r)
    )
    f = (
        tw1
        + tw2
        + twind
        + tmoor
        - coriolis_rb(p.mats[K.I_MRB], nu) @ nu
        - hyd
        + p.mats[K.I_MA] @ nucdot
        - p.mats[K.I_G] @ eta
    )
    return np.r_[J6(eta) @ nu, p.mats[K.I_MINV] @ f]


def _numpy_run(p, dt, n):
    x = np.zeros(12)
    for s in range(n):
        t = s * dt
        k1 = _numpy_rhs(t, x, p, p.wind_half[2 * s])
        k2 = _numpy_rhs(t + dt / 2, x + dt / 2 * k1, p, p.wind_half[2 * s + 1])
        k3 = _numpy_rhs(t + dt / 2, x + dt / 2 * k2, p, p.wind_half[2 * s + 1])
        k4 = _numpy_rhs(t + dt, x + dt * k3, p, p.wind_half[2 * s + 2])
        x = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


LINEAR = ["mooring={type: linear, natural_periods: {surge: 166.4, sway: 157.6, yaw: 139.2}}"]


def _rtf(overrides):
    sc = posmoor.load_scenario("default", overrides)
    t0 = time.perf_counter()
    sim = Simulation(sc)
    t_build = time.perf_counter() - t0
    sim.run()  # compile (numba cache) and warm up
    t0 = time.perf_counter()
    res = sim.run()
    return sc, sim, res, t_build, time.perf_counter() - t0


def main() -> None:
    # Issue 2's benchmark: the default storm on the linear mooring slot.
    sc, sim, res, t_build, t_run = _rtf(LINEAR)
    rtf = sc.duration / t_run

    # Where the time goes: the same kernel with loads switched off, per step.
    p = sim.plant
    n = 5000
    shares = {}
    for label, first, second, wind in (
        ("all loads", 1, 1, 1),
        ("no waves", 0, 0, 1),
        ("no waves, no wind", 0, 0, 0),
    ):
        scv = p.sc.copy()
        scv[K.S_FIRST], scv[K.S_SECOND], scv[K.S_WIND_ON] = first, second, wind
        x = np.zeros(12)
        data = p.pack(
            sc=scv,
            out_x=np.zeros((n + 1, 12)),
            out_loads=np.zeros((n + 1, 6, 6)),
            out_zeta=np.zeros(n + 1),
        )
        K.integrate(x, 0.0, 0, 10, sc.dt, 1, data)
        t0 = time.perf_counter()
        K.integrate(x, 0.0, 0, n, sc.dt, 1, data)
        shares[label] = (time.perf_counter() - t0) / n * 1e6

    # Baseline: the NumPy plant over 60 s, checked against the kernel first.
    nb = int(60.0 / sc.dt)
    t0 = time.perf_counter()
    xb = _numpy_run(p, sc.dt, nb)
    t_np = time.perf_counter() - t0
    sc_short = posmoor.load_scenario("default", LINEAR + ["duration=60", "output.interval=null"])
    xk = Simulation(sc_short).run().dataset
    xk_end = np.r_[xk.eta.values[-1], xk.nu.values[-1]]
    dev = np.max(np.abs(xk_end - xb) / np.maximum(np.abs(xb), 1e-6))
    rtf_np = 60.0 / t_np

    print(
        f"default storm, linear mooring slot: {sc.duration:.0f} s simulated, "
        f"{p.omega.size} wave components, dt {sc.dt} s ({sim.n_steps} RK4 steps)"
    )
    print(f"  set-up (vessel, database, waves, gust record): {t_build:6.2f} s")
    print(f"  integration + results:                         {t_run:6.2f} s")
    print(f"  real-time factor:                              {rtf:8.0f} x (target 2000 x)")
    print(
        f"  per step: {shares['all loads']:.1f} us; waves (first order and slow drift, one "
        f"pass over the components) {shares['all loads'] - shares['no waves']:.1f} us, wind "
        f"{shares['no waves'] - shares['no waves, no wind']:.1f} us, vessel + mooring + "
        f"RK4 {shares['no waves, no wind']:.1f} us"
    )
    print(
        f"  NumPy baseline (same plant, same process): {rtf_np:.1f} x real time; posmoor is "
        f"{rtf / rtf_np:.0f} x faster (final states agree to {dev:.1e} relative)"
    )

    # Issue 3's: the same storm on the north-sea catenary spread (the default scenario).
    sc_q, sim_q, _, _, t_q = _rtf([])
    print(
        f"default storm, quasi-static north-sea lines ({sim_q.plant.ml[2].size} catenaries "
        f"at every RK4 stage): {sc_q.duration / t_q:.0f} x real time (target 1000 x); "
        f"{(t_q - t_run) / sim.n_steps * 1e6:.1f} us per step more than the linear slot"
    )


if __name__ == "__main__":
    main()
