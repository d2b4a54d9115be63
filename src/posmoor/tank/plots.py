"""Figure of ``posmoor tank compare``: measured against simulated, per measured DOF."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from posmoor.tank.compare import DOF

UNITS = ("m", "m", "m", "deg", "deg", "deg")


def plot_compare(series: dict, path: str | Path, window: float = 60.0) -> Path:
    """Measured against simulated: a time-series window per measured DOF and, for a wave
    test, the response spectra and the H1 RAO amplitudes (with the measured coherence).

    Parameters
    ----------
    series : dict
        The second return of :func:`posmoor.tank.compare.compare_record`.
    path : str or Path
        PNG to write.
    window : float
        Length of the time-series window shown, from the end of the record. [s]

    Returns
    -------
    Path
    """
    from posmoor.analysis.spectra import response_spectrum

    t, em, es = series["t"], series["eta_measured"], series["eta_simulated"]
    have = [k for k in range(6) if not np.all(np.isnan(em[:, k]))]
    waves = series["wave_elevation"] is not None
    ncol = 3 if waves else 1
    fig = Figure(figsize=(4.2 * ncol + 1, 2.4 * len(have) + 0.6), constrained_layout=True)
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(have), ncol, squeeze=False)
    sel = t >= t[-1] - window if waves else t <= t[0] + window
    for row, k in zip(axes, have, strict=True):
        f = np.rad2deg(1.0) if k >= 3 else 1.0
        u = UNITS[k]
        ax = row[0]
        ax.plot(t[sel], f * em[sel, k], "k", lw=0.9, label="measured")
        ax.plot(t[sel], f * es[sel, k], "C1", lw=0.9, ls="--", label="simulated")
        ax.set_ylabel(f"{DOF[k]} [{u}]")
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        if k == have[0]:
            ax.legend(fontsize=8)
        if not waves:
            continue
        r = series["rao"][DOF[k]]
        lo, hi = series["omega_band"]
        w, sm = response_spectrum(t, f * em[:, k])
        _, ss = response_spectrum(t, f * es[:, k])
        row[1].plot(w, sm, "k", lw=0.9)
        row[1].plot(w, ss, "C1", lw=0.9, ls="--")
        row[1].set_xlim(0, 1.2 * hi)
        row[1].set_ylabel(f"S [{u}$^2$ s/rad]")
        row[1].set_xlabel("omega [rad/s]")
        row[1].grid(alpha=0.3)
        ax2 = row[2]
        # H1 only inside the reconstructed sea's band: outside it is noise over noise
        b = (r["omega"] >= lo) & (r["omega"] <= hi)
        ax2.plot(r["omega"][b], f * r["H_measured"][b], "k", lw=0.9)
        ax2.plot(r["omega"][b], f * r["H_simulated"][b], "C1", lw=0.9, ls="--")
        ax2.set_xlim(row[1].get_xlim())
        ax2.set_ylabel(f"|H1| [{u}/m]")
        ax2.set_xlabel("omega [rad/s]")
        ax2.grid(alpha=0.3)
        tw = ax2.twinx()
        tw.plot(r["omega"], r["coherence"], "C0", lw=0.6, alpha=0.6)
        tw.set_ylim(0, 1.05)
        tw.set_ylabel("coherence (measured)", color="C0", fontsize=8)
    fig.suptitle("tank compare: measured (black) and simulated (dashed)", fontsize=10)
    path = Path(path)
    fig.savefig(path, dpi=110)
    return path
