"""``posmoor report PLAN.yaml -o DIR``: the requirements report of a POSMOOR design as one HTML
file with its plots embedded (data URIs), rendered from a Jinja2 template.

Report plan (YAML; paths relative to it): ``name``, ``site`` (``name``, ``water_depth`` [m]),
``layout`` (a posmoor layout or MoorDyn file), ``storm`` (``label``, ``hs`` [m], ``tp`` [s],
``wind_speed`` [m/s], ``current_speed`` [m/s], ``direction_deg`` going to, ``duration`` [s],
``source``), the keys of a check plan (``consequence_class``, ``design_life_years``, ``uls``,
``als``, ``fls``, ``offset_limit``, ``thruster_assistance``), and ``model_test``
(``scale``; the tank is the MCLab of the thesis).
"""

from __future__ import annotations

import base64
import io
import math
import warnings
from pathlib import Path

import numpy as np

__all__ = ["SECTIONS", "build_report"]

SECTIONS = (
    ("site", "Site"),
    ("metocean", "Metocean"),
    ("spread", "Spread"),
    ("static", "Static analysis"),
    ("dynamic", "Dynamic analysis"),
    ("checks", "Code checks"),
    ("thruster", "Thruster assistance"),
    ("model-test", "Model-test requirements"),
)

_TEMPLATE = """{% macro verdict(b) -%}
<td class="{{ 'pass' if b else 'fail' }}">{{ 'pass' if b else 'FAIL' }}</td>
{%- endmacro %}<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8">
<title>{{ title }}</title>
<style>
body { font-family: sans-serif; max-width: 1100px; margin: 2em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #bbb; padding: 2px 8px; text-align: right; }
th { background: #eee; } td.l, th.l { text-align: left; }
.pass { color: #080; font-weight: bold; } .fail { color: #b00; font-weight: bold; }
.check { color: #a60; } img { max-width: 100%; }
</style></head><body>
<h1>{{ title }}</h1>
<p>posmoor {{ version }}. Conventions: NED earth frame, body axes x forward, y starboard, z down;
loads on the rig in body axes about CO; waves, wind and current given by the direction they
travel <b>towards</b>, degrees clockwise from North; lines numbered from 1; SI units.
Values marked <span class="check">check</span> are recalled from the standard, not read from
it: verify them against the edition in force.</p>
<nav><ol>{% for id, name in sections %}
<li><a href="#{{ id }}">{{ name }}</a></li>{% endfor %}</ol></nav>

<section id="site"><h2>Site</h2>
<table><tr><th class="l">site</th><td class="l">{{ site.name }}</td></tr>
<tr><th class="l">water depth</th><td>{{ "%.0f"|format(site.water_depth) }} m</td></tr>
<tr><th class="l">layout</th><td class="l">{{ layout }}</td></tr></table></section>

<section id="metocean"><h2>Metocean</h2>
<p>{{ storm.source }}</p>
<table><tr><th class="l">condition</th><th>Hs [m]</th><th>Tp [s]</th><th>wind [m/s]</th>
<th>current [m/s]</th><th>going to [deg]</th><th>duration [h]</th></tr>
<tr><td class="l">{{ storm.label }}</td><td>{{ storm.hs }}</td><td>{{ storm.tp }}</td>
<td>{{ storm.wind_speed }}</td><td>{{ storm.current_speed }}</td><td>{{ storm.direction_deg }}</td>
<td>{{ "%.1f"|format(storm.duration / 3600) }}</td></tr></table></section>

<section id="spread"><h2>Spread</h2>
<img src="{{ img.plan }}" alt="plan view of the spread">
<table><tr><th>line</th><th>azimuth [deg]</th><th class="l">composition (anchor to fairlead)</th>
<th>pretension [kN]</th><th>T/MBL</th><th>touchdown [m from anchor]</th></tr>
{% for ln in lines %}<tr><td>{{ ln.line }}</td><td>{{ "%.1f"|format(ln.azimuth_deg) }}</td>
<td class="l">{{ ln.composition }}</td><td>{{ "%.0f"|format(ln.pretension / 1e3) }}</td>
<td>{{ "%.3f"|format(ln.utilisation) }}</td><td>{{ ln.touchdown }}</td></tr>{% endfor %}
</table></section>

<section id="static"><h2>Static analysis</h2>
<img src="{{ img.offset }}" alt="offset-tension curves">
<table><tr><th class="l">direction [deg]</th><th>offset at MBL [m]</th><th>line</th></tr>
{% for o in static.offset_at_mbl %}<tr><td class="l">{{ o.direction_deg }}</td>
<td>{{ o.offset_txt }}</td><td>{{ o.line }}</td></tr>{% endfor %}</table>
<p>Moored natural periods: {{ static.periods }}</p></section>

<section id="dynamic"><h2>Dynamic analysis</h2>
{% if img.dynamic %}<img src="{{ img.dynamic }}" alt="fairlead tension time series">
<p>{{ dynamic.text }}</p>{% else %}<p>No time-domain results in the plan.</p>{% endif %}
</section>

<section id="checks"><h2>Code checks</h2>
{% if checks %}<img src="{{ img.checks }}" alt="utilisation per line">
<p>{{ checks.standard }}; consequence class {{ checks.consequence_class }}, design life
{{ checks.design_life_years }} years. Verdict:
<span class="{{ 'pass' if checks.pass else 'fail' }}">
{{ 'pass' if checks.pass else 'FAIL' }}</span>.</p>
{% if checks.uls %}<h3>ULS (intact)</h3><table><tr><th>line</th><th>T_mean [kN]</th>
<th>T_MPM [kN]</th><th>T_d [kN]</th><th>S_C [kN]</th><th>utilisation</th><th></th></tr>
{% for r in checks.uls %}<tr><td>{{ r.line }}</td><td>{{ "%.0f"|format(r.t_mean/1e3) }}</td>
<td>{{ "%.0f"|format(r.t_mpm/1e3) }}</td><td>{{ "%.0f"|format(r.t_d/1e3) }}</td>
<td>{{ "%.0f"|format(r.s_c/1e3) }}</td><td>{{ "%.3f"|format(r.utilisation) }}</td>
{{ verdict(r.pass) }}</tr>{% endfor %}
</table><p class="check">Factors: {{ checks.uls[0].factors|join('; ') }}</p>{% endif %}
{% for a in checks.als %}<h3>ALS: line {{ a.broken }} broken</h3><table><tr><th>line</th>
<th>T_d [kN]</th><th>S_C [kN]</th><th>utilisation</th><th></th></tr>
{% for r in a.lines %}<tr><td>{{ r.line }}</td><td>{{ "%.0f"|format(r.t_d/1e3) }}</td>
<td>{{ "%.0f"|format(r.s_c/1e3) }}</td><td>{{ "%.3f"|format(r.utilisation) }}</td>
{{ verdict(r.pass) }}</tr>{% endfor %}
</table>{% endfor %}
{% if checks.anchors %}<h3>Anchors</h3><table><tr><th>line</th><th>H_A [kN]</th><th>V_A [kN]</th>
<th>uplift [deg]</th><th></th></tr>{% for r in checks.anchors %}<tr><td>{{ r.line }}</td>
<td>{{ "%.0f"|format(r.h_anchor/1e3) }}</td><td>{{ "%.0f"|format(r.v_anchor/1e3) }}</td>
<td>{{ "%.1f"|format(r.uplift_angle_deg) }}</td>
{{ verdict(r.pass) }}</tr>{% endfor %}
</table>{% endif %}
{% if checks.offset %}<p>Offset: mean {{ "%.1f"|format(checks.offset.mean) }} m, MPM
{{ "%.1f"|format(checks.offset.mpm) }} m{% if checks.offset.limit %},
limit {{ checks.offset.limit }} m{% endif %}.</p>{% endif %}
{% if checks.fls %}<h3>FLS</h3><p class="check">DFF {{ checks.design_fatigue_factor }}</p>
<table><tr><th>line</th><th>segment</th><th class="l">kind</th><th>damage/year</th>
<th>life [years]</th><th>utilisation</th><th></th></tr>{% for r in checks.fls %}<tr>
<td>{{ r.line }}</td><td>{{ r.segment }}</td><td class="l">{{ r.kind }}</td>
<td>{{ "%.3g"|format(r.damage_per_year) }}</td><td>{{ "%.3g"|format(r.fatigue_life_years) }}</td>
<td>{{ "%.3f"|format(r.utilisation) }}</td>
{{ verdict(r.pass) }}</tr>{% endfor %}
</table>{% endif %}
{% for n in checks.notes %}<p>Note: {{ n }}</p>{% endfor %}
{% else %}<p>No results in the plan: no code checks.</p>{% endif %}</section>

<section id="thruster"><h2>Thruster assistance</h2>
{% if thruster %}<p>Notation {{ thruster.notation }};
credit <span class="check">{{ thruster.credit }}</span>;
{{ thruster.failure_case }}.</p>
<table><tr><th class="l">criterion</th><th>mean thrust needed [kN]</th>
<th>mean thrust used in the runs [kN]</th><th>credited [kN]</th><th></th></tr>
{% for c in thruster.rows %}<tr><td class="l">{{ c.name }}</td>
<td>{{ c.need }}</td><td>{{ c.used }}</td><td>{{ c.credited }}</td>
{{ verdict(c.pass) }}</tr>{% endfor %}
</table>{% else %}<p>No thruster assistance in the plan.</p>{% endif %}</section>

<section id="model-test"><h2>Model-test requirements</h2>
<p>Froude scale 1:{{ model.scale }} in the {{ model.tank }} ({{ model.tank_source }}).
Scales passing every item: {{ model.range_txt }}.</p>
<table><tr><th class="l">item</th><th>full scale</th><th>model scale</th><th>tank limit</th>
<th class="l">unit</th><th></th></tr>{% for i in model['items'] %}<tr>
<td class="l">{{ i.name }}</td>
<td>{{ "%.4g"|format(i.full) }}</td><td>{{ "%.4g"|format(i.model) }}</td><td>{{ i.limit }}</td>
<td class="l">{{ i.unit }}</td>
{{ verdict(i.pass) }}</tr>{% endfor %}
</table></section>
</body></html>
"""


def _png(fig_or_path) -> str:
    """A PNG file or Matplotlib figure as a data URI (the report is one self-contained file)."""
    if isinstance(fig_or_path, (str, Path)):
        data = Path(fig_or_path).read_bytes()
    else:
        buf = io.BytesIO()
        fig_or_path.savefig(buf, format="png", dpi=100)
        data = buf.getvalue()
    return "data:image/png;base64," + base64.b64encode(data).decode("ascii")


def _composition_text(comp) -> str:
    parts = [f"{s.length:.0f} m {s.line_type.name}" for s in comp.segments]
    for p in comp.point_loads:
        parts.insert(2 * p.joint - 1 if p.joint < len(parts) else len(parts),
                     f"[{p.name or 'point load'} {p.mass / 1e3:.0f} t]")  # fmt: skip
    return " - ".join(parts)


def build_report(plan_path: str | Path, outdir: str | Path) -> Path:
    """Write ``report.html`` (and nothing else) into ``outdir``; return its path.

    Raises
    ------
    ValueError
        For a plan key or value that is not understood (named).
    """
    import tempfile

    import jinja2
    import matplotlib
    import yaml

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    import posmoor
    from posmoor.design.checks import plan_from_dict, plot_utilisation, run_checks
    from posmoor.mooring.layouts import load_layout
    from posmoor.mooring.report import mooring_report, plot_offset_tension, plot_plan
    from posmoor.report.model_test import model_test_requirements
    from posmoor.vessel.io import load_vessel

    plan_path = Path(plan_path)
    data = yaml.safe_load(plan_path.read_text()) or {}
    if not isinstance(data, dict):
        raise ValueError(f"report plan {str(plan_path)!r} must be a mapping")
    report_keys = {"site", "layout", "storm", "model_test", "vessel"}
    check_data = {k: v for k, v in data.items() if k not in report_keys}
    base = plan_path.parent
    if "layout" not in data:
        raise ValueError("report plan: missing key 'layout' (a posmoor layout or MoorDyn file)")
    lay = str(data["layout"])
    if (base / lay).exists():
        lay = str(base / lay)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        system = load_layout(lay)
    vessel = load_vessel(data.get("vessel", "cyberrig1"))
    storm = {"label": "design storm", "source": "", "duration": 10800.0,
             "direction_deg": 180.0, "wind_speed": 0.0, "current_speed": 0.0,
             **(data.get("storm") or {})}  # fmt: skip
    for k in ("hs", "tp"):
        if not isinstance(storm.get(k), (int, float)):
            raise ValueError(f"report plan: storm.{k}={storm.get(k)!r} must be a number")
    site = {"name": "site", "water_depth": system.depth, **(data.get("site") or {})}
    rep = mooring_report(system, M=vessel.M, G=vessel.G)
    from posmoor.mooring.composition import line_details

    det = line_details(system)
    lines = []
    for ln, d, comp in zip(rep.lines, det, system.lines, strict=True):
        td = "-" if d is None or d["touchdown_distance"] is None else (
            f"{d['touchdown_distance']:.0f} (segment {d['touchdown_segment']})")  # fmt: skip
        lines.append({**ln, "composition": _composition_text(comp), "touchdown": td})
    img: dict[str, str | None] = {}
    with tempfile.TemporaryDirectory() as tmp:
        img["plan"] = _png(plot_plan(system, Path(tmp) / "plan.png"))
        img["offset"] = _png(plot_offset_tension(system, Path(tmp) / "offset.png"))
        checks = None
        thruster = None
        img["dynamic"] = None
        dynamic = {}
        if any(k in check_data for k in ("uls", "als", "fls")):
            plan = plan_from_dict(check_data, base)
            checks = run_checks(plan)
            img["checks"] = _png(plot_utilisation(checks, Path(tmp) / "util.png"))
            if plan.uls is not None:
                rs = plan.uls
                k = checks["most_loaded_line"] - 1
                fig, ax = plt.subplots(figsize=(10, 3.5))
                t = np.arange(rs.tension[0].shape[0]) * rs.dt
                for j, s in enumerate(rs.tension):
                    ax.plot(t / 3600, s[:, k] / 1e3, lw=0.6, label=f"seed {j + 1}")
                ax.set_xlabel("time [h]")
                ax.set_ylabel(f"line {k + 1} fairlead tension [kN]")
                ax.legend(fontsize=7)
                ax.grid(True, alpha=0.3)
                fig.tight_layout()
                img["dynamic"] = _png(fig)
                plt.close(fig)
                r = checks["uls"][k] if checks["uls"][k]["line"] == k + 1 else checks["uls"][0]
                dynamic["text"] = (
                    f"{rs.n_seeds} seed(s) of {rs.duration / 3600:.2f} h; most loaded line "
                    f"{k + 1}: mean {r['t_mean'] / 1e3:.0f} kN, MPM {r['t_mpm'] / 1e3:.0f} kN "
                    f"({r['extreme_method']})."
                )
            ta = checks.get("thruster_assistance")
            if ta:
                rows = []
                crits = [("ULS", ta.get("ULS"))] + [
                    (f"ALS line {a['broken']} broken", a.get("thruster_assistance"))
                    for a in checks["als"]
                ]
                for name, c in crits:
                    if c is None:
                        continue
                    need = c["thrust_needed"]
                    cr = ta.get("credited_thrust")
                    used = c.get("thrust_used_mean")
                    rows.append({
                        "used": "-" if used is None else f"{used / 1e3:.0f}",
                        "name": name,
                        "need": "not reachable" if not math.isfinite(need) else f"{need / 1e3:.0f}",
                        "credited": "-" if cr is None else f"{cr / 1e3:.0f}",
                        "pass": bool(c.get("pass", False)),
                    })  # fmt: skip
                thruster = {**ta, "rows": rows}
    mt = data.get("model_test") or {}
    mbl = float(system.mbl.min())
    lt0 = system.lines[0].segments[-1].line_type
    model = model_test_requirements(
        scale=float(mt.get("scale", 100.0)), water_depth=system.depth,
        spread_radius=float(np.max(np.hypot(system.anchors[:, 0], system.anchors[:, 1]))),
        hs=float(storm["hs"]), tp=float(storm["tp"]), duration=float(storm["duration"]),
        current_speed=float(storm["current_speed"]), line_mass=lt0.mass_per_length,
        line_ea=lt0.ea, line_mbl=mbl,
    )  # fmt: skip
    rng = model["scale_range_ok"]
    model["range_txt"] = "none (the tank cannot hold every item at one scale)" if rng is None \
        else f"1:{rng[0]:.0f} to 1:{rng[1]:.0f}"  # fmt: skip
    static = {
        "offset_at_mbl": [
            {**o, "offset_txt": "beyond the water depth" if o["offset"] is None
             or not math.isfinite(o["offset"]) else f"{o['offset']:.1f}"}
            for o in rep.offset_at_mbl
        ],
        "periods": ", ".join(f"{k} {v:.1f} s" for k, v in rep.periods.items()),
    }  # fmt: skip
    env = jinja2.Environment(autoescape=True)  # optional sections are simply absent
    html = env.from_string(_TEMPLATE).render(
        title=str(data.get("name", f"POSMOOR requirements: {system.name}")),
        version=posmoor.__version__, sections=SECTIONS, site=site, layout=system.name,
        storm=storm, img=img, lines=lines, static=static, dynamic=dynamic, checks=checks,
        thruster=thruster, model=model,
    )  # fmt: skip
    out = Path(outdir)
    out.mkdir(parents=True, exist_ok=True)
    path = out / "report.html"
    path.write_text(html)
    return path
