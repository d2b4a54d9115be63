"""Cost of the fluid-memory states in the engine's plant (issue 17 benchmark).

The open-loop default storm run twice in one process on the same database, the built-in
cyberrig1 one with its radiation fit (``posmoor hydro fit-radiation``, made here into a
temporary file): ``hydro_radiation: constant`` (the vessel's constant added mass) and
``memory`` (Cummins: A_inf and the fitted state-space memory as plant states). Prints the
real-time factor of each, the plant's time per step and their ratio (target: memory at most
1.3 times constant), and the plant kernel's time per step alone (interleaved passes, the
fastest kept: steadier on a shared machine). Asserts nothing. Run: ``PYTHONPATH=src python3
benchmarks/bench_cummins_plant.py [duration_s]``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

import numpy as np

import posmoor
from posmoor.hydro import load_database, save
from posmoor.hydro.radiation import fit_radiation
from posmoor.simulation import kernel as K
from posmoor.simulation.engine import Simulation


def timed(db: str, mode: str, duration: float, repeat: int = 3) -> tuple[float, float, int]:
    """(real-time factor, wall time per step [us], radiation states): the fastest of
    ``repeat`` runs (the machine is shared: the fastest is the least disturbed)."""
    sc = posmoor.load_scenario(
        "default", [f"hydro={db}", f"hydro_radiation={mode}", f"duration={duration}"]
    )
    sim = Simulation(sc)
    sim.run()  # compile or load from the cache, warm the data
    wall = min(float(sim.run().dataset.attrs["wall_time_s"]) for _ in range(repeat))
    nx = 0 if sim.plant.radiation is None else sim.plant.radiation[0].shape[1]
    return duration / wall, wall / sim.n_steps * 1e6, nx


def kernel_step_us(db: str, modes=("constant", "memory"), n: int = 2000, passes: int = 9):
    """Plant-kernel time per step of each mode, passes interleaved, the fastest kept. [us]"""
    data = {}
    for mode in modes:
        sc = posmoor.load_scenario("default", [f"hydro={db}", f"hydro_radiation={mode}"])
        sim = Simulation(sc)
        d = sim.plant.pack()
        x = np.zeros(12)
        K.integrate(x, 0.0, 0, 10, sc.dt, 10**9, d)
        data[mode] = (x, d, sc.dt)
    best = dict.fromkeys(modes, np.inf)
    for _ in range(passes):
        for mode, (x, d, dt) in data.items():
            x[:] = 0.0
            t0 = time.perf_counter()
            K.integrate(x, 0.0, 0, n, dt, 10**9, d)
            best[mode] = min(best[mode], (time.perf_counter() - t0) / n * 1e6)
    return best


def main() -> None:
    duration = float(sys.argv[1]) if len(sys.argv) > 1 else 1800.0
    db = load_database("cyberrig1")
    db.radiation = fit_radiation(db)
    if db.added_mass_inf is None:
        db.added_mass_inf = db.radiation.added_mass_inf
    with tempfile.TemporaryDirectory() as tmp:
        path = str(Path(tmp) / "cyberrig1-fit.nc")
        save(db, path)
        rows = {mode: timed(path, mode, duration) for mode in ("constant", "memory")}
        kern = kernel_step_us(path)
    print(f"default storm, open loop, {duration:g} s simulated")
    for mode, (rtf, us, nx) in rows.items():
        print(f"  {mode:8s} ({nx:3d} radiation states): {rtf:8.0f}x real time, {us:6.1f} us/step")
    print(f"  step-time ratio memory / constant: {rows['memory'][1] / rows['constant'][1]:.2f}")
    print(
        f"plant kernel alone: constant {kern['constant']:.1f} us/step, memory "
        f"{kern['memory']:.1f} us/step, ratio {kern['memory'] / kern['constant']:.2f}"
    )


if __name__ == "__main__":
    main()
