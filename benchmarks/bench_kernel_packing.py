"""Call overhead of the compiled kernels: packed data (structref) against the same kernel
called with its arguments one by one, and against a typed NamedTuple (issue 10 item 5).

Every variant runs the same compiled kernel on a problem too small to take time (one line of
two segments and one sub-step; a bank step of 1 ms), so the difference is the cost of entering
compiled code: numba types and unboxes every argument on every call. Same process, same data;
medians over passes. Prints, asserts nothing. Run:
``PYTHONPATH=src python3 benchmarks/bench_kernel_packing.py``.
"""

from __future__ import annotations

import time
from typing import NamedTuple

import numpy as np
from numba import njit

from posmoor.mooring.line_types import studless_chain
from posmoor.mooring.lumped import LumpedMassLines
from posmoor.mooring.lumped import packed as lumped_packed
from posmoor.mooring.lumped.kernels import lumped_advance
from posmoor.thrusters.allocation import QPAllocator
from posmoor.thrusters.allocation import packed as qp_packed
from posmoor.thrusters.allocation.kernels import _qp_direct
from posmoor.thrusters.azimuth import ThrusterBank, cyberrig1_thrusters
from posmoor.thrusters.azimuth import packed as bank_packed
from posmoor.thrusters.azimuth.kernels import _advance_bank


class LineTuple(NamedTuple):
    """The fields of ``lumped.packed.LineData`` as a typed NamedTuple (the alternative)."""

    seg_length: np.ndarray
    ea: np.ndarray
    ba: np.ndarray
    mass: np.ndarray
    wet: np.ndarray
    diam: np.ndarray
    cdn: np.ndarray
    cdt: np.ndarray
    can: np.ndarray
    cat: np.ndarray
    rho_w: float
    depth: float
    kb: float
    cb: float
    mu: np.ndarray
    v_fric: float
    stick: np.ndarray
    current: np.ndarray
    free_end: np.ndarray
    r_mid: np.ndarray
    v_mid: np.ndarray
    fnet: np.ndarray
    acc: np.ndarray
    damp: np.ndarray
    segf: np.ndarray


@njit(cache=True)
def advance_tuple(r, v, d, dt_vessel, n_sub, fp0, fp1, fv0, fv1, relax):
    lumped_advance(
        r, v, dt_vessel, n_sub, fp0, fp1, fv0, fv1, d.free_end,
        d.seg_length, d.ea, d.ba, d.mass, d.wet, d.diam, d.cdn, d.cdt, d.can, d.cat,
        d.rho_w, d.depth, d.kb, d.cb, d.mu, d.v_fric, d.stick, d.current, relax,
        d.r_mid, d.v_mid, d.fnet, d.acc, d.damp, d.segf,
    )  # fmt: skip


def per_call_us(fn, n: int = 4000, passes: int = 7) -> float:
    """Median over ``passes`` of the mean time per call of ``fn()``. [us]"""
    fn()  # compile or load from the cache
    times = []
    for _ in range(passes):
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        times.append((time.perf_counter() - t0) / n * 1e6)
    return float(np.median(times))


def lumped_variants() -> dict[str, float]:
    anchor = np.array([[300.0, 0.0, 200.0]])
    fair = np.array([[0.0, 0.0, 15.0]])
    lines = LumpedMassLines.from_catenary(anchor, fair, 400.0, studless_chain(0.084), 2, 200.0)
    d = lines._data
    r, v = lines.r, lines.v
    fp = r[:, -1, :].copy()
    z = np.zeros_like(fp)
    args = (
        # the per-line arrays of the homogeneous kernels (the attributes are per element)
        *lines._line_arrays,
        lines.rho_water, lines.water_depth, lines.kb, lines.cb, lines.mu, lines.v_fric,
        lines.stick, lines.current, 0.0,
        lines._r_mid, lines._v_mid, lines._fnet, lines._acc, lines._damp, lines._segf,
    )  # fmt: skip
    tup = LineTuple(
        *args[:18], lines.free_end, lines._r_mid, lines._v_mid, lines._fnet, lines._acc,
        lines._damp, lines._segf,
    )  # fmt: skip
    h = 1e-3
    return {
        "positional (34 arguments)": per_call_us(
            lambda: lumped_advance(r, v, h, 1, fp, fp, z, z, lines.free_end, *args)
        ),
        "NamedTuple (10 arguments)": per_call_us(
            lambda: advance_tuple(r, v, tup, h, 1, fp, fp, z, z, 0.0)
        ),
        "structref (10 arguments)": per_call_us(
            lambda: lumped_packed.advance(r, v, d, h, 1, fp, fp, z, z, 0.0)
        ),
    }


def bank_variants() -> dict[str, float]:
    bank = ThrusterBank(cyberrig1_thrusters())
    cmd = np.full(bank.size, 2.0e5)
    a_cmd = bank.alpha.copy()
    d = bank._data
    return {
        "positional (18 arguments)": per_call_us(
            lambda: _advance_bank(
                bank.Q_m,
                bank.n,
                bank.xi,
                bank.n_d,
                cmd,
                True,
                bank.tripped,
                bank._p,
                1e-3,
                1,
                bank.Q_c,
                bank.alpha,
                a_cmd,
                bank._rate,
                bank.frozen,
                bank._sectors,
                bank._nsec,
                bank.thrust_factor,
            )  # fmt: skip
        ),
        "structref (6 arguments)": per_call_us(
            lambda: bank_packed.advance(d, cmd, True, a_cmd, 1e-3, 1)
        ),
    }


def qp_variants() -> dict[str, float]:
    alloc = QPAllocator(cyberrig1_thrusters())
    demand = np.array([1.0e6, 5.0e5, 0.0, 0.0, 0.0, 2.0e7])
    alloc.allocate(demand, dt=0.5)  # builds the layout and its packed data
    ct, b_tmpl, n_eq, layout, fw, iw, poly_nx, poly_ny = alloc._layout(alloc._n_pk)
    d = alloc._packed[alloc._n_pk]
    f = alloc._fail
    none = np.zeros(0)

    def positional():
        a = alloc.alpha.copy()
        return _qp_direct(
            ct, b_tmpl, alloc._g_inv, alloc._a, n_eq, fw, iw, demand, alloc._dof_idx,
            alloc._scales, a, none, f.frozen, layout, alloc._rot, alloc._rot_slot,
            alloc._rate_rot, 0.5, False, alloc._sector_rot, alloc._nsec_rot, poly_nx, poly_ny,
            alloc._poly_b, alloc._f0, alloc._frz, alloc._frz_slot, f.frozen_angle,
            alloc.positions, alloc._power_coeff, alloc._sat_level, alloc._bound,
        )  # fmt: skip

    def structref():
        return qp_packed.solve(d, demand, alloc.alpha.copy(), none, 0.5, False)

    return {
        "positional (32 arguments)": per_call_us(positional, n=2000),
        "structref (6 arguments)": per_call_us(structref, n=2000),
    }


def main() -> None:
    rows = [
        ("lumped-mass lines, lumped_advance", lumped_variants()),
        ("thruster bank, _advance_bank", bank_variants()),
    ]
    if _qp_direct is not None:
        rows.append(("QP allocation, _qp_direct (solve included)", qp_variants()))
    for title, results in rows:
        base = next(iter(results.values()))
        print(f"{title}: time per call [us] (ratio to the positional call)")
        for name, us in results.items():
            print(f"  {name:28s} {us:8.2f}   {us / base:5.2f}")


if __name__ == "__main__":
    main()
