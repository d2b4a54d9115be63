"""Speed and tension extremes of the lumped-mass lines against MoorDyn on the north-sea layout.

8 lines of 84 mm R4 studless chain, 1365 m, 20 segments each, 200 m depth, anchors on a
1400 m radius, fairleads 15 m below the water line at the corners (+-59, +-47.5) m of the
rig; two lines per corner, anchors at 40 and 50 deg clockwise from x in the first quadrant
and mirrored into the others (the layout as this benchmark reads the mooring issue; swap it
for ``posmoor.mooring.layouts`` when that lands). No current (MoorDyn-C needs a current grid
file for one).

Prescribed rig motion: a slow drift (surge 10 m at 150 s, sway 6 m at 210 s, yaw 2 deg at
300 s) plus wave-frequency surge, sway and heave (five components each, periods 7-15 s, about
1.5 m significant amplitude in surge), ramped in over the first 100 s. Both codes see the same
piecewise-linear fairlead path at a 0.1 s vessel step (MoorDyn: RK2, dtM = 5 ms, threshIC 1e-9;
posmoor: its default sub-step from ``stable_dt``), stepped in the same loop so that machine
load falls on both alike.

The default window is 1800 s, a tenth of a 3-hour storm: the real-time factor does not depend
on the duration, and the extremes are compared over the same window (``--duration 10800`` runs
the full 3 hours, about a minute per code). Run: ``python benchmarks/bench_mooring_dynamic.py``.
Prints a table; no asserts.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from posmoor.mooring.line_types import studless_chain
from posmoor.mooring.lumped import LumpedMassLines
from posmoor.mooring.moordyn_peer import MoorDynPeer

DEPTH, LENGTH, RADIUS, N_SEG = 200.0, 1365.0, 1400.0, 20
DT_VESSEL, RAMP = 0.1, 100.0
ANCHOR_DEG = np.array([40.0, 50.0, 130.0, 140.0, 220.0, 230.0, 310.0, 320.0])


def north_sea_layout() -> tuple[np.ndarray, np.ndarray]:
    """Anchors (NED) and fairleads (body frame, = NED at rest) of the 8 lines. [m]"""
    a = np.radians(ANCHOR_DEG)
    anchors = np.c_[RADIUS * np.cos(a), RADIUS * np.sin(a), np.full(8, DEPTH)]
    fair_body = np.c_[59.0 * np.sign(np.cos(a)), 47.5 * np.sign(np.sin(a)), np.full(8, 15.0)]
    return anchors, fair_body


class RigMotion:
    """Prescribed slow + wave-frequency rig motion and the fairlead kinematics it implies."""

    def __init__(self, fair_body: np.ndarray, seed: int = 3) -> None:
        rng = np.random.default_rng(seed)
        self.fair_body = fair_body
        per = rng.uniform(7.0, 15.0, size=(3, 5))
        self.w = 2.0 * np.pi / per
        self.amp = np.array([[0.35], [0.25], [0.2]]) * np.ones((3, 5))
        self.phase = rng.uniform(0.0, 2.0 * np.pi, size=(3, 5))
        # Slow drift: (amplitude [m or rad], period [s]) for surge, sway, yaw.
        self.slow = ((10.0, 150.0), (6.0, 210.0), (math.radians(2.0), 300.0))

    def _ramp(self, t: float) -> tuple[float, float]:
        s = min(t / RAMP, 1.0)
        return s * s * (3.0 - 2.0 * s), (6.0 * s * (1.0 - s) / RAMP if t < RAMP else 0.0)

    def fairleads(self, t: float) -> tuple[np.ndarray, np.ndarray]:
        """Fairlead positions and velocities (NED) at time t. [m], [m/s]"""
        g, dg = self._ramp(t)
        wf = np.sum(self.amp * np.sin(self.w * t + self.phase), axis=1)
        wfd = np.sum(self.amp * self.w * np.cos(self.w * t + self.phase), axis=1)
        sl = np.array([a * math.sin(2 * math.pi * t / p) for a, p in self.slow])
        sld = np.array([a * 2 * math.pi / p * math.cos(2 * math.pi * t / p) for a, p in self.slow])
        x, y, psi = g * (sl + np.r_[wf[:2], 0.0])
        xd, yd, psid = g * (sld + np.r_[wfd[:2], 0.0]) + dg * (sl + np.r_[wf[:2], 0.0])
        z, zd = g * wf[2], g * wfd[2] + dg * wf[2]
        c, s = math.cos(psi), math.sin(psi)
        bx, by, bz = self.fair_body.T
        pos = np.c_[x + c * bx - s * by, y + s * bx + c * by, bz + z]
        vel = np.c_[xd - psid * (s * bx + c * by), yd + psid * (c * bx - s * by), np.full(8, zd)]
        return pos, vel


def run(duration: float) -> None:
    chain = studless_chain(0.084, "R4")
    anchors, fair_body = north_sea_layout()
    motion = RigMotion(fair_body)
    # frictionless seabed in both codes (the peer is written without MoorDyn's friction)
    lines = LumpedMassLines.from_catenary(
        anchors, fair_body, LENGTH, chain, N_SEG, DEPTH, seabed_friction=0.0
    )
    tic = time.perf_counter()
    lines.settle()
    t_settle = time.perf_counter() - tic
    peer = MoorDynPeer.from_lumped(lines, dt=0.005, scheme="RK2", ic_threshold=1e-9)
    tic = time.perf_counter()
    peer.init()
    t_ic = time.perf_counter() - tic

    n_steps = int(round(duration / DT_VESSEL))
    ten_p = np.empty((n_steps, 8))
    ten_m = np.empty((n_steps, 8))
    wall_p = wall_m = 0.0
    p0, v0 = motion.fairleads(0.0)
    for k in range(n_steps):
        t = k * DT_VESSEL
        p1, v1 = motion.fairleads(t + DT_VESSEL)
        # Only the steps are timed; reading the tensions is the same small cost for either.
        a = time.perf_counter()
        lines.step(t, DT_VESSEL, p0, p1, v0, v1)
        b = time.perf_counter()
        peer.step(t, DT_VESSEL, p0, p1)
        c = time.perf_counter()
        ten_p[k] = lines.tensions()[0]
        ten_m[k] = peer.fairlead_tensions()
        wall_p += b - a
        wall_m += c - b
        p0, v0 = p1, v1
    peer.close()

    keep = (np.arange(1, n_steps + 1) * DT_VESSEL) > RAMP
    tp, tm = ten_p[keep], ten_m[keep]
    rtf_p, rtf_m = duration / wall_p, duration / wall_m
    print(
        f"north-sea layout, 8 lines x {N_SEG} segments, {duration:.0f} s simulated "
        f"(statistics after a {RAMP:.0f} s ramp), vessel step {DT_VESSEL} s"
    )
    print(
        f"posmoor: IMEX RK2 sub-step {lines.dt * 1e3:.1f} ms (stable {lines.stable_dt() * 1e3:.1f}"
        f" ms), settle {t_settle:.2f} s | MoorDyn: RK2 5.0 ms, IC {t_ic:.2f} s"
    )
    print(f"{'':12s}{'wall [s]':>10s}{'real-time x':>14s}")
    print(f"{'posmoor':12s}{wall_p:10.2f}{rtf_p:14.0f}")
    print(f"{'MoorDyn':12s}{wall_m:10.2f}{rtf_m:14.0f}")
    print(f"speed-up posmoor / MoorDyn: {rtf_p / rtf_m:.2f}x (target >= 3x)")
    print()
    hdr = ("line", "max pm", "max md", "d max", "min pm", "min md", "d min", "mean d", "std d")
    print("fairlead tension [kN], d = posmoor/MoorDyn - 1 [%]")
    print("".join(f"{h:>9s}" for h in hdr))
    worst = 0.0
    for i in range(8):
        stats = []
        for f in (np.max, np.min, np.mean, np.std):
            a_, b_ = f(tp[:, i]), f(tm[:, i])
            stats.append((a_, b_, 100.0 * (a_ / b_ - 1.0)))
        worst = max(worst, abs(stats[0][2]), abs(stats[1][2]))
        print(
            f"{i + 1:9d}{stats[0][0] / 1e3:9.1f}{stats[0][1] / 1e3:9.1f}{stats[0][2]:9.3f}"
            f"{stats[1][0] / 1e3:9.1f}{stats[1][1] / 1e3:9.1f}{stats[1][2]:9.3f}"
            f"{stats[2][2]:9.3f}{stats[3][2]:9.3f}"
        )
    print(f"largest extreme difference: {worst:.3f} % (target <= 2 %)")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=1800.0, help="simulated time [s]")
    run(ap.parse_args().duration)


if __name__ == "__main__":
    main()
