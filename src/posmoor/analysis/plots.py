"""Standard figures of a results dataset: motions, footprint, spectra, line tensions, thrusters.

Object-oriented matplotlib on the Agg canvas (no pyplot state), so figures can be made in
worker processes and saved as PNG; the response spectra follow thesis Figs. 4.10-4.11.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from numpy.typing import ArrayLike, NDArray

from posmoor.analysis.spectra import response_spectrum
from posmoor.analysis.summary import startup_mask

Array = NDArray[np.float64]

TRANSLATIONS = ("surge", "sway", "heave")
ROTATIONS = ("roll", "pitch", "yaw")
_RAD2DEG = 180.0 / np.pi


def _figure(width: float, height: float) -> Figure:
    fig = Figure(figsize=(width, height), layout="constrained")
    # Attach Agg explicitly: the figure renders and saves without pyplot or a GUI backend.
    FigureCanvasAgg(fig)
    return fig


def _dof_series(ds: xr.Dataset, variable: str, dof: str) -> tuple[Array, str]:
    """One DOF of ``variable`` in display units (rotations in degrees) and its unit label."""
    x = np.asarray(ds[variable].sel(dof=dof).values, dtype=float)
    is_rot = dof in ROTATIONS
    base = {"eta": ("m", "deg"), "nu": ("m/s", "deg/s")}.get(variable)
    if base is None:
        # Loads: N and N m are kept as they are (no conversion of rotational loads).
        unit = "N m" if is_rot else "N"
        return x, unit
    return (x * _RAD2DEG, base[1]) if is_rot else (x, base[0])


def run_title(ds: xr.Dataset) -> str:
    """``scenario: Hs x m, Tp y s, seed n`` from a results dataset's attributes."""
    import yaml

    sc = yaml.safe_load(ds.attrs.get("scenario", "") or "") or {}
    name = sc.get("name", "posmoor run")
    waves = sc.get("waves") or {}
    parts = [str(name)]
    if waves.get("spectrum", "none") != "none" and waves.get("hs"):
        parts.append(f"Hs {float(waves['hs']):g} m, Tp {float(waves['tp']):g} s")
    else:
        parts.append("no waves")
    parts.append(f"seed {ds.attrs.get('seed', sc.get('seed', '?'))}")
    return ", ".join(parts)


def _startup(ds: xr.Dataset) -> float:
    return float(ds.attrs.get("startup_s", 0.0))


def _events(ds: xr.Dataset) -> list[tuple[float, str]]:
    import json

    return [(float(t), str(x)) for t, x in json.loads(ds.attrs.get("events", "[]") or "[]")]


def mark_time_axes(ax: Axes, ds: xr.Dataset, label: bool = False) -> None:
    """Shade the excluded start-up and mark the run's events on a time axes.

    Parameters
    ----------
    ax : Axes
        Axes with time [s] on x.
    ds : xarray.Dataset
        Results with attributes ``startup_s`` [s], ``ramp_s`` [s] (a dotted line at the end
        of the load ramp) and ``events``.
    label : bool
        Give the artists legend labels (one axes per figure does).
    """
    t0 = float(ds["time"].values[0]) if ds["time"].size else 0.0
    ts = _startup(ds)
    if ts > 0.0:
        ax.axvspan(
            t0,
            t0 + ts,
            color="0.85",
            zorder=0,
            label="start-up (excluded from statistics)" if label else None,
        )
    ramp = float(ds.attrs.get("ramp_s", 0.0))
    if ramp > 0.0:  # the dynamic loads are fully on from here (inside the start-up)
        ax.axvline(
            t0 + ramp, color="0.45", ls=":", lw=1.0, label="end of the load ramp" if label else None
        )
    t1 = float(ds["time"].values[-1]) if ds["time"].size else t0
    for k, (te, text) in enumerate(_events(ds)):
        # a figure label, not the log: without the values in brackets, at most 70 characters
        # (a long alarm text once squeezed the axes to nothing)
        text = text.split(" [", 1)[0]
        text = text if len(text) <= 70 else text[:67] + "..."
        ax.axvline(te, color="tab:red", ls="--", lw=1.0, label=text if label else None)
        if label:
            # in the right half the text goes left of its line, so it stays inside the axes;
            # kept out of the layout (a label running past the figure squeezed the axes)
            right = t1 > t0 and (te - t0) / (t1 - t0) > 0.5
            ax.annotate(
                text,
                (te, 1.0),
                xycoords=("data", "axes fraction"),
                xytext=(-3 if right else 3, -10 - 10 * k),
                textcoords="offset points",
                ha="right" if right else "left",
                fontsize=7,
                color="tab:red",
                annotation_clip=False,
            ).set_in_layout(False)


def plot_timeseries(ds: xr.Dataset, variable: str = "eta") -> Figure:
    """Six panels of a 6-DOF variable against time: translations left, rotations right.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with dimension ``time`` [s] and coordinate ``dof`` (conventions.md).
    variable : str
        ``eta`` (positions [m], Euler angles shown in [deg]), ``nu`` ([m/s], [deg/s]) or a
        ``tau_*`` load ([N], [N m]).

    Returns
    -------
    matplotlib.figure.Figure
        3 x 2 axes, shared time axis.
    """
    fig = _figure(11.0, 7.5)
    axes = fig.subplots(3, 2, sharex=True)
    t = np.asarray(ds["time"].values, dtype=float)
    for col, group in enumerate((TRANSLATIONS, ROTATIONS)):
        for row, dof in enumerate(group):
            ax = axes[row, col]
            x, unit = _dof_series(ds, variable, dof)
            ax.plot(t, x, lw=0.8)
            mark_time_axes(ax, ds, label=(row, col) == (0, 0))
            ax.set_ylabel(f"{dof} [{unit}]")
            ax.grid(True, alpha=0.3)
        axes[-1, col].set_xlabel("time [s]")
    if _startup(ds) > 0.0 or _events(ds):
        axes[0, 0].legend(loc="best", fontsize=7)
    fig.suptitle(f"{run_title(ds)}\n{variable} (NED; rotations in degrees)")
    return fig


#: Offset limits drawn on the footprint, as fractions of the water depth (the usual
#: connected-riser operating and survival limits of a drilling semi; say so in the legend).
OFFSET_LIMITS_OF_DEPTH = (0.05, 0.10)


def _circle(ax: Axes, r: float, **kw) -> None:
    a = np.linspace(0.0, 2.0 * np.pi, 181)
    ax.plot(r * np.sin(a), r * np.cos(a), **kw)


def _setpoint(ds: xr.Dataset) -> tuple[float, float] | None:
    import yaml

    sc = yaml.safe_load(ds.attrs.get("scenario", "") or "") or {}
    ctrl = sc.get("control") or {}
    if not ctrl or ctrl.get("mode", "passive") == "passive":
        return None
    sp = (ctrl.get("reference") or {}).get("setpoint", [0.0, 0.0])
    return float(sp[0]), float(sp[1])


def plot_footprint(ds: xr.Dataset, n_arrows: int = 12) -> Figure:
    """Horizontal trace of the rig as a chart: East to the right, North up, with headings.

    NED x (North) goes on the vertical axis and y (East) on the horizontal one, so the plot
    reads like a nautical chart rather than like the x-y axes of the state vector. Arrows
    point along the heading psi (clockwise from North) at ``n_arrows`` evenly spaced times.
    The first axes (the trace, zoomed) also shows the static equilibrium
    (``equilibrium_north_m``) and the setpoint of a holding controller; when the dataset knows
    the water depth or the offset at MBL, a second axes draws the trace against offset-limit
    circles at :data:`OFFSET_LIMITS_OF_DEPTH` of the depth and the offset at which a line
    reaches its MBL (``offset_at_mbl_m``); with anchors (``anchor_north``/``anchor_east``) a
    last axes draws the whole spread.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with ``eta`` (time, dof). [m, rad]
    n_arrows : int
        Number of heading arrows.

    Returns
    -------
    matplotlib.figure.Figure
        Axes: trace, [limits], [spread]; equal aspect.
    """
    north = np.asarray(ds["eta"].sel(dof="surge").values, dtype=float)
    east = np.asarray(ds["eta"].sel(dof="sway").values, dtype=float)
    psi = np.asarray(ds["eta"].sel(dof="yaw").values, dtype=float)
    spread = "anchor_north" in ds and "anchor_east" in ds
    limits = "water_depth_m" in ds.attrs or "offset_at_mbl_m" in ds.attrs
    n_ax = 1 + int(limits) + int(spread)

    fig = _figure(7.0 if n_ax == 1 else 6.0 * n_ax, 7.0 if n_ax == 1 else 6.5)
    axes = list(np.atleast_1d(fig.subplots(1, n_ax))) if n_ax > 1 else [fig.subplots()]
    ax = axes[0]
    ax.plot(east, north, lw=0.8, label="trace")
    # Start and end above the equilibrium diamond: a run that starts at the equilibrium would
    # otherwise hide its start marker under it.
    ax.plot(east[0], north[0], "o", color="tab:green", label="start", zorder=4)
    ax.plot(east[-1], north[-1], "s", color="tab:red", label="end", zorder=4)

    extent = max(float(np.ptp(east)), float(np.ptp(north)))
    length = 0.1 * extent if extent > 0.0 else 1.0
    k = np.linspace(0, north.size - 1, max(n_arrows, 1)).astype(int)
    # Heading psi from North, clockwise: the bow points (East, North) = (sin psi, cos psi).
    ax.quiver(
        east[k],
        north[k],
        length * np.sin(psi[k]),
        length * np.cos(psi[k]),
        angles="xy",
        scale_units="xy",
        scale=1.0,
        width=0.004,
        color="tab:orange",
    )
    # Legends have no handler for quiver arrows: stand in with an arrow-shaped marker.
    ax.plot([], [], ls="", marker=r"$\rightarrow$", ms=12, color="tab:orange", label="heading")
    if "equilibrium_north_m" in ds.attrs:
        ax.plot(
            ds.attrs["equilibrium_east_m"],
            ds.attrs["equilibrium_north_m"],
            "D",
            color="k",
            mfc="none",
            ms=11,
            mew=1.5,
            zorder=3,
            label="static equilibrium (mean loads)",
        )
    sp = _setpoint(ds)
    if sp is not None:
        ax.plot(sp[1], sp[0], "P", color="tab:purple", ms=9, label="setpoint")
    ax.set_xlabel("East, y [m]")
    ax.set_ylabel("North, x [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=7)
    ax.set_title("Footprint (chart view: North up, East right)")
    # Keep the arrows inside the view when the trace is smaller than they are.
    ax.margins(0.15)
    depth = ds.attrs.get("water_depth_m")
    if limits:
        al = axes[1]
        al.plot(east, north, lw=0.8, label="trace")
        if "equilibrium_north_m" in ds.attrs:
            al.plot(ds.attrs["equilibrium_east_m"], ds.attrs["equilibrium_north_m"], "D", color="k")
        if depth is not None:
            for frac, ls in zip(OFFSET_LIMITS_OF_DEPTH, (":", "--"), strict=True):
                _circle(
                    al,
                    frac * float(depth),
                    color="tab:gray",
                    ls=ls,
                    lw=1.0,
                    label=f"offset limit {100 * frac:g} % of depth ({frac * float(depth):.0f} m)",
                )
        if "offset_at_mbl_m" in ds.attrs:
            r = float(ds.attrs["offset_at_mbl_m"])
            _circle(al, r, color="tab:red", lw=1.0, label=f"a line reaches MBL ({r:.1f} m)")
        al.set_xlabel("East, y [m]")
        al.set_ylabel("North, x [m]")
        al.set_aspect("equal", adjustable="datalim")
        al.grid(True, alpha=0.3)
        al.legend(loc="best", fontsize=7)
        al.set_title("Offset against the limits (from the mooring centre)")
    if spread:
        a2 = axes[-1]
        an, ae = ds["anchor_north"].values, ds["anchor_east"].values
        en, ee = float(np.mean(north)), float(np.mean(east))
        for i, (n_, e_) in enumerate(zip(an, ae, strict=True)):
            a2.plot([ee, e_], [en, n_], "-", color="tab:blue", lw=0.8)
            a2.plot(e_, n_, "ks", ms=4)
            a2.annotate(f"{i + 1}", (e_, n_), textcoords="offset points", xytext=(4, 4))
        a2.plot([], [], "ks", ms=4, label="anchors (line numbers)")
        a2.plot(east, north, lw=0.8, color="tab:orange", label="trace")
        if depth is not None:
            _circle(a2, max(OFFSET_LIMITS_OF_DEPTH) * float(depth), color="tab:gray", ls="--")
        a2.set_xlabel("East, y [m]")
        a2.set_ylabel("North, x [m]")
        a2.set_aspect("equal", adjustable="datalim")
        a2.grid(True, alpha=0.3)
        a2.legend(loc="best", fontsize=7)
        a2.set_title("Spread: anchors and lines (to the mean position)")
    fig.suptitle(run_title(ds))
    return fig


def _band_limit(omega: Array, S: Array, fraction: float = 0.995) -> float:
    """Frequency below which ``fraction`` of the variance of a spectrum lies. [rad/s]"""
    c = np.cumsum(S)
    if c[-1] <= 0.0:
        return float(omega[-1])
    return float(omega[min(np.searchsorted(c, fraction * c[-1]), omega.size - 1)])


def plot_response_spectra(
    ds: xr.Dataset,
    wave_omega: ArrayLike | None = None,
    wave_S: ArrayLike | None = None,
    nperseg: int | None = None,
    omega_max: float | None = None,
) -> Figure:
    """Response spectra of the six DOFs beside the wave spectrum (thesis Figs. 4.10-4.11).

    Parameters
    ----------
    ds : xarray.Dataset
        Results with ``eta`` (time, dof) [m, rad] on a uniform ``time`` [s]; optionally
        ``wave_elevation`` (time) [m], whose Welch spectrum is drawn with the input one.
    wave_omega : array_like, optional
        Frequencies of the input wave spectrum. [rad/s]
    wave_S : array_like, optional
        Input wave spectrum S(omega). [m^2 s/rad] If omitted, the dataset attributes
        ``wave_spectrum_omega``/``wave_spectrum_S`` are used when present.
    nperseg : int, optional
        Welch segment length, see :func:`posmoor.analysis.spectra.response_spectrum`.
    omega_max : float, optional
        Upper limit of the frequency axes. Default: 1.2 times the highest frequency below
        which 99.5 % of any plotted spectrum's variance lies, at most the Nyquist frequency.
        [rad/s]

    Returns
    -------
    matplotlib.figure.Figure
        Six DOF axes (3 x 2), plus a full-width wave axes on top when a wave spectrum or
        ``wave_elevation`` is available. Rotations in [deg^2 s/rad].
    """
    keep = ~startup_mask(ds)
    t = np.asarray(ds["time"].values, dtype=float)[keep]
    if wave_omega is None and "wave_spectrum_omega" in ds.attrs:
        wave_omega, wave_S = ds.attrs["wave_spectrum_omega"], ds.attrs.get("wave_spectrum_S")
    waves: list[tuple[Array, Array, str]] = []
    if wave_omega is not None and wave_S is not None:
        waves.append((np.asarray(wave_omega, float), np.asarray(wave_S, float), "input"))
    if "wave_elevation" in ds:
        w, s = response_spectrum(t, ds["wave_elevation"].values[keep], nperseg=nperseg)
        waves.append((w, s, "wave_elevation (Welch)"))

    spectra: dict[str, tuple[Array, Array, str]] = {}
    for dof in TRANSLATIONS + ROTATIONS:
        x, unit = _dof_series(ds, "eta", dof)
        w, s = response_spectrum(t, x[keep], nperseg=nperseg)
        spectra[dof] = (w, s, unit)

    nyquist = float(np.pi / (t[1] - t[0]))
    if omega_max is None:
        limits = [_band_limit(w, s) for w, s, _ in spectra.values()]
        limits += [_band_limit(w, s) for w, s, _ in waves]
        omega_max = min(1.2 * max(limits), nyquist)

    # Log axes: the slow-drift peak is orders of magnitude above the wave-frequency response.
    positive = [w[w > 0.0] for w, _, _ in spectra.values()] + [w[w > 0.0] for w, _, _ in waves]
    omega_min = min(float(w.min()) for w in positive if w.size)
    marks = _frequency_marks(ds)

    fig = _figure(11.0, 9.5 if waves else 7.5)
    grid = fig.add_gridspec(4 if waves else 3, 2)
    offset = 0
    if waves:
        ax_w = fig.add_subplot(grid[0, :])
        for w, s, label in waves:
            ax_w.loglog(w, s, lw=1.0, label=label)
        ax_w.set_ylabel("wave S [m^2 s/rad]")
        ax_w.set_xlabel("omega [rad/s]")
        ax_w.set_xlim(omega_min, omega_max)
        _decades(ax_w, np.concatenate([s[w <= omega_max] for w, s, _ in waves]))
        _mark_frequencies(ax_w, marks, None, label=True)
        ax_w.legend(loc="best", fontsize=7)
        ax_w.grid(True, which="both", alpha=0.3)
        offset = 1
    for col, group in enumerate((TRANSLATIONS, ROTATIONS)):
        for row, dof in enumerate(group):
            ax: Axes = fig.add_subplot(grid[row + offset, col])
            w, s, unit = spectra[dof]
            ok = w > 0.0
            ax.loglog(w[ok], s[ok], lw=1.0)
            ax.set_xlim(omega_min, omega_max)
            _decades(ax, s[ok & (w <= omega_max)])
            _mark_frequencies(ax, marks, dof, label=not waves and (row, col) == (0, 0))
            ax.set_ylabel(f"{dof} S [{unit}^2 s/rad]")
            ax.grid(True, which="both", alpha=0.3)
            if row == len(group) - 1:
                ax.set_xlabel("omega [rad/s]")
    fig.suptitle(
        f"{run_title(ds)}\nResponse spectra of eta (one-sided, about the mean; start-up "
        "excluded; dotted: natural frequencies, dashed: wave peak)"
    )
    return fig


#: Decades of spectral density shown below the peak of a log spectrum axes.
DECADES = 6


def _decades(ax: Axes, s: Array) -> None:
    """Show :data:`DECADES` decades below the peak (the Welch noise floor is not of interest)."""
    s = s[np.isfinite(s) & (s > 0.0)]
    if s.size:
        top = float(s.max())
        ax.set_ylim(top * 10.0**-DECADES, 3.0 * top)


def _frequency_marks(ds: xr.Dataset) -> dict[str, float]:
    """Natural frequencies by DOF and the wave peak ``"wave peak"`` [rad/s] a dataset states."""
    import yaml

    out = {}
    for dof in TRANSLATIONS + ROTATIONS:
        T = float(ds.attrs.get(f"natural_period_{dof}_s", np.inf))
        if np.isfinite(T) and T > 0.0:
            out[dof] = 2.0 * np.pi / T
    sc = yaml.safe_load(ds.attrs.get("scenario", "") or "") or {}
    waves = sc.get("waves") or {}
    if waves.get("spectrum", "none") != "none" and waves.get("hs") and waves.get("tp"):
        out["wave peak"] = 2.0 * np.pi / float(waves["tp"])
    return out


def _mark_frequencies(ax: Axes, marks: dict[str, float], dof: str | None, label: bool) -> None:
    """The wave peak on every axes; a DOF's own natural frequency on its axes (all on waves)."""
    for name, w in marks.items():
        if name == "wave peak":
            ax.axvline(w, color="tab:blue", ls="--", lw=0.8, label="wave peak" if label else None)
        elif dof is None or name == dof:
            ax.axvline(
                w, color="tab:red", ls=":", lw=1.0, label=f"natural {name}" if label else None
            )
            if dof is not None:
                ax.annotate(
                    f"T_n {2 * np.pi / w:.0f} s" if w < 0.5 else f"T_n {2 * np.pi / w:.1f} s",
                    (w, 1.0),
                    xycoords=("data", "axes fraction"),
                    xytext=(3, -12),
                    textcoords="offset points",
                    fontsize=7,
                    color="tab:red",
                )


def plot_line_tensions(ds: xr.Dataset, variable: str = "line_tension_fairlead") -> Figure:
    """Each line's tension against time beside its MBL, start-up and events marked.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with ``variable`` (time, line) [N]; optionally ``line_mbl`` (line) [N].
    variable : str
        ``line_tension_fairlead`` or ``line_tension_anchor``.

    Returns
    -------
    matplotlib.figure.Figure
        One axes per line (two columns), tension in [kN], y from 0 to past the MBL.
    """
    da = ds[variable].transpose("time", "line")
    t = np.asarray(ds["time"].values, dtype=float)
    n = da.shape[1]
    rows = int(np.ceil(n / 2))
    fig = _figure(11.0, 1.6 * rows + 1.2)
    axes = np.atleast_2d(fig.subplots(rows, 2 if n > 1 else 1, sharex=True, squeeze=False))
    mbl = ds["line_mbl"].values if "line_mbl" in ds else None
    labels = da["line"].values if "line" in da.coords else np.arange(1, n + 1)
    where = "fairlead" if variable.endswith("fairlead") else "anchor"
    for i in range(rows * axes.shape[1]):
        ax = axes.flat[i]
        if i >= n:
            ax.set_visible(False)
            continue
        x = np.asarray(da.values[:, i], dtype=float) / 1e3
        ax.plot(t, x, lw=0.7, label=f"{where} tension")
        mark_time_axes(ax, ds, label=i == 0)
        top = np.nanmax(x) if np.isfinite(x).any() else 1.0
        if mbl is not None:
            ax.axhline(mbl[i] / 1e3, color="tab:red", lw=1.0, label="MBL" if i == 0 else None)
            top = max(top, mbl[i] / 1e3)
        ax.set_ylim(0.0, 1.08 * top)
        ax.set_ylabel(f"line {labels[i]} [kN]")
        ax.grid(True, alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("time [s]")
    axes.flat[0].legend(loc="lower right", fontsize=7)
    fig.suptitle(f"{run_title(ds)}\nline tension at the {where} against MBL")
    return fig


def plot_thrusters(ds: xr.Dataset) -> Figure:
    """Thrust and power of every thruster against time, start-up and events marked.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with ``thrust`` (time, thruster) [N] and optionally ``power`` [W].

    Returns
    -------
    matplotlib.figure.Figure
        Thrust [kN] on top, power [kW] below (with the total), one line per thruster.
    """
    t = np.asarray(ds["time"].values, dtype=float)
    names = [v for v in ("thrust", "power") if v in ds]
    fig = _figure(11.0, 3.2 * len(names) + 0.8)
    axes = np.atleast_1d(fig.subplots(len(names), 1, sharex=True, squeeze=False)[:, 0])
    for ax, name in zip(axes, names, strict=True):
        da = ds[name].transpose("time", "thruster")
        labels = da["thruster"].values if "thruster" in da.coords else range(1, da.shape[1] + 1)
        scale, unit = (1e-3, "kN") if name == "thrust" else (1e-3, "kW")
        for j, lab in enumerate(labels):
            ax.plot(t, da.values[:, j] * scale, lw=0.7, label=f"thruster {lab}")
        if name == "power":
            ax.plot(t, np.nansum(da.values, axis=1) * scale, "k", lw=1.0, label="total")
        mark_time_axes(ax, ds, label=ax is axes[0])
        ax.set_ylabel(f"{name} [{unit}]")
        ax.grid(True, alpha=0.3)
        # beside the axes: with the start-up, ramp and event entries a legend inside covered
        # the traces and ran past the figure's left edge
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=7)
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(f"{run_title(ds)}\nthrust and power per thruster")
    return fig


def plot_weather(ds: xr.Dataset, window_periods: float = 20.0) -> Figure:
    """The weather the run followed (a ``weather`` history or the console's operator).

    Top: the intended Hs [m] (``weather_hs``) and, where ``wave_elevation`` is recorded, the
    realised ``4 sqrt(var(zeta))`` over a moving window of ``window_periods`` peak periods
    (Hs = 4 sigma of a narrow-band sea, DNV-RP-C205 3.5.1), with Tp [s] on the right axis.
    Bottom: the mean wind and the current speed [m/s]. Start-up and events marked.

    Parameters
    ----------
    ds : xarray.Dataset
        Results with ``weather_hs`` (and optionally ``weather_tp``, ``weather_wind_speed``,
        ``weather_current_speed``, ``wave_elevation``) against ``time`` [s].
    window_periods : float
        Length of the moving window of the realised Hs, in peak periods. [-]

    Returns
    -------
    matplotlib.figure.Figure
        2 axes, shared time axis.
    """
    fig = _figure(11.0, 5.5)
    ax, ax2 = fig.subplots(2, 1, sharex=True)
    t = np.asarray(ds["time"].values, dtype=float)
    hs = np.asarray(ds["weather_hs"].values, dtype=float)
    ax.plot(t, hs, color="tab:blue", lw=1.2, label="Hs (intended)")
    if "wave_elevation" in ds and t.size > 2:
        z = np.asarray(ds["wave_elevation"].values, dtype=float)
        tp = float(np.nanmedian(ds["weather_tp"].values)) if "weather_tp" in ds else 10.0
        n = int(round(window_periods * tp / float(np.median(np.diff(t)))))
        if 2 < n < z.size:
            k = np.ones(n) / n
            var = np.convolve(z * z, k, "valid") - np.convolve(z, k, "valid") ** 2
            tc = t[n // 2 : n // 2 + var.size]
            ax.plot(tc, 4.0 * np.sqrt(np.maximum(var, 0.0)), color="tab:cyan", lw=0.8,
                    label=f"4 std(wave elevation), {window_periods:g} Tp window")  # fmt: skip
    ax.set_ylabel("Hs [m]")
    ax.set_ylim(0.0, 1.6 * max(float(np.nanmax(hs)), 1e-3))  # room for the legend below
    if "weather_tp" in ds:
        axr = ax.twinx()
        tp_v = np.asarray(ds["weather_tp"].values, dtype=float)
        axr.plot(t, tp_v, color="tab:orange", lw=1.0, ls="--")
        axr.set_ylim(0.0, 1.6 * float(np.nanmax(tp_v)))
        axr.set_ylabel("Tp [s] (dashed)", color="tab:orange")
    mark_time_axes(ax, ds, label=True)
    ax.legend(loc="lower right", fontsize=7)
    ax.grid(True, alpha=0.3)
    for name, label, col in (
        ("weather_wind_speed", "mean wind", "0.3"),
        ("weather_current_speed", "current", "tab:green"),
    ):
        if name in ds:
            ax2.plot(t, ds[name].values, color=col, lw=1.0, label=label)
    mark_time_axes(ax2, ds)
    ax2.set_ylabel("speed [m/s]")
    ax2.set_ylim(bottom=0.0)
    ax2.set_xlabel("time [s]")
    ax2.legend(loc="best", fontsize=7)
    ax2.grid(True, alpha=0.3)
    fig.suptitle(f"{run_title(ds)}\nweather followed by the run")
    return fig


def plot_all(
    ds: xr.Dataset,
    outdir: str | Path,
    wave_omega: ArrayLike | None = None,
    wave_S: ArrayLike | None = None,
    dpi: int = 120,
) -> list[Path]:
    """Write the standard figures of a results dataset as PNG files.

    Parameters
    ----------
    ds : xarray.Dataset
        Results (conventions.md, Results).
    outdir : str or Path
        Directory, created if missing.
    wave_omega, wave_S : array_like, optional
        Input wave spectrum for :func:`plot_response_spectra`. [rad/s], [m^2 s/rad]
    dpi : int
        Resolution of the PNG files.

    Returns
    -------
    list of Path
        ``timeseries.png``, ``footprint.png``, ``response_spectra.png`` in ``outdir``, and
        ``line_tensions.png`` with mooring lines, ``thrusters.png`` with thrusters,
        ``weather.png`` when the weather changed during the run (``weather_hs``).
    """
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    figures: list[tuple[str, Callable[[], Figure]]] = [
        ("timeseries.png", lambda: plot_timeseries(ds)),
        ("footprint.png", lambda: plot_footprint(ds)),
        ("response_spectra.png", lambda: plot_response_spectra(ds, wave_omega, wave_S)),
    ]
    if "line_tension_fairlead" in ds:
        figures.append(("line_tensions.png", lambda: plot_line_tensions(ds)))
    if "thrust" in ds:
        figures.append(("thrusters.png", lambda: plot_thrusters(ds)))
    if "weather_hs" in ds:
        figures.append(("weather.png", lambda: plot_weather(ds)))
    paths = []
    for name, make in figures:
        path = out / name
        make().savefig(path, dpi=dpi, format="png")
        paths.append(path)
    return paths
