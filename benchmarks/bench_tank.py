"""Cost of ``posmoor tank compare`` through the engine against the fast linear replay.

A synthetic model-scale wave record (``model-tank``'s own JONSWAP realisation, 300 s, 25 Hz)
is replayed both ways in one process: the engine with the reconstructed sea as
``waves.given`` (rig, mooring slot, quadratic damping, slow drift) and ``--linear``
(:func:`posmoor.tank.compare.replay`). Prints the wall time of each (the faster of two runs
after a warm-up, which compiles or loads the kernels), their ratio and the number of wave
components. Asserts nothing. Run: ``PYTHONPATH=src python3 benchmarks/bench_tank.py
[duration_s]``.
"""

from __future__ import annotations

import sys
import time

import xarray as xr

import posmoor
from posmoor.simulation.engine import simulate
from posmoor.tank.compare import compare_record


def main(duration: float = 300.0) -> None:
    sc = posmoor.load_scenario(
        "model-tank", [f"duration={duration}", "output.interval=0.04", "dt=0.02"]
    )
    r = simulate(sc)
    ds = xr.Dataset(
        {
            "eta": (("time", "dof"), r.dataset["eta"].values),
            "wave_elevation": (("time",), r.dataset["wave_elevation"].values),
        },
        coords={"time": r.dataset.time.values, "dof": r.dataset.dof.values},
        attrs={"test": "waves"},
    )
    rows = {}
    for name, linear in (("engine", False), ("linear", True)):
        compare_record(ds, sc, linear=linear)  # warm-up
        walls = []
        for _ in range(2):
            t0 = time.perf_counter()
            rep, _ = compare_record(ds, sc, linear=linear)
            walls.append(time.perf_counter() - t0)
        rows[name] = (min(walls), rep["reconstruction"]["n_components"])
    print(f"tank compare of a {duration:g} s model-scale wave record (25 Hz):")
    for name, (w, n) in rows.items():
        print(f"  {name:6s}: {w:7.2f} s wall ({n} wave components)")
    print(f"  engine / linear: {rows['engine'][0] / rows['linear'][0]:.2f}")


if __name__ == "__main__":
    main(float(sys.argv[1]) if len(sys.argv) > 1 else 300.0)
