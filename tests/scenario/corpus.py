"""A corpus of malformed scenarios: each names the error class and the field it must name.

Every case is a mutation of a small, fast variant of the default scenario (BASE): a path in
the scenario mapping and the value it gets (DELETE removes the key), or raw file text.
Cases marked ``build`` are refused only once the run is built (vessel, plant, blocks).
"""

from __future__ import annotations

import copy

import yaml

from posmoor.errors import ResourceLimitError, ScenarioError
from posmoor.scenario.loader import builtin_text

DELETE = object()

BASE = yaml.safe_load(builtin_text("default"))
BASE.update(duration=200.0)
BASE["waves"]["n_components"] = 32
BASE["output"]["checkpoint_interval"] = 200.0
BASE["mooring"] = {
    "type": "linear",
    "natural_periods": {"surge": 166.4, "sway": 157.6, "yaw": 139.2},
}

QS = {"type": "quasi-static", "layout": "north-sea"}
S = ScenarioError
R = ResourceLimitError

# (id, {path: value}, error class, text the message must hold)
MUTATIONS: list[tuple[str, dict, type, str]] = [
    # types: booleans, text, lists, nulls where numbers go
    ("hs-true", {"waves.hs": True}, S, "waves.hs"),
    ("hs-false", {"waves.hs": False}, S, "waves.hs"),
    ("tp-text", {"waves.tp": "ten"}, S, "waves.tp"),
    ("tp-numeric-text", {"waves.tp": "10"}, S, "waves.tp"),
    ("dt-true", {"dt": True}, S, "dt"),
    ("duration-list", {"duration": [1, 2]}, S, "duration"),
    ("duration-null", {"duration": None}, S, "duration"),
    ("seed-float", {"seed": 1.5}, S, "seed"),
    ("seed-negative", {"seed": -1}, S, "seed"),
    ("seed-2-64", {"seed": 2**64}, S, "seed"),
    ("seed-huge", {"seed": 10**30}, S, "seed"),
    ("seed-text", {"seed": "abc"}, S, "seed"),
    ("seed-bool", {"seed": True}, S, "seed"),
    ("name-list", {"name": ["a"]}, S, "name"),
    ("vessel-number", {"vessel": 3}, S, "vessel"),
    ("wind-speed-true", {"wind.speed": True}, S, "wind.speed"),
    ("current-speed-dict", {"current.speed": {"a": 1}}, S, "current.speed"),
    ("gusts-number", {"wind.gusts": 2}, S, "wind.gusts"),
    ("first-order-text", {"waves.first_order": "yes please"}, S, "waves.first_order"),
    ("n-components-float", {"waves.n_components": 32.5}, S, "waves.n_components"),
    ("n-components-zero", {"waves.n_components": 0}, S, "waves.n_components"),
    ("n-components-huge", {"waves.n_components": 10**6}, S, "waves.n_components"),
    # ranges and non-finite values
    ("hs-negative", {"waves.hs": -1.0}, S, "waves.hs"),
    ("hs-31", {"waves.hs": 31.0}, S, "waves.hs"),
    ("hs-nan", {"waves.hs": float("nan")}, S, "waves.hs"),
    ("hs-inf", {"waves.hs": float("inf")}, S, "waves.hs"),
    ("tp-zero", {"waves.tp": 0.0}, S, "waves.tp"),
    ("tp-steep", {"waves.tp": 2.0}, S, "waves.tp"),
    ("tp-nan", {"waves.tp": float("nan")}, S, "waves.tp"),
    ("gamma-0.5", {"waves.gamma": 0.5}, S, "waves.gamma"),
    ("gamma-8", {"waves.gamma": 8.0}, S, "waves.gamma"),
    ("gamma-pm", {"waves.spectrum": "pierson-moskowitz", "waves.gamma": 3.3}, S, "waves.gamma"),
    (
        "gamma-torsethaugen",
        {"waves.spectrum": "torsethaugen", "waves.gamma": 2.0},
        S,
        "waves.gamma",
    ),
    ("gamma-ittc", {"waves.spectrum": "ittc", "waves.gamma": 2.0}, S, "waves.gamma"),
    ("spectrum-typo", {"waves.spectrum": "jonswop"}, S, "waves.spectrum"),
    ("direction-999", {"waves.direction_deg": 999.0}, S, "waves.direction_deg"),
    ("wind-direction-nan", {"wind.direction_deg": float("nan")}, S, "wind.direction_deg"),
    ("spreading-zero", {"waves.spreading_s": 0.0}, S, "waves.spreading_s"),
    ("omega-max-below-min", {"waves.omega_min": 1.0, "waves.omega_max": 0.5}, S, "omega_max"),
    ("omega-min-negative", {"waves.omega_min": -0.1}, S, "waves.omega_min"),
    ("wind-81", {"wind.speed": 81.0}, S, "wind.speed"),
    ("current-negative", {"current.speed": -0.5}, S, "current.speed"),
    ("current-6", {"current.speed": 6.0}, S, "current.speed"),
    ("water-density-low", {"water_density": 500.0}, S, "water_density"),
    ("air-density-zero", {"air_density": 0.0}, S, "air_density"),
    ("depth-zero", {"water_depth": 0.0}, S, "water_depth"),
    ("depth-negative", {"water_depth": -10.0}, S, "water_depth"),
    ("duration-zero", {"duration": 0.0}, S, "duration"),
    ("duration-negative", {"duration": -5.0}, S, "duration"),
    ("duration-year", {"duration": 3.2e7}, S, "duration"),
    ("dt-zero", {"dt": 0.0}, S, "dt"),
    (
        "dt-longer-than-run",
        {"dt": 50.0, "duration": 10.0, "output.checkpoint_interval": 10.0},
        S,
        "dt",
    ),
    ("scale-half", {"scale": 0.5}, S, "scale"),
    ("scale-2000", {"scale": 2000.0}, S, "scale"),
    ("interval-not-multiple", {"output.interval": 0.3}, S, "output.interval"),
    ("interval-zero", {"output.interval": 0.0}, S, "output.interval"),
    (
        "checkpoint-0.2",
        {"output.checkpoint_interval": 0.2, "duration": 1000.0},
        S,
        "checkpoint_interval",
    ),
    ("checkpoint-negative", {"output.checkpoint_interval": -1.0}, S, "checkpoint_interval"),
    ("initial-position-2", {"initial.position": [0.0, 0.0]}, S, "initial.position"),
    ("initial-angles-text", {"initial.angles_deg": ["a", 0, 0]}, S, "initial.angles_deg[1]"),
    ("initial-velocity-7", {"initial.velocity": [0.0] * 7}, S, "initial.velocity"),
    ("initial-position-nan", {"initial.position": [float("nan"), 0, 0]}, S, "initial.position[1]"),
    # keys
    ("unknown-top", {"thrusters_on": True}, S, "thrusters_on"),
    ("misspelt-section", {"wnd": {"speed": 3}}, S, "did you mean 'wind'"),
    ("misspelt-key", {"waves.hss": 3.0}, S, "did you mean 'hs'"),
    ("unknown-in-mooring", {"mooring.stifness": [1] * 6}, S, "mooring.stifness"),
    ("unknown-in-output", {"output.every": 1.0}, S, "output.every"),
    ("unknown-in-initial", {"initial.heading": 1.0}, S, "initial.heading"),
    ("section-is-number", {"waves": 3}, S, "waves"),
    ("section-is-list", {"wind": [1, 2]}, S, "wind"),
    ("section-is-text", {"current": "strong"}, S, "current"),
    ("hydro-unknown-key", {"hydro": {"databse": "cyberrig1"}}, S, "did you mean 'database'"),
    (
        "hydro-consistency-bad",
        {"hydro": {"database": "cyberrig1", "consistency": "maybe"}},
        S,
        "hydro_consistency",
    ),
    # mooring
    ("mooring-type-typo", {"mooring.type": "catenary"}, S, "mooring.type"),
    ("mooring-linear-nothing", {"mooring": {"type": "linear"}}, S, "mooring"),
    ("mooring-two-sources", {"mooring.stiffness": [1e5] * 6}, S, "give one of"),
    (
        "mooring-stiffness-5",
        {"mooring": {"type": "linear", "stiffness": [1e5] * 5}},
        S,
        "mooring.stiffness",
    ),
    (
        "mooring-stiffness-negative",
        {"mooring": {"type": "linear", "stiffness": [-1e5] + [1e5] * 5}},
        S,
        "mooring.stiffness",
    ),
    (
        "mooring-damping-negative",
        {"mooring.damping": [-1e6, 0, 0, 0, 0, 0]},
        S,
        "mooring.damping[1]",
    ),
    ("mooring-damping-5", {"mooring.damping": [0.0] * 5}, S, "mooring.damping"),
    (
        "mooring-period-zero",
        {"mooring.natural_periods.surge": 0.0},
        S,
        "mooring.natural_periods.surge",
    ),
    (
        "mooring-period-missing",
        {"mooring.natural_periods.yaw": DELETE},
        S,
        "mooring.natural_periods.yaw",
    ),
    ("mooring-qs-no-layout", {"mooring": {"type": "quasi-static"}}, S, "mooring.layout"),
    ("failure-no-time", {"mooring": {**QS, "failures": [{"line": 1}]}}, S, "mooring.failures"),
    (
        "failure-line-0",
        {"mooring": {**QS, "failures": [{"line": 0, "time": 5.0}]}},
        S,
        "mooring.failures[1].line",
    ),
    (
        "failure-second-item",
        {"mooring": {**QS, "failures": [{"line": 1, "time": 5.0}, {"line": 2, "time": -1.0}]}},
        S,
        "mooring.failures[2].time",
    ),
    (
        "failure-unknown-key",
        {"mooring": {**QS, "failures": [{"line": 1, "when": 5.0}]}},
        S,
        "mooring.failures[1].when",
    ),
    ("failure-linear", {"mooring.failures": [{"line": 1, "time": 5.0}]}, S, "mooring.failures"),
    ("failure-item-number", {"mooring": {**QS, "failures": [3]}}, S, "mooring.failures[1]"),
    ("fairlead-z-999", {"mooring": {**QS, "fairlead_z": 999.0}}, S, "mooring.fairlead_z"),
    ("segments-1", {"mooring": {**QS, "segments": 1}}, S, "mooring.segments"),
    # blocks
    ("control-mode-typo", {"control": {"mode": "pdi"}}, S, "control.mode"),
    ("dp-with-lines", {"control": {"mode": "dp"}}, S, "control.mode"),
    ("rpd-no-source", {"control": {"mode": "pid+rpd"}}, S, "control.rpd.rate_source"),
    (
        "control-sample-not-multiple",
        {"control": {"mode": "pid", "sample_time": 0.3}},
        S,
        "control.sample_time",
    ),
    (
        "sensor-fault-backwards",
        {"sensors": {"position": {"faults": [{"kind": "dropout", "start": 50.0, "end": 10.0}]}}},
        S,
        "sensors.position.faults[1]",
    ),
    (
        "sensor-noise-negative",
        {"sensors": {"position": {"noise_std": [-1.0, 0, 0, 0, 0, 0]}}},
        S,
        "sensors.position.noise_std[1]",
    ),
    ("observer-kind-typo", {"observer": {"kind": "kalman"}}, S, "observer.kind"),
    (
        "observer-K2-negative",
        {"observer": {"kind": "passive", "raw": {"K2": [-1e6] * 6}}},
        S,
        "observer.raw.K2[1]",
    ),
    (
        "thruster-failure-no-fraction",
        {"thrusters": {"failures": [{"thruster": 1, "time": 5.0, "mode": "thrust_loss"}]}},
        S,
        "thrusters.failures",
    ),
    (
        "thruster-failure-0",
        {"thrusters": {"failures": [{"thruster": 0, "time": 5.0, "mode": "stopped"}]}},
        S,
        "thrusters.failures[1].thruster",
    ),
    ("thruster-method-typo", {"thrusters": {"method": "lp"}}, S, "thrusters.method"),
    ("chasing-linear", {"setpoint_chasing": {}}, S, "setpoint_chasing"),
    ("full-qtf-no-file", {"waves.slow_drift": "full-qtf"}, S, "waves.qtf"),
]

# Refused only when the run is built (vessel, database, plant, blocks): what used to pass
# ``scenario check`` and fail in ``run``.
BUILD: list[tuple[str, dict, type, str]] = [
    ("vessel-missing", {"vessel": "no/such/vessel.yaml"}, S, "vessel"),
    ("vessel-unknown", {"vessel": "cyberrig9"}, S, "vessel"),
    ("hydro-missing", {"hydro": "nowhere.nc"}, S, "hydro"),
    ("qtf-missing", {"waves.slow_drift": "full-qtf", "waves.qtf": "nowhere.12d"}, S, "waves.qtf"),
    (
        "layout-missing",
        {"mooring": {"type": "quasi-static", "layout": "nowhere.yaml"}},
        S,
        "mooring.layout",
    ),
    (
        "layout-unknown",
        {"mooring": {"type": "quasi-static", "layout": "baltic"}},
        S,
        "mooring.layout",
    ),
    (
        "failure-line-9",
        {"mooring": {**QS, "failures": [{"line": 9, "time": 5.0}]}},
        S,
        "mooring.failures",
    ),
    (
        "dt-too-long",
        {
            "dt": 3.0,
            "output.interval": None,
            "duration": 3000.0,
            "output.checkpoint_interval": 3000.0,
        },
        S,
        "dt = 3.0",
    ),
    ("depth-below-draught", {"water_depth": 10.0}, S, "water_depth"),
    ("depth-above-fairleads", {"mooring": QS, "water_depth": 14.0}, S, "water_depth"),
    ("depth-vs-layout", {"mooring": QS, "water_depth": 300.0}, S, "water_depth"),
    (
        "steps-limit",
        {"dt": 1e-6, "duration": 60.0, "output.checkpoint_interval": 60.0, "output.interval": None},
        R,
        "--allow-long",
    ),
    (
        "rpd-gyro-off",
        {"control": {"mode": "pid+rpd", "rpd": {"rate_source": "gyro"}}},
        S,
        "control.rpd.rate_source",
    ),
    (
        "rpd-no-observer",
        {"control": {"mode": "pid+rpd", "rpd": {"rate_source": "observer"}}},
        S,
        "control.rpd.rate_source",
    ),
    (
        "thruster-9-of-8",
        {"thrusters": {"failures": [{"thruster": 9, "time": 5.0, "mode": "stopped"}]}},
        S,
        "thruster",
    ),
    ("sensor-slower-than-run", {"sensors": {"position": {"sample_time": 150.0}}}, S, "sample_time"),
    (
        "sensor-sample-not-multiple",
        {"sensors": {"position": {"sample_time": 0.3}}},
        S,
        "sample_time",
    ),
    (
        "thrusters-above-water",
        {"control": {"mode": "pid", "feedback": "true-state", "thruster_depth": -50.0}},
        S,
        "control.thruster_depth",
    ),
    (
        "observer-gain-minus-1e6",
        {"sensors": {"position": {}}, "observer": {"kind": "passive", "raw": {"K1": [-1e6] * 12}}},
        S,
        "observer gains: the estimation error grows",
    ),
    (
        "observer-gain-too-stiff",
        {"sensors": {"position": {}}, "observer": {"kind": "passive", "raw": {"K2": [1e6] * 6}}},
        S,
        "too fast for the observer's RK4 step",
    ),
    (
        "observer-passivity",
        {"sensors": {"position": {}}, "observer": {"kind": "passive", "omega_b": [10.0] * 6}},
        S,
        "passivity",
    ),
    ("initial-surge-beyond-bound", {"initial.position": [1e6, 0.0, 0.0]}, S, "initial.position[1]"),
    (
        "initial-roll-beyond-bound",
        {"initial.angles_deg": [80.0, 0.0, 0.0]},
        S,
        "initial.angles_deg[1]",
    ),
    ("waves-band-outside-db", {"waves.omega_min": 5.0, "waves.omega_max": 6.0}, S, "waves"),
]

# raw file texts: (id, text, error class, text the message must hold)
TEXTS: list[tuple[str, str, type, str]] = [
    ("empty", "", S, "empty"),
    ("comment-only", "# nothing here\n", S, "empty"),
    ("list-top", "- 1\n- 2\n", S, "mapping"),
    ("scalar-top", "42\n", S, "mapping"),
    ("duplicate-key", "name: a\nseed: 1\nseed: 2\n", S, "duplicate key 'seed'"),
    (
        "duplicate-section",
        "waves: {hs: 1}\nwind: {speed: 1}\nwaves: {hs: 2}\n",
        S,
        "duplicate key 'waves'",
    ),
    ("duplicate-nested", "waves:\n  hs: 1\n  hs: 2\n", S, "duplicate key 'hs'"),
    ("bad-int-tag", "seed: !!int abc\n", S, "!!int" if False else "int"),
    ("bad-float-tag", "duration: !!float x\n", S, "float"),
    ("bad-timestamp-tag", "name: !!timestamp never\n", S, "timestamp"),
    ("python-tag", "name: !!python/object/apply:os.system [ls]\n", S, "constructor"),
    ("unclosed", "waves: [1, 2\n", S, "line"),
    ("tab-indent", "waves:\n\ths: 1\n", S, "line"),
    ("two-documents", "name: a\n---\nname: b\n", S, "document"),
    ("nul-byte", "name: a\x00b\n", S, "YAML"),
    ("recursive-alias", "a: &x [*x]\nname: b\n", R, "aliases"),
    ("undefined-alias", "name: *nothing\n", S, "alias"),
    ("key-is-list", "? [1, 2]\n: 3\n", S, "key"),
    ("deep-nesting", "waves: " + "[" * 200 + "]" * 200 + "\n", R, "nesting"),
    (
        "alias-bomb",
        "a: &a [1,1,1,1,1,1,1,1,1,1]\n"
        + "".join(
            f"{c}: &{c} [{','.join(['*' + p] * 10)}]\n"
            for p, c in zip("abcdefg", "bcdefgh", strict=True)
        )
        + "waves: {hs: *h}\n",
        R,
        "aliases",
    ),
]


def set_path(data: dict, path: str, value) -> None:
    node = data
    parts = path.split(".")
    for p in parts[:-1]:
        node = node.setdefault(p, {})
    if value is DELETE:
        node.pop(parts[-1], None)
    else:
        node[parts[-1]] = value


def mutated(changes: dict) -> dict:
    d = copy.deepcopy(BASE)
    for path, value in changes.items():
        set_path(d, path, value)
    return d


def write_case(tmp_path, case) -> str:
    """The case as a scenario file; its path."""
    ident, body = case[0], case[1]
    f = tmp_path / f"{ident}.yaml"
    if isinstance(body, str):
        f.write_text(body, encoding="utf-8")
    else:
        f.write_text(yaml.safe_dump(mutated(body), allow_unicode=True), encoding="utf-8")
    return str(f)
