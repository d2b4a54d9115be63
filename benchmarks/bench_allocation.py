"""Microseconds per thrust allocation for the eight CyberRig I azimuths (target: QP <= 200 us).

Prints, asserts nothing. Run: ``.venv/bin/python benchmarks/bench_allocation.py``.

``--replay RESULTS.nc`` replays a closed-loop run's recorded demand ``tau_demand`` (1 s
samples) through the allocation and the thruster bank of the thesis-study scenario (shaft and
azimuth dynamics, the measured azimuths fed back as in the loop), once per candidate against
internal (opposing) forces, and prints each one's peak and mean delivered power, demand
tracking and cost per call as a ratio to the plain QP in the same process (docs/supervision.md,
"Positioning under stress"). The recorded run's own power is printed beside the plain replay.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from posmoor.thrusters.allocation import DOFS_5, PseudoInverseAllocator, QPAllocator
from posmoor.thrusters.azimuth import ThrusterBank, cyberrig1_thrusters


def demand_series(n: int, seed: int = 0) -> np.ndarray:
    """A slowly turning, fluctuating DP demand (surge, sway, yaw), as a controller gives."""
    rng = np.random.default_rng(seed)
    t = np.arange(n) * 0.1
    heading = 0.02 * t  # the resultant turns slowly through all directions
    force = 1.5e6 * (1 + 0.3 * np.sin(0.05 * t)) + 1e5 * rng.standard_normal(n)
    yaw = 2e7 * np.sin(0.03 * t) + 2e6 * rng.standard_normal(n)
    return np.column_stack([force * np.cos(heading), force * np.sin(heading), yaw])


def per_call_us(fn, demands: np.ndarray, repeat: int = 5) -> tuple[float, float]:
    """Median and best over ``repeat`` passes of the mean time per call. [us]"""
    passes = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        for d in demands:
            fn(d)
        passes.append((time.perf_counter() - t0) / len(demands) * 1e6)
    return float(np.median(passes)), float(np.min(passes))


def main() -> None:
    thrusters = cyberrig1_thrusters()
    demands = demand_series(2000)
    # a reference of this machine's speed at the moment (loaded machines inflate everything)
    ref = per_call_us(lambda d: np.cos(d), demands)[1]
    print(f"machine reference: np.cos on 3 values {ref:.2f} us (compare runs by this)")

    qp = QPAllocator(thrusters)
    qp.allocate(demands[0])  # settle the angles before timing the rate-limited case
    iters: list[int] = []
    med, best = per_call_us(lambda d: iters.append(qp.allocate(d, dt=0.1).iterations), demands)
    print(
        f"QP, 3 DOF, rate-limited (dt = 0.1 s): {med:7.1f} us median, {best:7.1f} us best, "
        f"{np.mean(iters):.1f} active-set iterations on average"
    )
    plain_med = med
    # the thrust-sum bound (one more constraint row, filled per call), as the hybrid fuel
    # study sets it: its cost as a ratio to the plain QP on the same demands
    qb = QPAllocator(thrusters, thrust_sum_ratio=1.5, thrust_sum_rate=3e5, thrust_sum_max=1.8e6)
    qb.allocate(demands[0])
    med, best = per_call_us(lambda d: qb.allocate(d, dt=0.1), demands)
    print(
        f"QP, rate-limited, thrust-sum bound:    {med:7.1f} us median, {best:7.1f} us best "
        f"({med / plain_med:.2f} x the plain QP)"
    )
    r = len(thrusters)
    buf = (np.ones(r), np.zeros(r), np.zeros(r), np.zeros(6))
    for label, alloc in (("plain", QPAllocator(thrusters)), ("bounded", qb)):
        alloc.allocate(demands[0])
        d6 = np.zeros((len(demands), 6))
        d6[:, [0, 1, 5]] = demands
        m, _ = per_call_us(lambda d, a=alloc: a.allocate_into(d, 0.1, None, *buf), d6)
        if label == "plain":
            into_plain = m
        else:
            print(
                f"allocate_into (the loop's path), bounded: {m:7.1f} us median "
                f"({m / into_plain:.2f} x the plain QP's {into_plain:.1f} us)"
            )
    # the same allocation through quadprog's public solve_qp (its per-call copies and
    # wrapping) and with every polygon edge in the problem: what the fast paths save
    for label, setup in (
        ("via quadprog.solve_qp:     ", lambda a: setattr(a, "_direct", False)),
        ("all 16 polygon edges:      ", lambda a: setattr(a, "_polygon_rows", lambda dt: 0)),
    ):
        alt = QPAllocator(thrusters)
        setup(alt)
        alt.allocate(demands[0])
        med, best = per_call_us(lambda d, a=alt: a.allocate(d, dt=0.1), demands)
        print(f"QP, rate-limited, {label}{med:7.1f} us median, {best:7.1f} us best")
    qp_free = QPAllocator(thrusters)
    med, best = per_call_us(lambda d: qp_free.allocate(d), demands)
    print(f"QP, 3 DOF, free azimuths:             {med:7.1f} us median, {best:7.1f} us best")
    qp5 = QPAllocator(thrusters, dofs=DOFS_5)
    d5 = np.column_stack(
        [demands[:, 0], demands[:, 1], -23 * demands[:, 1], 23 * demands[:, 0], demands[:, 2]]
    )
    qp5.allocate(d5[0])
    med, best = per_call_us(lambda d: qp5.allocate(d, dt=0.1), d5)
    print(f"QP, 5 DOF, rate-limited:              {med:7.1f} us median, {best:7.1f} us best")
    qp_f = QPAllocator(thrusters)
    qp_f.mark_failed(0, "stopped")
    qp_f.allocate(demands[0])
    med, best = per_call_us(lambda d: qp_f.allocate(d, dt=0.1), demands)
    print(f"QP, thruster 1 stopped, rate-limited: {med:7.1f} us median, {best:7.1f} us best")

    pi = PseudoInverseAllocator.from_thrusters(thrusters)
    med, best = per_call_us(lambda d: pi.allocate(d), demands)
    print(f"pseudo-inverse, 3 DOF, fixed angles:  {med:7.1f} us median, {best:7.1f} us best")

    bank = ThrusterBank(thrusters)
    bank.step(0.1, 1e5, 0.0)  # compile
    med, best = per_call_us(lambda d: bank.step(0.1, 2e5, d[0] * 1e-7), demands)
    print(f"ThrusterBank.step (8 units, dt = 0.1 s, 10 substeps): {med:.1f} us median")
    bank = ThrusterBank(thrusters, max_substep=0.02)  # as the thruster block runs it
    bank.step(1.0, 1e5, 0.0)
    med, best = per_call_us(lambda d: bank.step(1.0, 2e5, d[0] * 1e-7), demands)
    print(f"ThrusterBank.step (8 units, dt = 1 s, 50 substeps): {med:.1f} us median")


def _replay_one(blocks, make_allocator, demand: np.ndarray, prefilter=None) -> dict:
    """One replay of ``demand`` (n, 6) [N, N m] at the allocation's sample time."""
    alloc_block, thr_block = blocks
    dt = alloc_block.sample_time
    allocator = make_allocator()
    bank = thr_block._make_bank()
    n = demand.shape[0]
    power = np.empty(n)
    thrust_sum = np.empty(n)
    residual = np.empty((n, 3))
    cost = 0.0
    state = None
    # the loop's order at each sample (AllocationBlock, then ThrusterBlock): the allocation
    # linearises about the azimuths the bank reported at the previous sample, then the bank
    # advances under the previous commands and takes the new ones
    out = bank.output()
    cmd, alpha_cmd = np.zeros(bank.size), out.alpha.copy()
    for k in range(n):
        tau = demand[k] if prefilter is None else prefilter(demand[k], state)
        if prefilter is not None:
            state = tau
        t0 = time.perf_counter()
        res = allocator.allocate(tau, dt=dt, alpha_present=out.alpha.copy())
        cost += time.perf_counter() - t0
        if k > 0:
            out = bank.step(dt, cmd, alpha_cmd)
        cmd, alpha_cmd = res.thrust.copy(), res.alpha.copy()
        power[k] = out.motor_power.sum()
        thrust_sum[k] = np.abs(res.thrust).sum()
        residual[k] = (demand[k] - res.tau)[[0, 1, 5]]
    return {
        "power": power,
        "thrust_sum": thrust_sum,
        "residual": residual,
        "us_per_call": cost / n * 1e6,
    }


class _ThrustChangePenaltyQP:
    """A candidate measured here only: the plain QP with a thrust-change term
    rho sum_i |F_i - F_i,prev|^2 / F0^2 added to its cost (through quadprog's solve_qp:
    G + 2 rho on the thrust variables, a + 2 rho F_prev / F0), F_prev the last allocation."""

    def __init__(self, thrusters, dofs, rho: float) -> None:
        from posmoor.thrusters.allocation import QPAllocator

        self.qp = QPAllocator(thrusters, dofs=dofs)
        self.qp._direct = False
        self.rho = rho
        k = len(self.qp._work)
        g = 1.0 / np.diag(self.qp._g_inv) ** 2
        g[: 2 * k] += 2.0 * rho
        self.qp._g_inv = np.diag(1.0 / np.sqrt(g))
        self.a0 = self.qp._a.copy()
        self.prev = np.zeros(2 * k)

    def allocate(self, tau, dt=None, alpha_present=None):
        qp = self.qp
        qp._a = self.a0.copy()
        qp._a[: self.prev.size] += 2.0 * self.rho * self.prev
        res = qp.allocate(tau, dt=dt, alpha_present=alpha_present)
        f = np.stack([res.thrust * np.cos(res.alpha), res.thrust * np.sin(res.alpha)], axis=1)
        self.prev = f[qp._work].ravel() / qp._f0
        return res


def replay(
    path: str, start: float = 0.0, stop: float | None = None, figure: str | None = None
) -> None:
    """Replay a recorded run's demand through each candidate (module docstring); ``figure``:
    a PNG of the plain QP's and the chosen bound's power and total thrust over the run."""
    import xarray as xr

    from posmoor.scenario.loader import load_scenario
    from posmoor.thrusters.allocation import QPAllocator
    from posmoor.thrusters.blocks import build_blocks

    ds = xr.open_dataset(path)
    t = ds.time.values
    keep = (t >= start) & (t <= (t[-1] if stop is None else stop))
    demand = ds.tau_demand.values[keep]
    recorded = ds.power.values[keep].sum(axis=1)
    mode = ds["mode"].values[keep] if "mode" in ds else None
    sc = load_scenario("thesis-study")
    blocks = build_blocks(sc.thrusters, sc)
    thrusters = blocks[0].thrusters
    installed = float(sum(u.max_power for u in thrusters))
    f0 = max(u.thrust_capacity for u in thrusters)

    def qp(**kw):
        return lambda: QPAllocator(thrusters, dofs=blocks[0].dofs, **kw)

    def low_pass(time_constant: float):
        a = blocks[0].sample_time / (time_constant + blocks[0].sample_time)

        def f(tau, prev):
            return tau.copy() if prev is None else prev + a * (tau - prev)

        return f

    candidates = [
        ("plain QP", qp(), None),
        ("thrust-sum bound, ratio 1.2", qp(thrust_sum_ratio=1.2), None),
        ("thrust-sum bound, ratio 1.5", qp(thrust_sum_ratio=1.5), None),
        ("thrust-sum bound, ratio 2.0", qp(thrust_sum_ratio=2.0), None),
        ("bound 1.5, floor 0.05 F0", qp(thrust_sum_ratio=1.5, thrust_sum_floor=0.05 * f0), None),
        ("bound 1.5, rate 0.5 MN/s", qp(thrust_sum_ratio=1.5, thrust_sum_rate=5e5), None),
        ("bound 1.5, rate 0.2 MN/s", qp(thrust_sum_ratio=1.5, thrust_sum_rate=2e5), None),
        ("bound 1.5, cap 2.0 MN", qp(thrust_sum_ratio=1.5, thrust_sum_max=2.0e6), None),
        ("bound 1.5, cap 1.8 MN", qp(thrust_sum_ratio=1.5, thrust_sum_max=1.8e6), None),
        (
            "bound 1.5, cap 1.8 MN, rate 0.3 MN/s",
            qp(thrust_sum_ratio=1.5, thrust_sum_max=1.8e6, thrust_sum_rate=3e5),
            None,
        ),
        ("cap 1.8 MN alone (ratio 100)", qp(thrust_sum_ratio=100.0, thrust_sum_max=1.8e6), None),
        ("slack takes it: slack_linear 1", qp(slack_linear=1.0), None),
        (
            "thrust-change penalty, rho 1",
            lambda: _ThrustChangePenaltyQP(thrusters, blocks[0].dofs, 1.0),
            None,
        ),
        (
            "thrust-change penalty, rho 10",
            lambda: _ThrustChangePenaltyQP(thrusters, blocks[0].dofs, 10.0),
            None,
        ),
        ("demand low-pass, 10 s", qp(), low_pass(10.0)),
        ("demand low-pass, 30 s", qp(), low_pass(30.0)),
    ]
    print(f"{path}: {demand.shape[0]} samples, installed {installed / 1e6:.1f} MW")
    print(
        f"recorded run: peak {recorded.max() / installed:.3f}, mean {recorded.mean() / 1e6:.2f} MW"
    )
    pos = None if mode is None else mode == 2  # flag value of positioning (CF flag order)
    _replay_one(blocks, qp(thrust_sum_ratio=1.5), demand[:50])  # compile before timing
    base_us = None
    drawn = {}
    for label, make, pre in candidates:
        r = _replay_one(blocks, make, demand, pre)
        if label in ("plain QP", CHOSEN):
            drawn[label] = r
        base_us = r["us_per_call"] if base_us is None else base_us
        p = r["power"] / installed
        res_f = np.hypot(r["residual"][:, 0], r["residual"][:, 1])
        line = (
            f"{label:44s} peak {p.max():.3f}  mean {r['power'].mean() / 1e6:5.2f} MW  "
            f"max sum|T| {r['thrust_sum'].max() / 1e6:5.2f} MN  "
            f"rms force residual {np.sqrt(np.mean(res_f**2)) / 1e3:6.1f} kN  "
            f"rms yaw residual {np.sqrt(np.mean(r['residual'][:, 2] ** 2)) / 1e6:5.2f} MN m  "
            f"cost x{r['us_per_call'] / base_us:.2f}"
        )
        if pos is not None and pos.any():
            line += f"  peak in positioning {p[pos].max():.3f}  >0.4: {(p[pos] > 0.4).sum()}"
        print(line)
    if figure:
        _replay_figure(t[keep], demand, drawn, installed, mode, figure)


#: the candidate the hybrid fuel study uses (studies/hybrid-fuel.yaml)
CHOSEN = "bound 1.5, cap 1.8 MN, rate 0.3 MN/s"


def _replay_figure(t, demand, drawn, installed, mode, path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    t_min = np.maximum(np.hypot(demand[:, 0], demand[:, 1]), 0.0)
    fig, ax = plt.subplots(3 if mode is not None else 2, 1, figsize=(8, 7), sharex=True)
    h = t / 3600.0
    for label, r in drawn.items():
        ax[0].plot(h, 100.0 * r["power"] / installed, lw=0.5, label=label)
        ax[1].plot(h, r["thrust_sum"] / 1e6, lw=0.5, label=f"sum |T|, {label}")
    ax[0].axhline(50.0, c="r", lw=1, label="criterion 50 %")
    ax[0].set_ylabel("thruster power [% inst.]")
    ax[0].legend(fontsize=7, loc="upper right")
    ax[1].plot(h, t_min / 1e6, c="k", lw=0.4, label="|(X, Y)| demanded")
    ax[1].set_ylabel("thrust [MN]")
    ax[1].legend(fontsize=7, loc="upper right")
    if mode is not None:
        ax[2].step(h, mode, where="post")
        ax[2].set_yticks(range(3), ["passive", "damping", "positioning"])
    ax[-1].set_xlabel("time [h]")
    fig.suptitle("replay of the forced-positioning demand (seed 3, rule at 12 m)")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--replay", help="results NetCDF of a closed-loop run to replay")
    ap.add_argument("--start", type=float, default=0.0, help="replay from this time [s]")
    ap.add_argument("--stop", type=float, default=None, help="replay to this time [s]")
    ap.add_argument("--figure", default=None, help="replay: PNG of plain QP against the bound")
    args = ap.parse_args()
    if args.replay:
        replay(args.replay, args.start, args.stop, args.figure)
    else:
        main()
