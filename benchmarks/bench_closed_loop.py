"""Speed of the full closed loop over a 3-hour storm, and where the time goes.

The built-in ``thesis-study`` scenario: 6-DOF CyberRig I, 256 wave components (first and
second order), NPD wind gusts, current, eight quasi-static north-sea catenaries, DGNSS/MRU
position reference and gyros, passive observer, reference model, PID + roll-pitch damping,
QP allocation and azimuth-thruster dynamics. Each block's ``update`` is wrapped with
``time.perf_counter`` here (not in the engine), and so is the compiled plant kernel
(``posmoor.simulation.kernel.integrate``); what is left is the engine's own loop.

In one run it times the scenario with every block on and the same scenario with the blocks
off (passive: no control, thrusters, sensors or observer), and prints both real-time factors,
their ratio (issue 10: target >= 0.6, aim 0.8; >= 1500x real time with the blocks on) and
the engine's own share (target < 5 %). Prints tables, asserts nothing. Run:
``.venv/bin/python benchmarks/bench_closed_loop.py [--duration S] [--scenario NAME]
[--repeat N]`` (best of N runs per case).
Pin it to one core with ``taskset -c 0`` (numba and BLAS are single-threaded here). A third
run, with every block making its own update (``Simulation.fuse = False``: no fused control
samples, :mod:`posmoor.simulation.chain`), is the baseline of the fused one in the same
process (``--no-baseline`` skips it); it also runs the in-chunk samples (gyro, position
reference, observer) block by block instead of as one compiled call per chunk
(:mod:`posmoor.simulation.samples`).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from posmoor.scenario.loader import load_scenario  # noqa: E402
from posmoor.simulation import chain as C  # noqa: E402
from posmoor.simulation import engine as E  # noqa: E402
from posmoor.simulation import kernel as K  # noqa: E402
from posmoor.simulation import plant_bus as PB  # noqa: E402
from posmoor.simulation import samples as S  # noqa: E402
from posmoor.simulation.engine import Simulation  # noqa: E402

TARGET = 1500.0  # [-] real-time factor asked for, blocks on (issue 10)
RATIO_TARGET = 0.6  # [-] blocks-on / blocks-off real-time factor (issue 10; aim 0.8)
ENGINE_TARGET = 0.05  # [-] the engine's own share of the wall time
#: the same scenario with every discrete block off
BLOCKS_OFF = ["control.mode=passive", "thrusters.enabled=false", "sensors=null", "observer=null"]


#: the clock of every figure: this process's CPU time, not the wall clock, because on a
#: shared machine the wall clock also counts the time slices other jobs take
_now = time.process_time


class _Clock:
    """Adds up the CPU time spent inside one callable. [s]"""

    def __init__(self, fn):
        self.fn = fn
        self.seconds = 0.0
        self.calls = 0

    def __call__(self, *args, **kwargs):
        t0 = _now()
        try:
            return self.fn(*args, **kwargs)
        finally:
            self.seconds += _now() - t0
            self.calls += 1


def _clock_leak(n: int = 20000) -> float:
    """CPU time per wrapped call that a :class:`_Clock` adds outside its own window (the
    wrapper's call and bookkeeping), which would otherwise be booked to the engine. [s]"""
    c = _Clock(lambda *a: None)
    t0 = _now()
    for _ in range(n):
        c(0.0, None)
    return max(0.0, (_now() - t0 - c.seconds) / n)


def run(
    scenario: str = "thesis-study",
    duration: float | None = None,
    overrides: list | None = None,
    fuse: bool = True,
) -> dict:
    """One timed run; returns the wall time, real-time factor and the time per part.

    ``fuse`` False: every block makes its own update (no fused control samples,
    ``posmoor.simulation.chain``), the loop before they existed."""
    ov = ([] if duration is None else [f"duration={duration}"]) + list(overrides or [])
    # warm-up: a short run of the same diagram loads every compiled kernel from numba's
    # cache (or compiles it), so that no block's first call carries a compilation
    warm = Simulation(load_scenario(scenario, list(overrides or []) + ["duration=20"]))
    warm.fuse = fuse
    warm.run()
    sc = load_scenario(scenario, ov)
    sim = Simulation(sc)
    sim.fuse = fuse
    clocks = {}
    # the fused control samples (built inside run): one clock for all of their calls
    fused = _Clock(C.ControlChain.update)
    members: set[str] = set()
    # what a wrapper below does outside its clock is booked to the engine: the blocks' names
    # are taken once per fused unit, not at every call
    seen: dict = {}

    def chain_update(self, t, bus):
        if self not in seen:
            seen[self] = ()
            members.update(b.name for b in self.blocks)
        return fused(self, t, bus)

    C.ControlChain.update = chain_update
    # the fused in-chunk samples (gyro, position reference, observer: simulation/samples.py)
    in_chunk = _Clock(S.InChunkSamples.replay)
    sampled: set[str] = set()

    def group(self) -> tuple:
        # the clocks of the group's blocks (their own updates, where it falls back on them)
        own = seen.get(self)
        if own is None:
            sampled.update(b.name for b in self.blocks)
            own = seen[self] = tuple(clocks[b.name][0] for b in self.blocks)
        return own

    def samples_replay(self, *a):
        group(self)
        return in_chunk(self, *a)

    S.InChunkSamples.replay = samples_replay
    # ... and at the chunk ends, as a unit of the schedule: the blocks' own updates it falls
    # back on are booked to them, not to it
    at_ends = _Clock(S.InChunkSamples.update)

    def samples_update(self, t, bus):
        own = group(self)
        inner = 0.0
        for c in own:
            inner -= c.seconds
        at_ends(self, t, bus)
        for c in own:
            inner += c.seconds
        if inner:
            at_ends.seconds -= inner

    S.InChunkSamples.update = samples_update
    for b in sim.blocks:
        c = _Clock(b.update)
        b.update = c  # instance attribute shadows the method; the engine calls b.update
        clocks[b.name] = (c, b.sample_time)
    kernel = _Clock(K.integrate)
    K.integrate = kernel
    # the true line tensions the plant puts on the bus before each update (a catenary solve)
    # (in one compiled call with the state's writes before every update: simulation/plant_bus.py;
    # the engine's catenary checks at checkpoints call the solve itself)
    lines = _Clock(E.spread_force_kernel)
    E.spread_force_kernel = lines
    to_bus = _Clock(PB.to_bus)
    PB.to_bus = to_bus
    # building the results at the end (dataset, line annotations, provenance: results.py)
    # is not the scheduler's work
    dataset = _Clock(sim._results)
    sim._results = dataset
    try:
        c0 = _now()
        res = sim.run()
        cpu = _now() - c0
    finally:
        K.integrate = kernel.fn
        E.spread_force_kernel = lines.fn
        PB.to_bus = to_bus.fn
        C.ControlChain.update = fused.fn
        S.InChunkSamples.replay = in_chunk.fn
        S.InChunkSamples.update = at_ends.fn
    ds = res.dataset
    # the engine calls the kernel once before its loop starts (compilation / cache load)
    kernel_in_run = kernel.seconds - sim.compile_time
    wall = cpu - sim.compile_time  # CPU time of the loop (the engine's own clock is wall)
    parts = {name: (c.seconds, c.calls, h) for name, (c, h) in clocks.items()}
    if fused.calls:
        # the blocks' own updates inside it (samples with a failure due) are booked to them
        inner = sum(parts[name][0] for name in members)
        parts["fused control sample (reference model .. thrusters)"] = (
            fused.seconds - inner,
            fused.calls,
            sc.control.sample_time,
        )
    if in_chunk.calls or at_ends.calls:
        # the samples it leaves (refills, faults) run the blocks' own updates, booked to them
        group = ", ".join(sorted(sampled))
        parts[f"fused in-chunk samples ({group}), in chunks"] = (
            in_chunk.seconds,
            in_chunk.calls,
            float("nan"),
        )
        parts[f"fused in-chunk samples ({group}), at chunk ends"] = (
            at_ends.seconds,
            at_ends.calls,
            float("nan"),
        )
    parts["plant kernel (RK4, waves, wind, lines)"] = (kernel_in_run, kernel.calls - 1, sc.dt)
    parts["plant: state and line tensions onto the bus"] = (
        to_bus.seconds,
        to_bus.calls,
        float("nan"),
    )
    if lines.calls:
        parts["plant: catenary checks"] = (lines.seconds, lines.calls, float("nan"))
    parts["results (dataset, annotations; once)"] = (dataset.seconds, dataset.calls, float("nan"))
    n_wrapped = sum(p[1] for p in parts.values()) + 1  # + the kernel's warm-up call
    leak = _clock_leak() * n_wrapped
    parts["benchmark's own clocks"] = (leak, n_wrapped, float("nan"))
    engine = wall - sum(p[0] for p in parts.values())
    parts["engine loop (bus, recording)"] = (engine, 0, float("nan"))
    return {
        "scenario": sc.name,
        "duration": sc.duration,
        "dt": sc.dt,
        "wall": wall,
        "rtf": sc.duration / wall,
        "rtf_wall": float(ds.attrs["real_time_factor"]),
        "parts": parts,
        "compile": sim.compile_time,
    }


def table(r: dict) -> str:
    lines = [
        f"closed loop '{r['scenario']}': {r['duration']:.0f} s simulated with dt "
        f"{r['dt']} s in {r['wall']:.1f} s CPU -> {r['rtf']:.0f}x real time "
        f"(wall clock: {r['rtf_wall']:.0f}x) "
        f"(target {TARGET:.0f}x: {'met' if r['rtf'] >= TARGET else 'NOT met'}); "
        f"kernel compile/cache load {r['compile']:.1f} s not counted",
        "",
        "| part | sample time [s] | calls | time [s] | share [%] | per call [us] |",
        "|---|---|---|---|---|---|",
    ]
    for name, (sec, calls, h) in sorted(r["parts"].items(), key=lambda kv: -kv[1][0]):
        per = f"{sec / calls * 1e6:.0f}" if calls else "-"
        hs = f"{h:g}" if h == h else "-"
        lines.append(
            f"| {name} | {hs} | {calls} | {sec:.2f} | {100 * sec / r['wall']:.1f} | {per} |"
        )
    return "\n".join(lines)


def controller_baseline(n: int = 2000) -> tuple[float, float]:
    """CPU time per sample [us] of the controller's readable Python laws (NonlinearPID,
    RollPitchDamping, wind_feedforward: what the loop ran before issue 10's kernels) and of
    the compiled block doing the same sample, in this process on the same inputs."""
    from posmoor.control.feedforward import wind_feedforward
    from posmoor.control.pid import NonlinearPID
    from posmoor.control.rpd import RollPitchDamping

    sim = Simulation(load_scenario("thesis-study", ["duration=20"]))
    sim.run()
    ctl = next(b for b in sim.blocks if b.name == "controller")
    d, cfg, bus, H = ctl.design, ctl.design.config, sim.bus, [0, 1, 5]
    pid = NonlinearPID(d.pid, cfg.pid.anti_windup)
    rpd = RollPitchDamping(d.D_rpd, d.K_acc, cfg.rpd.derivative_filter_time)
    t0 = _now()
    for _ in range(n):
        eta, nu = bus["eta_hat"], bus["nu_hat"]
        eta_h, nu_h = eta[H], nu[H]
        tp = pid.force(eta_h, nu_h, bus["eta_d"], bus["nu_d"])
        tr = rpd.force(np.where(np.isfinite(nu[3:5]), nu[3:5], 0.0), ctl.sample_time)
        tw = wind_feedforward(
            *ctl.mean_wind, float(eta_h[2]), nu_h, ctl._coeffs, ctl.wind, ctl.air_density, 1.0
        )
        pid.integrate(ctl.sample_time, eta_h, bus["eta_d"], bus["allocation_residual"][H])
        for name, v in (("tau_pid", tp), ("tau_rpd", tr), ("tau_wff", tw)):
            bus[name] = ctl.B @ v
        bus["tau_demand"] = ctl.B @ (tp + tr + tw)
    python = (_now() - t0) / n
    t0 = _now()
    for _ in range(n):
        ctl.update(0.0, bus)
    return 1e6 * python, 1e6 * (_now() - t0) / n


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenario", default="thesis-study")
    ap.add_argument("--duration", type=float, default=None, help="simulated time [s]")
    ap.add_argument(
        "--repeat", type=int, default=1, help="runs of each case; the fastest is reported"
    )
    ap.add_argument(
        "--no-baseline",
        action="store_true",
        help="skip the run with every block updating on its own (no fused control samples)",
    )
    a = ap.parse_args(argv)
    # best of N (the least CPU time): on a shared machine the slower runs measure the others.
    # The cases alternate, so that a change of the machine's load hits them alike.
    runs: dict[str, list] = {"on": [], "unfused": [], "off": []}
    for _ in range(a.repeat):
        runs["on"].append(run(a.scenario, a.duration))
        if not a.no_baseline:
            runs["unfused"].append(run(a.scenario, a.duration, fuse=False))
        runs["off"].append(run(a.scenario, a.duration, BLOCKS_OFF))
    on, off = (min(runs[k], key=lambda r: r["wall"]) for k in ("on", "off"))
    print(table(on))
    if runs["unfused"]:
        unfused = min(runs["unfused"], key=lambda r: r["wall"])
        print()
        print(table(unfused).replace("closed loop", "closed loop, blocks one by one:", 1))
    print()
    print(table(off).replace("closed loop", "blocks off:", 1))
    py, jit = controller_baseline()
    print()
    print(
        f"controller sample, same process, hot: Python laws {py:.0f} us, compiled block "
        f"{jit:.1f} us ({py / jit:.0f}x)"
    )
    print()
    if runs["unfused"]:
        print(
            f"fused control samples against the blocks one by one: {on['rtf']:.0f}x against "
            f"{unfused['rtf']:.0f}x ({on['rtf'] / unfused['rtf']:.2f}x); per pair: "
            + ", ".join(
                f"{x['rtf'] / y['rtf']:.2f}"
                for x, y in zip(runs["on"], runs["unfused"], strict=True)
            )
        )
    ratio = on["rtf"] / off["rtf"]
    engine = on["parts"]["engine loop (bus, recording)"][0] / on["wall"]
    print(
        f"real-time factor blocks on {on['rtf']:.0f}x, blocks off {off['rtf']:.0f}x: ratio "
        f"{ratio:.2f} (target >= {RATIO_TARGET}: {'met' if ratio >= RATIO_TARGET else 'NOT met'}"
        f"; per pair: "
        + ", ".join(
            f"{x['rtf'] / y['rtf']:.2f}" for x, y in zip(runs["on"], runs["off"], strict=True)
        )
        + f"); engine share {100 * engine:.1f} % (target < {100 * ENGINE_TARGET:.0f} %: "
        f"{'met' if engine < ENGINE_TARGET else 'NOT met'}); "
        f"{'met' if on['rtf'] >= TARGET else 'NOT met'}: {TARGET:.0f}x with the blocks on; "
        f"load average {os.getloadavg()[0]:.1f}"
    )


if __name__ == "__main__":
    main()
