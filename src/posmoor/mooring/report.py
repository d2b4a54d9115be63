"""Quasi-static mooring report of a layout: pretensions, stiffness, moored periods, offsets at
MBL, intact and one-line-broken static cases; JSON-able, with offset-tension and plan plots."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from posmoor.constants import DOF_NAMES
from posmoor.mooring.system import MooringSystem

Array = NDArray[np.float64]

__all__ = ["MooringReport", "mooring_report", "plot_offset_tension", "plot_plan"]

MBL_DIRECTIONS_DEG = (0.0, 45.0, 90.0, 135.0, 180.0, 225.0, 270.0, 315.0)


@dataclass
class MooringReport:
    """Everything ``posmoor mooring`` prints (SI units; keys ending ``_deg`` in degrees).

    Attributes
    ----------
    layout : str
    depth : float
        Water depth. [m]
    lines : list of dict
        Per line (``line`` numbered from 1): ``pretension``, ``h``, ``v`` (fairlead tension
        and its horizontal and vertical components) [N], ``touchdown_length`` (unstretched
        length on the seabed) [m], ``anchor_uplift`` (vertical anchor load, up > 0) [N],
        ``uplift_angle_deg``, ``mbl`` [N], ``utilisation`` (T/MBL), ``length`` [m], ``azimuth_deg``;
        per segment and touchdown point as in ``posmoor.mooring.composition.line_details``.
    stiffness : (6, 6) array
        Earth-fixed analytic stiffness at rest, about CO. [N/m, N/rad, N m/m, N m/rad]
    periods : dict
        Moored undamped natural periods by DOF name (with the vessel). [s]
    offset_at_mbl : list of dict
        ``direction_deg``, ``offset`` [m] and ``line`` reaching MBL first.
    load : list of float or None
        Mean environmental load on the rig about CO, fixed in earth (NED) axes. [N, N m]
    cases : list of dict
        Intact (``broken`` None) and one-line-broken static equilibria under ``load``.
    warnings : list of str
        Diagnostics (taut, uplift, MBL close).
    """

    layout: str
    depth: float
    lines: list[dict[str, Any]]
    stiffness: Array
    periods: dict[str, float] = field(default_factory=dict)
    offset_at_mbl: list[dict[str, Any]] = field(default_factory=list)
    load: list[float] | None = None
    dofs: int = 3
    cases: list[dict[str, Any]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """Plain JSON-serialisable mapping."""

        def plain(x):
            if isinstance(x, dict):
                return {k: plain(v) for k, v in x.items()}
            if isinstance(x, (list, tuple)):
                return [plain(v) for v in x]
            if isinstance(x, np.ndarray):
                return plain(x.tolist())
            if isinstance(x, (np.floating, float)):
                return float(x) if math.isfinite(x) else None
            if isinstance(x, np.integer):
                return int(x)
            return x

        return plain({
            "layout": self.layout, "depth": self.depth, "lines": self.lines,
            "stiffness": self.stiffness, "stiffness_dofs": list(DOF_NAMES),
            "periods": self.periods, "offset_at_mbl": self.offset_at_mbl, "load": self.load,
            "dofs": self.dofs, "cases": self.cases, "warnings": self.warnings,
        })  # fmt: skip

    def __str__(self) -> str:
        out = [f"Mooring layout {self.layout!r}, water depth {self.depth:g} m"]
        out.append(
            f"{'line':>4} {'az deg':>7} {'L m':>8} {'T kN':>8} {'H kN':>8} {'V kN':>8} "
            f"{'laid m':>8} {'V_A kN':>8} {'T/MBL':>6}"
        )
        for ln in self.lines:
            out.append(
                f"{ln['line']:>4} {ln['azimuth_deg']:7.1f} {ln['length']:8.1f} "
                f"{ln['pretension'] / 1e3:8.0f} {ln['h'] / 1e3:8.0f} {ln['v'] / 1e3:8.0f} "
                f"{ln['touchdown_length']:8.1f} {ln['anchor_uplift'] / 1e3:8.0f} "
                f"{ln['utilisation']:6.3f}"
            )
        if any(len(ln.get("segments", ())) > 1 for ln in self.lines):
            out.append(
                "Segments (from the anchor): tension at the lower and upper end, laid length, "
                "T_max/MBL; touchdown point as horizontal distance from the anchor"
            )
            for ln in self.lines:
                td = ln.get("touchdown_segment")
                where = (
                    f"touchdown in segment {td}, {ln['touchdown_distance']:.1f} m from the anchor"
                    if td is not None
                    else "no seabed contact"
                )
                out.append(f"  line {ln['line']}: {where}")
                for sg in ln.get("segments", ()):
                    out.append(
                        f"    {sg['segment']:>2} {sg['name']:28s} {sg['length']:7.1f} m "
                        f"{sg['t_bottom'] / 1e3:7.0f} -> {sg['t_top'] / 1e3:7.0f} kN, "
                        f"laid {sg['laid']:6.1f} m, {sg['utilisation']:.3f} MBL"
                    )
        out.append("Stiffness at rest (earth-fixed, about CO) [N/m, N/rad, N m/m, N m/rad]:")
        for row in self.stiffness:
            out.append("  " + " ".join(f"{v:11.4g}" for v in row))
        if self.periods:
            out.append("Moored natural periods: " + ", ".join(
                f"{k} {v:.1f} s" for k, v in self.periods.items()))  # fmt: skip
        for o in self.offset_at_mbl:
            off = "not within the water depth" if o["offset"] is None or not math.isfinite(
                o["offset"]) else f"{o['offset']:.1f} m (line {o['line']})"  # fmt: skip
            out.append(f"Offset at MBL towards {o['direction_deg']:5.1f} deg: {off}")
        if self.load is not None:
            out.append(f"Mean load (earth-fixed, {self.dofs} DOF): {self.load}")
            for c in self.cases:
                what = "intact" if c["broken"] is None else f"line {c['broken']} broken"
                out.append(
                    f"  {what:16s} offset {c['offset']:6.2f} m, yaw {c['yaw_deg']:6.2f} deg, "
                    f"T_max {c['t_max'] / 1e3:6.0f} kN (line {c['line_max']}, "
                    f"{c['utilisation']:.3f} MBL)"
                )
        for w in self.warnings:
            out.append(f"WARNING: {w}")
        return "\n".join(out)


def mooring_report(
    system: MooringSystem,
    *,
    M: Array | None = None,
    G: Array | None = None,
    load: Array | None = None,
    dofs: int = 3,
    directions_deg: tuple[float, ...] = MBL_DIRECTIONS_DEG,
) -> MooringReport:
    """Quasi-static report of a layout.

    Parameters
    ----------
    system : MooringSystem
    M, G : (6, 6) arrays, optional
        Vessel total mass (M_RB + M_A) and hydrostatic restoring, for the moored periods
        (``K v = w^2 M v`` with K = G + G_mo, ``posmoor.vessel.calibrate.natural_modes``) and
        the 6-DOF equilibria. [kg, kg m, kg m^2], [N/m, N, N m]
    load : (3,) or (6,) array, optional
        Mean environmental load about CO, fixed in earth (NED) axes (``equilibrium``'s
        default: it stays put as the rig yaws). [N, N m]
    dofs : {3, 6}
        Equilibrium DOFs for the load cases.
    directions_deg : tuple of float
        Offset directions for the offset at MBL (clockwise from North). [deg]
    """
    from posmoor.mooring.composition import line_details

    states = system.line_states(np.zeros(6))
    details = line_details(system)
    mbl = system.mbl
    az = np.degrees(np.arctan2(system.anchors[:, 1], system.anchors[:, 0])) % 360.0
    lines = []
    for i, s in enumerate(states):
        lines.append({
            "line": i + 1, "azimuth_deg": float(az[i]), "length": system.lines[i].length,
            "pretension": s.t_fair, "h": s.h, "v": s.v, "touchdown_length": s.laid_length,
            "anchor_uplift": s.v_a, "uplift_angle_deg": s.uplift_angle_deg,
            "anchor_tension": s.t_anchor, "mbl": float(mbl[i]),
            "utilisation": s.t_fair / float(mbl[i]), "active": s.active,
        })  # fmt: skip
        if details[i] is not None:
            lines[-1].update(details[i])
    K = system.stiffness()
    periods: dict[str, float] = {}
    if M is not None and G is not None:
        from posmoor.vessel.calibrate import natural_modes

        modes = natural_modes(np.asarray(M), np.asarray(G) + K)
        periods = {DOF_NAMES[d]: modes[d].period for d in sorted(modes)}
    offs = []
    for d in directions_deg:
        off, k = system.offset_at_mbl(d)
        offs.append({"direction_deg": d, "offset": off, "line": k + 1 if k >= 0 else None})
    cases = []
    load_list = None
    if load is not None:
        load_arr = np.asarray(load, dtype=float)
        load_list = load_arr.tolist()
        cases = system.failure_cases(load_arr, G=G, dofs=dofs)
    return MooringReport(
        layout=system.name, depth=system.depth, lines=lines, stiffness=K, periods=periods,
        offset_at_mbl=offs, load=load_list, dofs=dofs, cases=cases,
        warnings=system.diagnostics(),
    )  # fmt: skip


def _curve_points(system: MooringSystem, x: Array, direction: float | None, yaw: bool):
    """``offset_curve`` point by point; NaN where a catenary passes its strain limit."""
    force = np.full((x.size, 6), np.nan)
    tf = np.full((x.size, system.n_lines), np.nan)
    for k, v in enumerate(x):
        try:
            c = system.offset_curve(np.array([v]), direction, yaw=yaw)
        except (RuntimeError, ValueError):
            continue  # beyond the strain at which the elastic catenary converges: past MBL
        force[k], tf[k] = c["force"][0], c["t_fair"][0]
    return force, tf


def offset_tension_figure(
    system: MooringSystem,
    *,
    max_offset: float | None = None,
    max_yaw_deg: float = 10.0,
    n: int = 61,
) -> Figure:
    """Offset-tension curves (surge, sway, yaw): restoring load and each line's tension.

    Parameters
    ----------
    system : MooringSystem
    max_offset : float, optional
        Largest offset each way. Default: 10 % past the largest offset at which a line reaches
        its MBL along North and East, both signs (``offset_at_mbl``), at most the water depth,
        so that every curve reaches MBL. [m]
    max_yaw_deg : float
        Largest yaw each way. [deg]
    n : int
        Points per curve.

    Returns
    -------
    matplotlib.figure.Figure
        2 x 3 axes: restoring [MN, MN m] above, fairlead tension [kN] with each line's MBL
        and the offsets at MBL marked below.
    """
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    at_mbl = {d: system.offset_at_mbl(d)[0] for d in (0.0, 90.0, 180.0, 270.0)}
    if max_offset is None:
        finite = [o for o in at_mbl.values() if np.isfinite(o)]
        max_offset = min(1.1 * max(finite), system.depth) if finite else 0.15 * system.depth
    off = np.linspace(-max_offset, max_offset, n)
    yaw = np.radians(np.linspace(-max_yaw_deg, max_yaw_deg, n))
    fig = Figure(figsize=(13, 7), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, 3, sharex="col")
    specs = [("surge", off, 0.0, False, 0, "x offset (North) [m]", "X [MN]", (0.0, 180.0)),
             ("sway", off, 90.0, False, 1, "y offset (East) [m]", "Y [MN]", (90.0, 270.0)),
             ("yaw", yaw, None, True, 5, "yaw [deg]", "N [MN m]", None)]  # fmt: skip
    mbl = system.mbl
    for j, (title, x, d, is_yaw, dof, xl, yl, dirs) in enumerate(specs):
        force, tf = _curve_points(system, x, d, is_yaw)
        xp = np.degrees(x) if is_yaw else x
        axes[0, j].plot(xp, force[:, dof] * 1e-6, "k")
        axes[0, j].set_ylabel(f"restoring {yl}")
        axes[0, j].set_title(f"{system.name}: {title}")
        for i in range(system.n_lines):
            axes[1, j].plot(xp, tf[:, i] / 1e3, lw=1.0, label=f"line {i + 1}")
        for m in np.unique(mbl):
            axes[1, j].axhline(m / 1e3, color="r", ls="--", label="MBL")
        if dirs is not None:
            for sign, dd in zip((1.0, -1.0), dirs, strict=True):
                o = at_mbl[dd]
                if np.isfinite(o) and o <= max_offset:
                    for ax in axes[:, j]:
                        lbl = "offset at MBL" if sign > 0 and ax is axes[1, j] else None
                        ax.axvline(sign * o, color="tab:gray", ls=":", label=lbl)
        axes[1, j].set_xlabel(xl)
        axes[1, j].set_ylabel("fairlead tension [kN]")
        for ax in axes[:, j]:
            ax.grid(True, alpha=0.3)
    axes[1, 2].legend(fontsize=7, ncol=2)
    axes[1, 0].legend(
        [h for h in axes[1, 0].get_lines() if h.get_label() in ("MBL", "offset at MBL")],
        ["MBL", "offset at MBL"],
        fontsize=7,
    )
    fig.suptitle(f"offset-tension curves of {system.name} (other DOFs at rest), out to MBL")
    return fig


def plot_offset_tension(
    system: MooringSystem,
    path: str | Path,
    *,
    max_offset: float | None = None,
    max_yaw_deg: float = 10.0,
    n: int = 61,
) -> Path:
    """Offset-tension curves out to MBL as PNG (see :func:`offset_tension_figure`)."""
    fig = offset_tension_figure(system, max_offset=max_offset, max_yaw_deg=max_yaw_deg, n=n)
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path


def plot_plan(
    system: MooringSystem, path: str | Path, hull_half: tuple[float, float] | None = (59.25, 47.75)
) -> Path:
    """Plan view of the spread (East to the right, North up), hull outline and line numbers."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(12, 6))
    for a_, zoom in ((ax, False), (ax2, True)):
        for i in range(system.n_lines):
            f, an = system.fairleads_body[i], system.anchors[i]
            style = "b-" if system.active[i] else "r:"
            # East (NED y) on the horizontal axis, North (NED x) up.
            a_.plot([f[1], an[1]], [f[0], an[0]], style, lw=1)
            a_.plot(an[1], an[0], "ks", ms=4)
            a_.plot(f[1], f[0], "bo", ms=3)
            # Zoomed: label a little way along the line, so lines sharing a corner separate.
            tx = f + 0.02 * (an - f) if zoom else an
            a_.annotate(str(i + 1), (tx[1], tx[0]), textcoords="offset points", xytext=(4, 4))
        if hull_half is not None:
            hx, hy = hull_half
            a_.plot([-hy, hy, hy, -hy, -hy], [-hx, -hx, hx, hx, -hx], "k-", lw=1.5)
        a_.set_aspect("equal")
        a_.set_xlabel("East [m]")
        a_.set_ylabel("North [m]")
        a_.grid(True, alpha=0.3)
        if zoom and hull_half is not None:
            r = 1.6 * max(hull_half)
            a_.set_xlim(-r, r)
            a_.set_ylim(-r, r)
    ax.set_title(f"{system.name}: spread in plan (rig heading North)")
    ax2.set_title("fairleads")
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
