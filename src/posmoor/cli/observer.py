"""``posmoor observer``: passive-observer gains, passivity check and Bode plots (thin CLI)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from rich.console import Console
from rich.table import Table

from posmoor.constants import CONVENTIONS_HELP, DOF_NAMES

app = typer.Typer(
    help="Nonlinear passive observer (Fossen and Strand 1999; thesis eq. 3.1, 3.14-3.16): "
    "gains, the passivity rule 1/T < K3/K4 < omega_o < omega_c per DOF, the error-dynamics "
    "phase (must stay within +-90 deg, thesis Fig. 4.3) and Bode plots.\n\n" + CONVENTIONS_HELP,
    epilog=CONVENTIONS_HELP,
    add_completion=False,
    pretty_exceptions_enable=False,
    # a one-command sub-app: options may follow the scenario argument
    context_settings={"allow_interspersed_args": True},
)
out = Console(width=140)
err = Console(stderr=True)
W_MIN, W_MAX = 1e-4, 10.0  # band of the phase check [rad/s]


def analyse(scenario, observer_cfg, n_freq: int = 600) -> dict:
    """Gains, passivity rule and phase band per DOF, as plain data (the ``--json`` report)."""
    from posmoor.navigation.blocks import resolve_passive_gains
    from posmoor.navigation.model import (
        ControlPlantModel,
        error_phase_deg,
        full_error_matrix,
        passivity_report,
        wave_filter_response,
    )
    from posmoor.simulation.engine import build_plant

    plant = build_plant(scenario, 4)
    model = ControlPlantModel.from_plant(plant)
    g = resolve_passive_gains(observer_cfg, scenario, model, check=False)
    w = np.logspace(np.log10(W_MIN), np.log10(W_MAX), n_freq)
    rule = passivity_report(g)
    dofs = []
    for i, dof in enumerate(DOF_NAMES):
        ph = error_phase_deg(g, model, i, w)
        ev = np.linalg.eigvals(full_error_matrix(g, model, i))
        wf = abs(wave_filter_response(g, model, i, np.array([g.omega_o[i]]))[0])
        phase_ok = bool(np.all(np.abs(ph) < 90.0))
        r = rule[i]
        reason = r["reason"]
        if not phase_ok:
            k = int(np.argmax(np.abs(ph)))
            reason = (reason + "; " if reason else "") + (
                f"error-dynamics phase {ph[k]:.1f} deg at {w[k]:.3g} rad/s is outside +-90 deg"
            )
        dofs.append(
            {
                "dof": dof,
                "omega_o": float(g.omega_o[i]),
                "omega_c": float(g.omega_c[i]),
                "lambda": float(g.lam[i]),
                "zeta_n": float(g.zeta_n[i]),
                "K1": float(g.K1[i, i]),
                "K1_i6": float(g.K1[i + 6, i]),
                "K2": float(g.K2[i]),
                "K3": float(g.K3[i]),
                "K4": float(g.K4[i]),
                "T_b": float(g.T_b[i]),
                "inv_T": float(r["inv_T"]),
                "K3_over_K4": float(r["K3_over_K4"]),
                "rule_ok": bool(r["ok"]),
                "phase_min_deg": float(ph.min()),
                "phase_max_deg": float(ph.max()),
                "phase_ok": phase_ok,
                "ok": bool(r["ok"] and phase_ok),
                "reason": reason,
                "error_decay_rate": float(-ev.real.max()),
                "wave_attenuation_db": float(20 * np.log10(wf)),
            }
        )
    return {
        "scenario": scenario.name,
        "scale": scenario.scale,
        "phase_band_rad_s": [W_MIN, W_MAX],
        "dofs": dofs,
        "ok": all(d["ok"] for d in dofs),
        "conventions": CONVENTIONS_HELP,
        "_gains": g,
        "_model": model,
        "_w": w,
    }


def bode_png(report: dict, path: Path) -> Path:
    """Bode plots per DOF: error dynamics h_i (eq. 3.12) and wave filter y -> eta_hat."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from posmoor.navigation.model import error_ss, freq_response, wave_filter_response

    g, m, w = report["_gains"], report["_model"], report["_w"]
    fig, ax = plt.subplots(4, 6, figsize=(22, 11), sharex=True)
    for i, dof in enumerate(DOF_NAMES):
        h = freq_response(*error_ss(g, m, i)[:3], w)
        hw = wave_filter_response(g, m, i, w)
        ax[0, i].semilogx(w, 20 * np.log10(np.abs(h)))
        ax[1, i].semilogx(w, np.rad2deg(np.angle(h)))
        for lim in (-90, 90):
            ax[1, i].axhline(lim, color="r", ls="--", lw=0.8)
        ax[2, i].semilogx(w, 20 * np.log10(np.abs(hw)))
        ax[3, i].semilogx(w, np.rad2deg(np.angle(hw)))
        for a in ax[:, i]:
            a.axvline(g.omega_o[i], color="g", ls=":", lw=0.8)
            a.grid(True, which="both", lw=0.3)
        ax[0, i].set_title(dof)
        ax[3, i].set_xlabel("omega [rad/s]")
    ax[0, 0].set_ylabel("|h| error dyn. [dB]")
    ax[1, 0].set_ylabel("phase h [deg]")
    ax[2, 0].set_ylabel("|eta_hat / y| [dB]")
    ax[3, 0].set_ylabel("phase [deg]")
    fig.suptitle(
        f"Passive observer, scenario {report['scenario']}: error dynamics "
        "(thesis eq. 3.12, Fig. 4.3) and wave filter; green: omega_o"
    )
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path


def _parse_items(items: list[str] | None, what: str) -> dict:
    import yaml

    d: dict = {}
    for item in items or []:
        if "=" not in item:
            raise typer.BadParameter(f"{what} {item!r}: expected key=value")
        k, v = item.split("=", 1)
        d[k.strip()] = yaml.safe_load(v)
    return d


@app.callback(invoke_without_command=True, epilog=CONVENTIONS_HELP)
def observer(
    scenario: Annotated[
        str, typer.Argument(help="Built-in scenario name or YAML file")
    ] = "default",
    set_: Annotated[
        list[str] | None, typer.Option("--set", help="Scenario override key.path=value")
    ] = None,
    gain: Annotated[
        list[str] | None,
        typer.Option(
            "--gain",
            help="ObserverConfig field=value, e.g. omega_b=[1,1,1,1,1,1] [rad/s] or "
            "raw={K3: [...]} (YAML value)",
        ),
    ] = None,
    plot: Annotated[Path | None, typer.Option(help="Write Bode plots (PNG) to this file")] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print the report as JSON")] = False,
) -> None:
    """Gains, passivity rule and Bode plots per DOF; exit code 1 when a DOF breaks them."""
    from pydantic import ValidationError

    from posmoor.navigation.config import ObserverConfig
    from posmoor.scenario.loader import ScenarioError, load_scenario

    try:
        sc = load_scenario(scenario, set_)
        cfg = ObserverConfig(**_parse_items(gain, "--gain"))
    except (ScenarioError, ValidationError, ValueError) as e:
        err.print(f"[bold red]error:[/] {e}", highlight=False, soft_wrap=True)
        raise typer.Exit(2) from None
    rep = analyse(sc, cfg)
    if plot is not None:
        bode_png(rep, plot)
    public = {k: v for k, v in rep.items() if not k.startswith("_")}
    if plot is not None:
        public["plot"] = str(plot)
    if as_json:
        out.print_json(json.dumps(public))
    else:
        t = Table(
            title=f"passive observer, scenario {sc.name} (phase band {W_MIN:g}-{W_MAX:g} rad/s)"
        )
        for col in (
            "dof",
            "w_o",
            "w_c",
            "K2",
            "K3",
            "K4",
            "1/T",
            "K3/K4",
            "phase deg",
            "decay 1/s",
            "wave dB",
            "ok",
        ):
            t.add_column(col, no_wrap=True)
        for d in rep["dofs"]:
            t.add_row(
                d["dof"],
                f"{d['omega_o']:.3g}",
                f"{d['omega_c']:.3g}",
                f"{d['K2']:.3g}",
                f"{d['K3']:.2e}",
                f"{d['K4']:.2e}",
                f"{d['inv_T']:.2g}",
                f"{d['K3_over_K4']:.3g}",
                f"{d['phase_min_deg']:.0f}..{d['phase_max_deg']:.0f}",
                f"{d['error_decay_rate']:.3g}",
                f"{d['wave_attenuation_db']:.1f}",
                "yes" if d["ok"] else "NO",
            )
        out.print(t)
        for d in rep["dofs"]:
            if not d["ok"]:
                out.print(
                    f"[bold red]{d['dof']}[/]: {d['reason']}", highlight=False, soft_wrap=True
                )
        if plot is not None:
            out.print(f"Bode plots: {plot}")
    if not rep["ok"]:
        raise typer.Exit(1)
