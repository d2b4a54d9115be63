"""Cost of fluid memory and of the full QTF, each against its cheap baseline in the same run.

1. Cummins RK4 of the free-floating MSS semisub with the fitted radiation states against the
   same integrator without them (constant added mass): time per step and the ratio.
2. Slow-drift load from the full QTF (O(N^2)) against Newman's O(N) product form for the
   IEA-15 semi: time per instant and the ratio.
Prints, asserts nothing. Run: ``PYTHONPATH=src python3 benchmarks/bench_hydro.py``.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from posmoor.environment.spectra import jonswap
from posmoor.environment.waves import WaveComponents, wavenumber
from posmoor.hydro.cummins import simulate_free_floating
from posmoor.hydro.database import HydroDatabase
from posmoor.hydro.loads import slow_drift_load
from posmoor.hydro.qtf import read_wamit_12d, slow_drift_load_qtf
from posmoor.hydro.radiation import fit_radiation
from posmoor.hydro.wamit import read_frc, read_wamit

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def _best(fn, repeat: int = 3) -> float:
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return best


def bench_cummins() -> None:
    stem = DATA / "mss-wamit-semisub" / "semisub"
    db = read_wamit(stem)
    db.radiation = fit_radiation(db)
    mass = read_frc(stem.with_suffix(".frc"))["mass"]
    w = np.linspace(0.2, 1.4, 100)
    amp = np.sqrt(2 * jonswap(w, 8.0, 12.0) * (w[1] - w[0]))
    ph = np.random.default_rng(0).uniform(0, 2 * np.pi, w.size)
    dur, dt = 1000.0, 0.1
    n = int(dur / dt)
    for memory in (True, False):  # compile both first
        simulate_free_floating(db, mass, w, amp, ph, np.pi, 10.0, dt, memory=memory)
    t_mem = _best(lambda: simulate_free_floating(db, mass, w, amp, ph, np.pi, dur, dt))
    t_no = _best(lambda: simulate_free_floating(db, mass, w, amp, ph, np.pi, dur, dt, memory=False))
    print(
        f"Cummins RK4, {db.radiation.n_states} radiation states, 100 wave components: "
        f"{t_mem / n * 1e6:.1f} us/step with memory, {t_no / n * 1e6:.1f} us/step without "
        f"(ratio {t_mem / t_no:.2f}); real-time factor {dur / t_mem:.0f} / {dur / t_no:.0f}"
    )


def bench_qtf() -> None:
    qtf = read_wamit_12d(DATA / "iea15-umaine-semi" / "IEA-15-240-RWT-UMaineSemi.12d")
    for n_comp in (100, 300):
        w = np.linspace(0.3, 2.0, n_comp)
        dw = w[1] - w[0]
        a = np.sqrt(2 * jonswap(w, 8.0, 12.0) * dw)
        waves = WaveComponents(
            w, a, np.zeros(n_comp), np.zeros(n_comp), wavenumber(w), np.full(n_comp, dw)
        )
        d = qtf.at(w)[np.arange(n_comp), np.arange(n_comp)].real
        db = HydroDatabase(
            omega=w,
            heading=np.array([0.0]),
            added_mass=np.zeros((n_comp, 6, 6)),
            damping=np.zeros((n_comp, 6, 6)),
            restoring=np.zeros((6, 6)),
            excitation=np.zeros((n_comp, 1, 6), complex),
            drift=d[:, None, :],
        )
        t = np.arange(0.0, 4096.0, 1.0)
        t_full = _best(lambda t=t, waves=waves: slow_drift_load_qtf(t, waves, qtf))
        t_newman = _best(lambda t=t, waves=waves, db=db: slow_drift_load(t, waves, db))
        print(
            f"slow drift, {n_comp} components: full QTF {t_full / t.size * 1e6:.1f} us/instant, "
            f"Newman {t_newman / t.size * 1e6:.1f} us/instant (ratio {t_full / t_newman:.1f})"
        )


if __name__ == "__main__":
    bench_cummins()
    bench_qtf()
