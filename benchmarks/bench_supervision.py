"""Per-step cost of the supervisory components (issue 13), against a PID step and the whole
closed loop measured in the same process.

Times ``step`` of the supervisor (four storm rules), the load-cell and bias-residual line-break
detectors (eight lines), the thruster monitor (eight thrusters), the position-reference voter
(three references), the gyro monitor and the sea-state estimator (a sample, and the spectral
fit it runs every ``update_interval``). Baseline: one ``NonlinearPID`` force + integrate step;
peer: the ``thesis-study`` closed loop (every block on), as wall time per simulated second.
Prints a table, asserts nothing (target: all of it together under 10 % of the closed loop).
First it times the wired blocks (:func:`wired`: each block's updates in a ``fault-line-break``
run, as a share of that run's wall time).
First of all it runs the first ``--storm-duration`` seconds of ``hybrid-storm`` with the
sea-state estimator added (:func:`storm`): its real-time factor against the same scenario
with the fixed PID+RPD, and each block's share.
The wired supervisor, load-cell detector and tension margins are also timed as blocks on a
bus (their compiled updates with the bus writes, as in a run); the component rows marked
"component step" are shown beside them but not counted twice in the total.
Run: ``python benchmarks/bench_supervision.py [--closed-loop-duration S] [--wired-duration S]
[--storm-duration S] [--storm-stretch start|peak] [--storm-only] [--components-only]``;
pin it to one core with ``taskset -c 1``.
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from posmoor.control.pid import NonlinearPID, PIDGains  # noqa: E402
from posmoor.signals import Bus, Signal  # noqa: E402
from posmoor.supervision import config as C  # noqa: E402
from posmoor.supervision.blocks import (  # noqa: E402
    LineBreakDetector,
    SupervisorBlock,
    TensionMargins,
)
from posmoor.supervision.detectors import (  # noqa: E402
    ResidualLineBreakDetector,
    TensionLineBreakDetector,
    ThrusterMonitor,
)
from posmoor.supervision.seastate import RaoTable, SeaStateEstimator  # noqa: E402
from posmoor.supervision.supervisor import Supervisor  # noqa: E402
from posmoor.supervision.voting import gyro_monitor, position_voter  # noqa: E402


def per_call(fn, n: int) -> float:
    """Best of three timings of n calls of fn(k), per call (k runs on across the three, so
    the components see time move forward). [s]"""
    best = np.inf
    fn(0)  # compile / warm up
    for r in range(3):
        t0 = time.perf_counter()
        for k in range(1 + r * n, 1 + (r + 1) * n):
            fn(k)
        best = min(best, (time.perf_counter() - t0) / n)
    return best


def components(rng: np.random.Generator) -> dict[str, tuple[float, float]]:
    """name -> (seconds per call, sample time [s])."""
    out = {}
    gains = PIDGains(
        Kp=np.diag([1e6, 1e6, 1e9]), Kd=np.diag([1e7] * 2 + [1e10]), Ki=np.diag([1e3, 1e3, 1e6])
    )
    pid = NonlinearPID(gains)
    eta, nu, zero = np.array([1.0, -2.0, 0.01]), np.array([0.1, 0.0, 0.001]), np.zeros(3)

    def pid_step(k):
        pid.force(eta, nu, zero, zero)
        pid.integrate(0.2, eta, zero)

    out["PID step (baseline)"] = (per_call(pid_step, 5000), 0.2)

    sup = Supervisor(
        C.SupervisorConfig(
            dwell_time=600.0,
            rules=[
                {
                    "signal": "hs",
                    "comparison": ">",
                    "threshold": 3.0,
                    "hysteresis": 0.5,
                    "mode": "damping",
                },
                {
                    "signal": "hs",
                    "comparison": ">",
                    "threshold": 6.0,
                    "hysteresis": 0.5,
                    "mode": "positioning",
                },
                {
                    "signal": "offset",
                    "comparison": ">",
                    "threshold": 15.0,
                    "hysteresis": 2.0,
                    "mode": "positioning",
                },
                {
                    "signal": "lines_broken",
                    "comparison": ">=",
                    "threshold": 1.0,
                    "mode": "reliability",
                    "immediate": True,
                },
            ],
        )
    )
    sig = np.column_stack(
        [4.0 + rng.standard_normal(5000), 10 + rng.standard_normal(5000), np.zeros(5000)]
    )
    out["supervisor (component step)"] = (
        per_call(lambda k: sup.step(float(k), sig[k % 5000]), 5000),
        1.0,
    )

    # the wired block (compiled rules on the bus buffer; the component's step only at a
    # switch), as in a run
    blk = SupervisorBlock(sup.config, 1.0)
    bus = Bus({n: Signal((), (), "1", n) for n in (*sup.signals, "mode")})
    blk.reset(0.0, bus)

    def sup_block(k):
        v = sig[k % 5000]
        bus["hs"], bus["offset"], bus["lines_broken"] = v
        blk.update(float(k), bus)

    out["supervisor block (compiled rules)"] = (per_call(sup_block, 5000), 1.0)

    T = 1.2e6 * (1.0 + 0.1 * rng.standard_normal((5000, 8)))
    det_t = TensionLineBreakDetector(C.TensionLineBreakConfig(), 8)
    out["line break, load cells (component step, 8 lines)"] = (
        per_call(lambda k: det_t.step(0.2 * k, T[k % 5000]), 5000),
        0.2,
    )
    lb = LineBreakDetector(C.TensionLineBreakConfig(), 8, 0.4)
    mg = TensionMargins(np.full(8, 7.0e6), 2.0)
    bus_t = Bus(
        {
            "y_tension": Signal((8,), ("line",), "N", "y"),
            "lines_broken_mask": Signal((8,), ("line",), "1", "m"),
            "lines_broken": Signal((), (), "1", "n"),
            "tension_max": Signal((), (), "N", "t"),
            "tension_margin_min": Signal((), (), "1", "m"),
        }
    )
    lb.reset(0.0, bus_t)
    mg.reset(0.0, bus_t)

    def lb_block(k):
        bus_t["y_tension"] = T[k % 5000]
        lb.update(0.4 * k, bus_t)

    def mg_block(k):
        bus_t["y_tension"] = T[k % 5000]
        mg.update(2.0 * k, bus_t)

    out["load-cell detector block (8 lines, with the bus write)"] = (per_call(lb_block, 5000), 0.4)
    out["tension margins block (8 lines, with the bus write)"] = (per_call(mg_block, 5000), 2.0)

    f = rng.normal(0.0, 1e6, (8, 3))
    cfg_r = C.ResidualLineBreakConfig(warmup=0.0)
    det_r = ResidualLineBreakDetector(cfg_r, f)
    b = rng.normal(0.0, 2e5, (5000, 3))
    out["line break, bias residual (8 lines)"] = (
        per_call(lambda k: det_r.step(2.0 * k, b[k % 5000], f), 5000),
        2.0,
    )

    mon = ThrusterMonitor(C.ThrusterMonitorConfig(), np.full(8, 2.5))
    n_cmd = 1.5 + 0.02 * rng.standard_normal((5000, 8))
    a_cmd = 0.01 * rng.standard_normal((5000, 8))
    out["thruster monitor (8 thrusters)"] = (
        per_call(
            lambda k: mon.step(
                0.2 * k, n_cmd[k % 5000], n_cmd[k % 5000], a_cmd[k % 5000], a_cmd[k % 5000]
            ),
            5000,
        ),
        0.2,
    )

    refs = [{"name": n, "noise_std": s} for n, s in (("dgnss", 0.1), ("hpr", 0.5), ("laser", 0.2))]
    vot = position_voter(C.VotingConfig(references=refs))
    y = rng.normal(0.0, 0.2, (5000, 3, 2))
    p = np.zeros(2)
    out["position voter (3 references)"] = (
        per_call(lambda k: vot.step(float(k), y[k % 5000], p), 5000),
        1.0,
    )
    gyr = gyro_monitor(C.GyroMonitorConfig(noise_std=[5e-4]))
    g = rng.normal(0.0, 5e-4, (5000, 1))
    out["gyro monitor (1 gyro)"] = (
        per_call(lambda k: gyr.step(float(k), g[k % 5000], [0.0]), 5000),
        1.0,
    )

    # sea state: a synthetic RAO table (the cost does not depend on the numbers)
    w = np.linspace(0.05, 2.5, 200)
    hd = np.radians(np.arange(0.0, 360.0, 15.0))
    H = 1.0 / (1.0 + w[:, None, None] ** 2) * np.exp(1j * hd[None, :, None]) * np.ones((1, 1, 6))
    cfg_s = C.SeaStateConfig(window=1200.0, update_interval=3600.0)
    est = SeaStateEstimator(cfg_s, RaoTable(w, hd, H))
    m = rng.normal(0.0, 0.1, (1000, 6))
    out["sea state: one sample"] = (
        per_call(lambda k: est.step(float(k), m[k % 1000], 0.0), 1000),
        1.0,
    )
    yw = rng.normal(0.0, 0.1, (1200, 3))
    psi = np.zeros(1200)
    out["sea state: spectral fit (every 300 s)"] = (
        per_call(lambda k: est.estimate_window(yw, psi), 3),
        300.0,
    )
    return out


def closed_loop(duration: float) -> float:
    """Wall time per simulated second of the thesis-study closed loop. [s/s]"""
    import posmoor

    sc = posmoor.load_scenario("thesis-study")
    posmoor.simulate(sc, duration=60.0, seed=1)  # compile / load the cache
    res = posmoor.simulate(sc, duration=duration, seed=1)
    return 1.0 / float(res.dataset.attrs["real_time_factor"])


#: The blocks of the wired supervisory layer (posmoor.supervision.blocks).
SUPERVISION_BLOCKS = (
    "offset_estimator",
    "mean_load_estimator",
    "tension_margins",
    "line_break_detector",
    "line_break_residual",
    "recovery",
    "supervisor",
    "sea_state_estimator",
)


def _time_blocks(sim, clock=time.perf_counter) -> dict[str, float]:
    """Wrap every block's ``update`` of ``sim`` to add its time [s] on ``clock`` (wall, or
    ``time.process_time`` for this process's CPU time) to the returned dict (by block
    name) while the run goes."""
    spent: dict[str, float] = {}
    for b in sim.blocks:
        spent[b.name] = 0.0

        def timed(t, bus, _f=b.update, _n=b.name):
            t0 = clock()
            _f(t, bus)
            spent[_n] += clock() - t0

        b.update = timed
    return spent


def _kernel_timer(clock=time.process_time):
    """Time the plant kernel's calls on ``clock``: (restore function, dict with ``s``, the
    seconds, and ``n``, the calls). The engine calls ``kernel.integrate`` through the
    module, so wrapping it there sees every chunk."""
    from posmoor.simulation import kernel as K

    orig = K.integrate
    acc = {"s": 0.0, "n": 0}

    def counted(*a):
        t0 = clock()
        r = orig(*a)
        acc["s"] += clock() - t0
        acc["n"] += 1
        return r

    K.integrate = counted

    def restore():
        K.integrate = orig

    return restore, acc


def storm(duration: float, stretch: str = "start", sea_update: float = 600.0) -> dict:
    """``hybrid-storm`` with the sea-state estimator added against the same scenario with the
    fixed PID+RPD (no supervisory blocks), run in this process.

    Both runs are timed in wall time (the engine's ``real_time_factor``) and in this
    process's CPU time (``time.process_time``: what one core spends on the run, the
    figure that holds on a shared machine where the wall clock also counts the other
    processes' turns). ``stretch="peak"`` runs the storm's peak (Hs 12 m, Tp 14 s, wind
    30 m/s, current 1 m/s held) instead of its first ``duration`` seconds. The sea-state
    estimator fits its 1200 s window every ``sea_update`` seconds (600 s: half the window,
    so consecutive windows overlap by half; the estimate's age is 600-1200 s instead of
    600-900 s with the default 300 s, about 0.14 m more lag of Hs in this storm's build-up
    of 1.7 m per hour).

    Returns
    -------
    dict
        ``rtf_wall``, ``rtf_cpu``, ``rtf_wall_fixed``, ``rtf_cpu_fixed`` [-]; ``cpu_s`` [s];
        ``spent`` (block name -> CPU seconds of its updates), ``kernel_s`` [s] and
        ``kernel_calls`` [-] of the supervised run.
    """
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.engine import Simulation

    ov = [f"duration={duration}", "output.checkpoint_interval=1800.0"]
    if stretch == "peak":
        ov += [
            "weather.hs=[12.0, 12.0, 12.0]",
            "weather.tp=[14.0, 14.0, 14.0]",
            "weather.wind_speed=[30.0, 30.0, 30.0]",
            "weather.current_speed=[1.0, 1.0, 1.0]",
        ]
    sea = f"detection.sea_state={{window: 1200.0, update_interval: {sea_update}}}"
    Simulation(load_scenario("hybrid-storm", ["duration=10", sea])).run()  # compile
    fixed = Simulation(load_scenario("hybrid-storm", [*ov, "supervisor=null", "detection=null"]))
    _time_blocks(fixed, time.process_time)  # the same timers as the supervised run's
    restore, _ = _kernel_timer()
    try:
        c0 = time.process_time()
        rtf_fixed = float(fixed.run().dataset.attrs["real_time_factor"])
        cpu_fixed = time.process_time() - c0
    finally:
        restore()
    sim = Simulation(load_scenario("hybrid-storm", [*ov, sea]))
    spent = _time_blocks(sim, time.process_time)
    restore, kern = _kernel_timer()
    try:
        c0 = time.process_time()
        ds = sim.run().dataset
        cpu = time.process_time() - c0
    finally:
        restore()
    return {
        "rtf_wall": float(ds.attrs["real_time_factor"]),
        "rtf_cpu": duration / cpu,
        "rtf_wall_fixed": rtf_fixed,
        "rtf_cpu_fixed": duration / cpu_fixed,
        "cpu_s": cpu,
        "spent": spent,
        "kernel_s": kern["s"],
        "kernel_calls": kern["n"],
    }


def print_storm(duration: float, stretch: str, r: dict) -> None:
    """The storm figures of :func:`storm` as text and a Markdown table."""
    what = f"first {duration:g} s" if stretch == "start" else f"{duration:g} s at the peak"
    print(
        f"hybrid-storm, {what}, supervisor + sea-state estimator: "
        f"{r['rtf_cpu']:.0f}x real time in CPU time ({r['rtf_wall']:.0f}x wall; target >= "
        f"500x on one core); fixed PID+RPD without the supervisory blocks, same process: "
        f"{r['rtf_cpu_fixed']:.0f}x CPU ({r['rtf_wall_fixed']:.0f}x wall); CPU ratio "
        f"{r['rtf_cpu'] / r['rtf_cpu_fixed']:.2f}; {r['kernel_calls']} kernel calls"
    )
    cpu = r["cpu_s"]
    print("| part | CPU [ms] | share of the run [%] |\n|---|---|---|")
    print(f"| plant kernel (RK4 chunks) | {r['kernel_s'] * 1e3:.0f} | "
          f"{100 * r['kernel_s'] / cpu:.1f} |")  # fmt: skip
    for name, sec in r["spent"].items():
        print(f"| {name} | {sec * 1e3:.0f} | {100 * sec / cpu:.1f} |")
    rest = cpu - r["kernel_s"] - sum(r["spent"].values())
    print(f"| engine loop, recorder, timers | {rest * 1e3:.0f} | {100 * rest / cpu:.1f} |")
    sup = sum(r["spent"].get(n, 0.0) for n in SUPERVISION_BLOCKS)
    print(f"supervisory blocks together: {100 * sup / cpu:.2f} % (target < 10 %)\n")


def wired(duration: float) -> tuple[dict[str, float], float]:
    """Wall time of each block's updates in a ``fault-line-break`` run without the break
    (load cells, estimators, detector and supervisor wired), and the run's wall time. [s]"""
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.engine import Simulation

    sc = load_scenario("fault-line-break", [f"duration={duration}", "mooring.failures=[]"])
    Simulation(load_scenario("fault-line-break", ["duration=10"])).run()  # compile
    sim = Simulation(sc)
    spent = _time_blocks(sim)
    res = sim.run()
    return spent, float(res.dataset.attrs["wall_time_s"])


#: The wired fault-detection blocks of posmoor.supervision.fdi (and the sensors they add).
FDI_BLOCKS = ("thruster_monitor", "position_voter", "gyro_monitor")
FDI_SENSORS = ("hydroacoustic_reference", "reference_position_2")


def wired_fdi(duration: float) -> tuple[dict[str, float], float]:
    """Wall time of each block's updates in a ``fault-reference`` run without the drift-off,
    with the thruster monitor and the gyro monitor added (three references voted), and the
    run's wall time. [s]"""
    from posmoor.scenario.loader import load_scenario
    from posmoor.simulation.engine import Simulation

    ov = [
        f"duration={duration}",
        "sensors.position.faults=[]",
        "detection.thruster_monitor={}",
        "detection.gyro_monitor={noise_std: [1.0e-4], sample_time: 2.0}",
    ]
    Simulation(load_scenario("fault-reference", ov[1:] + ["duration=10"])).run()  # compile
    sim = Simulation(load_scenario("fault-reference", ov))
    spent = _time_blocks(sim)
    res = sim.run()
    return spent, float(res.dataset.attrs["wall_time_s"])


def wired_tables(a) -> None:
    """The block shares of the wired fault-reference and fault-line-break runs."""
    spent, wall = wired_fdi(a.fdi_duration)
    print(
        f"wired fault-reference + thruster and gyro monitors, {a.fdi_duration:g} s: "
        f"wall {wall:.2f} s"
    )
    print("| block | wall [ms] | share of the run [%] |\n|---|---|---|")
    for name, sec in spent.items():
        print(f"| {name} | {sec * 1e3:.1f} | {100 * sec / wall:.2f} |")
    fdi = sum(spent.get(n, 0.0) for n in FDI_BLOCKS)
    sen = sum(spent.get(n, 0.0) for n in FDI_SENSORS)
    print(
        f"fault-detection blocks together: {100 * fdi / wall:.2f} % of the closed loop "
        f"(the two extra reference sensors: {100 * sen / wall:.2f} %)\n"
    )
    spent, wall = wired(a.wired_duration)
    print(f"wired fault-line-break (no break), {a.wired_duration:g} s: wall {wall:.2f} s")
    print("| block | wall [ms] | share of the run [%] |\n|---|---|---|")
    for name, sec in spent.items():
        print(f"| {name} | {sec * 1e3:.1f} | {100 * sec / wall:.2f} |")
    sup = sum(spent.get(n, 0.0) for n in SUPERVISION_BLOCKS)
    print(
        f"supervision blocks together: {100 * sup / wall:.2f} % of the closed loop "
        "(target < 10 %)\n"
    )


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--closed-loop-duration", type=float, default=600.0, help="[s]")
    ap.add_argument("--wired-duration", type=float, default=600.0, help="[s]")
    ap.add_argument("--fdi-duration", type=float, default=600.0, help="[s]")
    ap.add_argument("--storm-duration", type=float, default=3600.0, help="[s]; 0: skip")
    ap.add_argument("--storm-only", action="store_true", help="only the hybrid-storm part")
    ap.add_argument(
        "--components-only",
        action="store_true",
        help="after the storm, only the per-call table (not the wired runs)",
    )
    ap.add_argument(
        "--sea-update", type=float, default=600.0, help="sea-state fit interval [s] (storm)"
    )
    ap.add_argument(
        "--storm-stretch",
        choices=("start", "peak"),
        default="start",
        help="the storm's first --storm-duration seconds, or as long at its peak (Hs 12 m)",
    )
    a = ap.parse_args(argv)
    if a.storm_duration > 0:
        r = storm(a.storm_duration, a.storm_stretch, a.sea_update)
        print(f"(sea-state fit every {a.sea_update:g} s)")
        print_storm(a.storm_duration, a.storm_stretch, r)
        if a.storm_only:
            return
    if not a.components_only:
        wired_tables(a)
    parts = components(np.random.default_rng(1))
    loop = closed_loop(a.closed_loop_duration)
    pid = parts["PID step (baseline)"][0]
    print(
        f"closed loop thesis-study: {loop * 1e3:.3f} ms wall per simulated second "
        f"({1.0 / loop:.0f}x real time)\n"
    )
    print(
        "| component | per call [us] | x PID step | sample time [s] "
        "| per simulated s [us] | share of closed loop [%] |"
    )
    print("|---|---|---|---|---|---|")
    total = 0.0
    for name, (sec, h) in parts.items():
        per_s = sec / h
        if not name.startswith("PID") and "component step" not in name:  # blocks counted
            total += per_s
        print(
            f"| {name} | {sec * 1e6:.1f} | {sec / pid:.2f} | {h:g} | {per_s * 1e6:.1f} "
            f"| {100 * per_s / loop:.2f} |"
        )
    print(
        f"\nall supervision together: {total * 1e6:.0f} us per simulated second = "
        f"{100 * total / loop:.1f} % of the closed loop (target < 10 %)"
    )


if __name__ == "__main__":
    main()
