"""Cost per step of the full-QTF slow drift in the engine's plant against Newman's (issue 17).

The default scenario's plant with a long-crested sea going to 0 deg (the IEA-15 UMaine semi's
``.12d`` is tabulated at that heading only; ../shared/data/iea15-umaine-semi), built twice
per number of components N in one process: ``waves.slow_drift: newman`` (O(N)) and
``full-qtf`` (the O(N^2) pair sum, four RK4 stages a step). Prints the plant kernel's time
per step of each (interleaved passes, the fastest kept: steadier on a shared machine) and
their ratio. Asserts nothing. Run: ``PYTHONPATH=src python3 benchmarks/bench_qtf_plant.py
[N ...]`` from the repository root.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np

import posmoor
from posmoor.simulation import kernel as K
from posmoor.simulation.engine import Simulation

F12D = Path("../shared/data/iea15-umaine-semi/IEA-15-240-RWT-UMaineSemi.12d")


def kernel_step_us(n_comp: int, n: int = 500, passes: int = 5) -> dict[str, float]:
    """Plant-kernel time per step of Newman and full-QTF slow drift at N components. [us]"""
    data = {}
    for mode in ("newman", "full-qtf"):
        sc = posmoor.load_scenario(
            "default",
            [
                "waves.direction_deg=0",
                f"waves.n_components={n_comp}",
                f"waves.slow_drift={mode}",
                f"waves.qtf={F12D}",
                "duration=600",
            ],
        )
        d = Simulation(sc).plant.pack()
        x = np.zeros(12)
        K.integrate(x, 0.0, 0, 10, sc.dt, 10**9, d)  # compile or load from the cache
        data[mode] = (x, d, sc.dt)
    best = dict.fromkeys(data, np.inf)
    for _ in range(passes):
        for mode, (x, d, dt) in data.items():
            x[:] = 0.0
            t0 = time.perf_counter()
            K.integrate(x, 0.0, 0, n, dt, 10**9, d)
            best[mode] = min(best[mode], (time.perf_counter() - t0) / n * 1e6)
    return best


def main() -> None:
    sizes = [int(a) for a in sys.argv[1:]] or [50, 100, 200, 300]
    print("plant kernel time per RK4 step, default rig, long-crested sea (quasi-static lines)")
    for n_comp in sizes:
        b = kernel_step_us(n_comp)
        print(
            f"  N = {n_comp:4d}: newman {b['newman']:8.1f} us, full-qtf {b['full-qtf']:8.1f} us,"
            f" ratio {b['full-qtf'] / b['newman']:6.2f}"
        )


if __name__ == "__main__":
    main()
