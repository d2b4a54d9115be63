"""Per-chunk restart cost of the plant kernel: packed (one structref) against positional entry.

The engine calls :func:`posmoor.simulation.kernel.integrate` once per chunk between block
updates (every 0.1-0.5 s of simulated time in a closed loop), so what it costs to enter the
compiled loop is paid thousands of times per run (issue 10 item 5). Before the packing, the
kernel took 31 positional arguments (numba types and unboxes each on every call) and allocated
its scratch arrays and the wave phasor rotations on every call; now it takes the state, the
chunk and one :class:`~posmoor.simulation.kernel.PlantData`, whose scratch and rotations
persist.

The "positional" variant below reproduces the old entry in this process: a compiled function
with the old 31 arguments that allocates the old scratch and recomputes the rotations, then
runs the same packed loop. Same plant, same data; the fastest of 7 passes of the time per call of
a chunk of 0 steps (the pure restart) and of 1 step. Prints, asserts nothing. Run:
``PYTHONPATH=src python3 benchmarks/bench_plant_kernel.py``.
"""

from __future__ import annotations

import time

import numpy as np
from numba import njit

import posmoor
from posmoor.simulation import kernel as K
from posmoor.simulation.engine import Simulation


@njit(cache=True)
def integrate_positional(
    x, t0, k0, n_steps, dt, stride, wind_half, mats, MA_sym, sc, omega, amp, phase, direction,
    cosb, sinb, kappa, headings, Xre, Xim, Dr, wind_angles, wind_C, tau_ext, out_x, out_loads,
    out_zeta, bound, ml, out_tens, event, d,
):  # fmt: skip
    """The old kernel's entry: 31 arguments, scratch allocated, rotations recomputed."""
    k1 = np.empty(12)
    k2 = np.empty(12)
    k3 = np.empty(12)
    k4 = np.empty(12)
    xs = np.empty(12)
    loads = np.zeros((K.N_LOADS, 6))
    work = np.zeros((16, 6))
    wt = np.zeros((omega.size, K.N_W, 6))
    cs = np.zeros((omega.size + 1, 9))
    for k in range(omega.size):
        cs[k, 2] = np.cos(0.5 * omega[k] * dt)
        cs[k, 3] = np.sin(0.5 * omega[k] * dt)
        cs[k, 4] = np.cos(omega[k] * dt)
        cs[k, 5] = np.sin(omega[k] * dt)
    k1[0] = k2[0] = k3[0] = k4[0] = xs[0] = loads[0, 0] = work[0, 0] = 0.0
    wt[:] = 0.0
    return K.integrate(x, t0, k0, n_steps, dt, stride, d)


def per_call_us(fn, n: int = 3000, passes: int = 7) -> float:
    """Fastest over ``passes`` of the mean time per call of ``fn()`` (the machine is shared:
    the fastest pass is the least disturbed). [us]"""
    fn()  # compile or load from the cache
    times = []
    for _ in range(passes):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        times.append((time.perf_counter() - t0) / n * 1e6)
    return float(np.min(times))


def variants(overrides: list[str]) -> tuple[int, dict[str, float]]:
    sc = posmoor.load_scenario("default", overrides + ["duration=60"])
    p = Simulation(sc).plant
    dt = sc.dt
    x = np.zeros(12)
    tau = np.zeros(6)
    out_x, out_l, out_z = np.zeros((1, 12)), np.zeros((1, K.N_LOADS, 6)), np.zeros(1)
    out_t, event = np.zeros((1, p.ml[2].size, 2)), np.zeros(2)
    d = p.pack(
        tau_ext=tau, out_x=out_x, out_loads=out_l, out_zeta=out_z, out_tens=out_t, event=event
    )
    old = (
        p.wind_half, p.mats, p.MA_sym, p.sc, p.omega, p.amp, p.phase, p.direction, p.cosb,
        p.sinb, p.kappa, p.headings, p.Xre, p.Xim, p.Dr, p.wind_angles, p.wind_C, tau, out_x,
        out_l, out_z, p.bound, p.ml, out_t, event,
    )  # fmt: skip
    res = {}
    for ns in (0, 1):
        res[f"positional, {ns} step"] = per_call_us(
            lambda ns=ns: integrate_positional(x, 0.0, 1, ns, dt, 1000, *old, d)
        )
        res[f"packed,     {ns} step"] = per_call_us(
            lambda ns=ns: K.integrate(x, 0.0, 1, ns, dt, 1000, d)
        )
    return p.omega.size, res


def main() -> None:
    for title, ov in (
        ("default storm, linear mooring slot", ["mooring.type=linear"]),
        ("default storm, quasi-static catenaries", ["mooring.type=quasi-static"]),
    ):
        n_comp, res = variants(ov)
        print(f"{title} ({n_comp} wave components): time per call [us]")
        for ns in (0, 1):
            a, b = res[f"positional, {ns} step"], res[f"packed,     {ns} step"]
            print(f"  {ns} step: positional {a:8.2f}   packed {b:8.2f}   ratio {b / a:5.2f}")


if __name__ == "__main__":
    main()
