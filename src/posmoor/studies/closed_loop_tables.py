"""The closed-loop study's tables (docs/closed-loop-study.md) from the JSON of its runs.

:func:`tables_text` gives every table of the page, under ``###`` headings, from the files
:mod:`posmoor.studies.closed_loop_runs` writes (``full.json``, ``model.json``,
``stability.json``; a missing file leaves its tables out); :func:`tables` looks them up by
heading and :func:`band_table` picks rows of a band table.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from pathlib import Path

import numpy as np

from posmoor.studies.closed_loop_runs import BANDS, SEA_STATES
from posmoor.studies.pages import table_sections

__all__ = ["EXTRA_ROWS", "band_table", "tables", "tables_text", "write_tables"]

EXTRA_ROWS = (
    ("max_offset_settled", "Max offset after the first 600 s", "m", "{:.2f}"),
    ("power_max_settled", "Thruster power max after the first 600 s", "kW", "{:.0f}"),
    ("fuel_t_per_day_thrusters", "Fuel, thrusters only", "t/day", "{:.1f}"),
    ("fuel_t_per_day_with_hotel", "Fuel incl. 3 MW hotel load", "t/day", "{:.1f}"),
    ("pitch_power_from_thrust_kW", "Thrust power into pitch, 0.1-0.25 rad/s", "kW", "{:.2f}"),
    ("roll_power_from_thrust_kW", "Thrust power into roll, 0.1-0.25 rad/s", "kW", "{:.2f}"),
    ("surge_velocity_lag_deg", "u_hat lag behind u at the pitch frequency", "deg", "{:.0f}"),
    ("real_time_factor", "Real-time factor (2 runs in parallel)", "-", "{:.0f}"),
)


def _f(v: float | None, fmt: str = "{:.4g}") -> str:
    return "-" if v is None or not np.isfinite(v) else fmt.format(v)


def tables_text(folder: str | Path) -> str:
    """Every table of docs/closed-loop-study.md, from the parts' JSON files in ``folder``.

    Parameters
    ----------
    folder : str or Path
        The study's figures folder (``full.json``, ``model.json``, ``stability.json``).

    Returns
    -------
    str
        Markdown: a ``###`` heading above each table (the text of ``tables.md``).
    """
    from posmoor.studies.compare import METRICS

    out = Path(folder)

    lines: list[str] = []
    if (out / "full.json").exists():
        full = json.loads((out / "full.json").read_text())
        for scen, r in full.items():
            rows = r["rows"]
            lines += [
                f"### {scen} ({SEA_STATES.get(scen, '')}), Table 4.4 style",
                "",
                "| Parameter | " + " | ".join(x["variant"] for x in rows) + " | Unit |",
                "|---|" + "---|" * (len(rows) + 1),
            ]
            for key, label, unit in METRICS:
                lines.append(
                    f"| {label} | " + " | ".join(_f(x[key]) for x in rows) + f" | {unit} |"
                )
            for key, label, unit, fmt in EXTRA_ROWS:
                lines.append(
                    f"| {label} | " + " | ".join(_f(x.get(key), fmt) for x in rows) + f" | {unit} |"
                )
            lines.append("")
            lines += [
                f"### {scen}: standard deviation by frequency band",
                "",
                "| signal | band [rad/s] | " + " | ".join(x["variant"] for x in rows) + " | unit |",
                "|---|---|" + "---|" * (len(rows) + 1),
            ]
            for sig in ("surge", "sway", "roll", "pitch", "X demand", "X delivered", "Y demand"):
                for band in BANDS:
                    vals = [r["bands"][x["variant"]].get(sig, {}).get(band) for x in rows]
                    unit = next(
                        (
                            r["bands"][x["variant"]][sig]["unit"]
                            for x in rows
                            if sig in r["bands"][x["variant"]]
                        ),
                        "",
                    )
                    lines.append(
                        f"| {sig} | {band} | "
                        + " | ".join(_f(v, "{:.3g}") for v in vals)
                        + f" | {unit} |"
                    )
            lines.append("")
    if (out / "model.json").exists():
        m = json.loads((out / "model.json").read_text())
        names = list(m)
        lines += [
            "### model-tank-rpd (1:100, 1080 s = 3 h full scale)",
            "",
            "| quantity | " + " | ".join(names) + " | unit |",
            "|---|" + "---|" * (len(names) + 1),
        ]
        for key, label, unit, fmt in (
            ("roll_band_std", "roll std, 1.0-2.5 rad/s", "deg", "{:.4f}"),
            ("pitch_band_std", "pitch std, 1.0-2.5 rad/s", "deg", "{:.4f}"),
            ("roll_std", "roll std, all", "deg", "{:.3f}"),
            ("pitch_std", "pitch std, all", "deg", "{:.3f}"),
            ("roll_rate_gain", "rate estimate gain at w_n (roll)", "-", "{:.2f}"),
            ("roll_rate_lag_deg", "rate estimate lag at w_n (roll)", "deg", "{:.0f}"),
            ("pitch_rate_lag_deg", "rate estimate lag at w_n (pitch)", "deg", "{:.0f}"),
            ("roll_thruster_gain", "thruster chain gain at w_n (sway)", "-", "{:.2f}"),
            ("roll_thruster_lag_deg", "thruster chain lag at w_n (sway)", "deg", "{:.0f}"),
            ("roll_added_damping_estimate", "added roll damping, 0.2 gain cos(lag)", "-", "{:.3f}"),
            (
                "pitch_added_damping_estimate",
                "added pitch damping, 0.2 gain cos(lag)",
                "-",
                "{:.3f}",
            ),
            ("Y_demand_std_N", "sway demand std", "N", "{:.2f}"),
            ("Y_delivered_std_N", "sway thrust delivered std", "N", "{:.2f}"),
        ):
            lines.append(
                f"| {label} | " + " | ".join(_f(m[n].get(key), fmt) for n in names) + f" | {unit} |"
            )
        lines.append("")
    if (out / "stability.json").exists():
        st = json.loads((out / "stability.json").read_text())
        d = st["default"]
        lines += [
            "### default: closed-loop modes (linear, true states)",
            "",
            "| mode | eigenvalue [1/s] | damping ratio | natural period [s] | "
            "without RPD: damping ratio |",
            "|---|---|---|---|---|",
        ]
        z0 = {x["name"]: x["damping_ratio"] for x in d["modes_without_rpd"]}
        for x in d["modes"]:
            lines.append(
                f"| {x['name']} | {x['real']:.5f} {x['imag']:+.5f}j | "
                f"{x['damping_ratio']:.4f} | {x['natural_period_s']:.1f} | "
                f"{_f(z0.get(x['name']), '{:.4f}')} |"
            )
        lines += [
            "",
            "| gain | design value [N s/rad] | damping sign | d zeta / d gain "
            "[per N s/rad] | unstable at [N s/rad] |",
            "|---|---|---|---|---|",
        ]
        for g in ("d_yp", "d_xq"):
            v = d["rpd"][g]
            lines.append(
                f"| {g} ({v['mode']}) | {d['gains'][g]:.3g} | "
                f"{'+' if v['damping_sign'] > 0 else '-'} | "
                f"{v['dzeta_per_gain']:.3g} | {v['destabilising_gain']:.3g} |"
            )
        lines.append("")
        mv = st["model"]["verdicts"]
        lines += [
            "### model-tank-rpd: linear verdict with the rate signal's gain and lag",
            "",
            "| rate signal | dof | gain | lag [deg] | zeta without RPD | zeta with "
            "RPD | stable | estimate 0.2 gain cos(lag) |",
            "|---|---|---|---|---|---|---|---|",
        ]
        for label, v in mv.items():
            for dof, e in v.items():
                lines.append(
                    f"| {label} | {dof} | {e['gain']:.2f} | {e['lag_deg']:.0f} | "
                    f"{e['zeta_without_rpd']:.3f} | {e['zeta_with_rpd']:.3f} | "
                    f"{'yes' if e['stable_with_rpd'] else 'NO'} | "
                    f"{e['added_damping_estimate']:.3f} |"
                )
        lines.append("")
    return "\n".join(lines)


def write_tables(folder: str | Path) -> Path:
    """Write :func:`tables_text` of ``folder`` to ``folder/tables.md``; returns its path."""
    path = Path(folder) / "tables.md"
    path.write_text(tables_text(folder))
    return path


def tables(text: str) -> Callable[..., str]:
    """``table(heading, k=0)``: the ``k``-th table under ``### heading`` in ``text``.

    Raises
    ------
    KeyError
        No such heading (the part that makes it was not run), naming the headings there are.
    """
    sections = table_sections(text)

    def table(heading: str, k: int = 0) -> str:
        if heading not in sections:
            raise KeyError(f"no table {heading!r}; there are {sorted(map(str, sections))}")
        return sections[heading][k]

    return table


def band_table(
    text: str, scenario: str, signals: Iterable[str], bands: Iterable[str] | None = None
) -> str:
    """Rows of ``scenario``'s band table in ``text`` for ``signals`` and ``bands``, in the
    table's order (``bands``: keys of :data:`~posmoor.studies.closed_loop_runs.BANDS`,
    default all); the header and separator lines kept."""
    table = tables(text)(f"{scenario}: standard deviation by frequency band")
    want_sig, want_band = set(signals), set(BANDS if bands is None else bands)
    head, sep, *rows = table.splitlines()
    kept = []
    for row in rows:
        cells = [c.strip() for c in row.strip("|").split("|")]
        if cells[0] in want_sig and cells[1] in want_band:
            kept.append(row)
    return "\n".join([head, sep, *kept])
