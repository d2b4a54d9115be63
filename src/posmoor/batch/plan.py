"""Batch plans: a base scenario and a product (or list) of overrides, validated up front.

A plan expands into cases; each case is a fully validated scenario, identified by the content
hash of that scenario (so two plans that share a case share its result in a store).
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from posmoor import __version__

#: Version of what a case stores (:mod:`posmoor.batch.extract`); part of every case hash, so
#: that a change of the stored record never mixes old and new results.
RECORD_VERSION = 2
#: the criteria the frequency-domain screen estimates (it has no thrusters)
SCREENED = ("offset", "line_utilisation", "roll_pitch_deg")


class BatchError(ValueError):
    """Invalid plan, store or cluster: ``problems`` holds one message per problem."""

    def __init__(self, problems: list[str] | str, source: str = "batch"):
        self.problems = [problems] if isinstance(problems, str) else list(problems)
        self.source = source
        text = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{source}: {len(self.problems)} problem(s)\n{text}")


class ScreenConfig(BaseModel):
    """``screen:`` of a plan (:mod:`posmoor.batch.screen`).

    A case runs in time domain only when a screened extreme is within ``margin`` of a limit,
    ``|extreme / limit - 1| <= margin``, or when the screen cannot judge it (closed loop).
    ``limits`` default to the plan's ``operability.criteria`` (offset [m], line_utilisation
    [-], roll_pitch_deg [deg]).
    """

    model_config = ConfigDict(extra="forbid")

    margin: float = Field(0.2, gt=0.0, le=1.0, description="Relative band around a limit [-]")
    limits: dict[str, float] | None = Field(
        None, description="offset [m], line_utilisation [-], roll_pitch_deg [deg]"
    )
    criteria: list[str] | None = Field(
        None,
        description="Criteria the screen judges (default: every screened one with a limit: "
        "offset, line_utilisation, roll_pitch_deg)",
    )
    check: int = Field(
        0,
        ge=0,
        description="Screen-decided cells (cases without an operability section) also run "
        "in time domain to check the screen: those nearest the margin, passes and fails "
        "alternately [-]",
    )

    @field_validator("criteria")
    @classmethod
    def _known_criteria(cls, v: list[str] | None) -> list[str] | None:
        if v is None:
            return v
        allowed = SCREENED
        bad = [k for k in v if k not in allowed]
        if bad:
            raise ValueError(
                f"screen.criteria: {', '.join(repr(k) for k in bad)} not screened; allowed: "
                f"{', '.join(allowed)} (the screen has no thrusters)"
            )
        if not v:
            raise ValueError("screen.criteria: an empty list screens nothing; omit it or name one")
        return v

    @field_validator("limits")
    @classmethod
    def _known(cls, v: dict[str, float] | None) -> dict[str, float] | None:
        if v is None:
            return v
        allowed = SCREENED
        bad = [k for k in v if k not in allowed]
        if bad:
            raise ValueError(
                f"screen.limits: {', '.join(repr(k) for k in bad)} not screened; allowed: "
                f"{', '.join(allowed)}"
            )
        nonpos = {k: x for k, x in v.items() if not x > 0}
        if nonpos:
            raise ValueError(f"screen.limits: {nonpos} must be > 0")
        return v


class Plan(BaseModel):
    """A batch plan (YAML): ``base`` scenario, common ``set`` overrides, ``product`` axes.

    ``product`` maps an axis name to its list of values. An axis named by a scenario key path
    (``waves.hs``, ``seed``) takes plain values; any other name is a grouped axis whose values
    are mappings of key paths to values (a sea state ``{waves.hs: 5, waves.tp: 10}``, a control
    mode ``{label: passive, control: null, thrusters: null}``; ``label`` names the value and is
    not an override). ``cases``, a list of such mappings, is crossed with the product as one
    more axis named ``case``.
    """

    model_config = ConfigDict(extra="forbid")

    name: str = Field(description="Plan name (the store keeps one manifest per name)")
    extends: str | None = Field(
        None,
        description="Built-in plan name or YAML path this plan starts from: its keys are "
        "taken, and this plan's top-level keys replace them",
    )
    version: int = Field(1, ge=1, description="Plan version [-]; bump it when the plan changes")
    description: str = Field("", description="Free text")
    base: str = Field("default", description="Built-in scenario name or YAML path")
    set: list[str] | dict[str, Any] = Field(
        default_factory=list, description="Overrides applied to every case (key.path=value)"
    )
    product: dict[str, list[Any]] = Field(
        default_factory=dict, description="Axis name -> list of values (cartesian product)"
    )
    cases: list[dict[str, Any]] | None = Field(
        None, description="Explicit list of override mappings, crossed with the product"
    )
    transient: float = Field(
        0.0,
        ge=0.0,
        description="Seconds at the start left out of each case's record, on top of the "
        "run's own start-up (scenario startup, always left out) [s]",
    )
    store_timeseries: bool = Field(
        False, description="Also store each case's full time series (large)"
    )
    operability: dict[str, Any] | None = Field(
        None, description="Operability settings (posmoor.analysis.operability.OperabilityConfig)"
    )
    screen: ScreenConfig | None = Field(
        None, description="Frequency-domain screen: run time domain only near a limit"
    )

    @field_validator("product")
    @classmethod
    def _non_empty_axes(cls, v: dict[str, list[Any]]) -> dict[str, list[Any]]:
        empty = [k for k, vals in v.items() if len(vals) == 0]
        if empty:
            raise ValueError(
                f"product: axis {', '.join(repr(k) for k in empty)} has no values; every axis "
                "needs at least one (remove the axis to keep the base value)"
            )
        return v

    @field_validator("operability")
    @classmethod
    def _operability(cls, v: dict[str, Any] | None) -> dict[str, Any] | None:
        # checked here, not when `posmoor operability` reads the store: a misspelt criterion
        # must not cost a whole batch (lazy import: analysis sits above batch)
        if v is None:
            return v
        from posmoor.analysis.operability import OperabilityConfig
        from posmoor.metocean import get_site, site_from_parameters

        try:
            cfg = OperabilityConfig(**v)
        except ValidationError as err:
            probs = []
            for e in err.errors(include_url=False):
                loc = ".".join(str(p) for p in e.get("loc", ()))
                if e.get("type") == "extra_forbidden":
                    import difflib

                    parent = OperabilityConfig
                    for part in e["loc"][:-1]:
                        f = parent.model_fields.get(str(part))
                        ann = getattr(f, "annotation", None) if f is not None else None
                        parent = ann if isinstance(ann, type) else parent
                    key = str(e["loc"][-1])
                    close = difflib.get_close_matches(key, list(parent.model_fields), n=1)
                    hint = f" (did you mean '{close[0]}'?)" if close else ""
                    probs.append(
                        f"operability.{loc}: unknown key{hint}; allowed: "
                        f"{', '.join(parent.model_fields)}"
                    )
                else:
                    probs.append(f"operability.{loc} = {e.get('input')!r}: {e.get('msg')}")
            raise ValueError("; ".join(probs)) from None
        try:
            if isinstance(cfg.site, str):
                get_site(cfg.site)
            else:
                site_from_parameters(cfg.site)
        except ValueError as e:
            raise ValueError(f"operability.site: {e}") from None
        return v

    @field_validator("cases")
    @classmethod
    def _non_empty_cases(cls, v: list[dict[str, Any]] | None) -> list[dict[str, Any]] | None:
        if v is not None and len(v) == 0:
            raise ValueError("cases: an empty list gives no case; give at least one or omit it")
        return v


@dataclass(frozen=True)
class Case:
    """One case of a plan: its position on the axes, its overrides and validated scenario."""

    index: tuple[int, ...]
    label: str
    overrides: tuple[str, ...]
    scenario: Any
    hash: str

    def scenario_json(self) -> str:
        return canonical_json(self.scenario.model_dump(mode="json"))


def canonical_json(obj: Any) -> str:
    """JSON with sorted keys and no spaces: the text that content hashes are taken of."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), default=float)


def case_hash(scenario, record: dict | None = None) -> str:
    """Content hash of a case: the validated scenario, the record spec and posmoor's version."""
    payload = {
        "scenario": scenario.model_dump(mode="json"),
        "record": record or {},
        "record_version": RECORD_VERSION,
        "posmoor_version": __version__,
    }
    return hashlib.sha256(canonical_json(payload).encode()).hexdigest()[:20]


def _is_key_axis(name: str) -> bool:
    from posmoor.scenario.models import Scenario

    return "." in name or name in Scenario.model_fields


def _as_overrides(mapping: dict[str, Any]) -> list[str]:
    # values are written back as YAML flow text, which is how the loader parses --set values
    return [
        f"{k}={yaml.safe_dump(v, default_flow_style=True).strip().removesuffix('...')}".strip()
        for k, v in mapping.items()
    ]


def _axis_overrides(name: str, value: Any) -> list[str]:
    if _is_key_axis(name):
        return _as_overrides({name: value})
    if not isinstance(value, dict):
        raise BatchError(
            [
                f"product.{name}: {value!r} is not a mapping of key paths; an axis that is not "
                "a scenario key path (like waves.hs or seed) takes mappings such as "
                "{waves.hs: 5, waves.tp: 10}"
            ],
            "plan",
        )
    return _as_overrides({k: v for k, v in value.items() if k != "label"})


def _label(value: Any) -> str:
    """A case's name on an axis: a grouped value's ``label``, or its overrides."""
    if isinstance(value, dict):
        if "label" in value:
            return str(value["label"])
        return ",".join(f"{k}={v}" for k, v in value.items())
    return str(value)


class ExpandedPlan:
    """A plan with every case built and validated (:func:`expand`)."""

    def __init__(self, plan: Plan, axes: dict[str, list[Any]], cases: list[Case], source: str):
        self.plan = plan
        self.axes = axes
        self.cases = cases
        self.source = source

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    def plan_hash(self) -> str:
        """Hash of the plan's content: the axes and the hash of every case, in order."""
        payload = {
            "name": self.plan.name,
            "version": self.plan.version,
            "axes": {k: [_label(v) for v in vals] for k, vals in self.axes.items()},
            "cases": [c.hash for c in self.cases],
        }
        return hashlib.sha256(canonical_json(payload).encode()).hexdigest()[:20]

    def manifest(self) -> dict:
        return {
            "name": self.plan.name,
            "version": self.plan.version,
            "plan_hash": self.plan_hash(),
            "posmoor_version": __version__,
            # the screen's settings (not in the plan hash: a new margin keeps the results)
            "screen": None if self.plan.screen is None else self.plan.screen.model_dump(),
            # hash -> {decision, ratio, check} once the screen has run (posmoor.batch.runner)
            **({} if self.plan.screen is None else {"screen_decisions": {}}),
            "axes": {k: [_jsonable(v) for v in vals] for k, vals in self.axes.items()},
            "cases": [
                {"index": list(c.index), "label": c.label, "hash": c.hash} for c in self.cases
            ],
        }


def _jsonable(v: Any) -> Any:
    return json.loads(canonical_json(v))


def record_spec(plan: Plan) -> dict:
    """What a case stores beyond its summary record (part of the case hash)."""
    return {"timeseries": bool(plan.store_timeseries), "transient": float(plan.transient)}


def case_record_spec(spec: dict, scenario: Any) -> dict:
    """A case's record spec: a case with a mode supervisor also keeps its modes.

    Time in each mode, switches and fuel by mode (:func:`posmoor.batch.extract.case_record`)
    came with this spec entry, so a supervisor case stored before them gets a new hash and is
    recomputed, while passive and PM cases keep theirs.
    """
    if getattr(scenario, "supervisor", None) is not None:
        return {**spec, "supervisor_modes": 1}
    return spec


def expand(plan: Plan, base_dir: Path | None = None, source: str = "plan") -> ExpandedPlan:
    """Build and validate every case of a plan before anything runs.

    Raises
    ------
    BatchError
        One message per bad case (its label and the scenario loader's message, which names the
        field, the value and what is allowed, with "did you mean" for misspelt keys).
    """
    from posmoor.scenario.loader import ScenarioError, load_scenario

    base = plan.base
    if base_dir is not None and (base.endswith((".yaml", ".yml"))):
        cand = Path(base)
        if not cand.is_absolute() and not cand.exists():
            base = str(base_dir / cand)
    common = plan.set if isinstance(plan.set, list) else _as_overrides(plan.set)
    axes: dict[str, list[Any]] = dict(plan.product)
    if plan.cases is not None:
        if "case" in axes:
            raise BatchError(["product.case: the name 'case' is taken by the cases list"], source)
        axes["case"] = list(plan.cases)
    problems: list[str] = []
    if plan.operability is not None:
        from posmoor.analysis.operability import OperabilityConfig

        for role, name in OperabilityConfig(**plan.operability).axes.model_dump().items():
            if name not in axes:
                problems.append(
                    f"operability.axes.{role} = '{name}': not an axis of the plan (axes: "
                    f"{', '.join(axes) or 'none'}); name the axis that holds the {role}s"
                )
        if problems:
            raise BatchError(problems, source)
    try:
        base_sc = load_scenario(base, list(common))
    except ScenarioError as e:
        raise BatchError(
            [f"base '{plan.base}' with set {common}: {p}" for p in e.problems], source
        ) from None
    spec = record_spec(plan)
    cases: list[Case] = []
    names = list(axes)
    ranges = [range(len(axes[n])) for n in names]
    seen: set[str] = set()
    for idx in itertools.product(*ranges):
        ov: list[str] = []
        parts = []
        try:
            for n, i in zip(names, idx, strict=True):
                v = axes[n][i]
                ov += _axis_overrides(n if n != "case" else "_case", v)
                parts.append(f"{n}={_label(v)}")
        except BatchError as e:
            for p in e.problems:
                if p not in seen:
                    seen.add(p)
                    problems.append(p)
            continue
        label = " ".join(parts) or "base"
        try:
            sc = load_scenario(base_sc, ov)
        except ScenarioError as e:
            for p in e.problems:
                msg = f"case [{label}]: {p}"
                key = p  # the same bad key in many cases is reported once
                if key not in seen:
                    seen.add(key)
                    problems.append(msg)
            continue
        if plan.transient >= sc.duration:
            msg = (
                f"transient = {plan.transient:g} s: must be shorter than the case's duration "
                f"({sc.duration:g} s)"
            )
            if msg not in seen:
                seen.add(msg)
                problems.append(msg)
            continue
        cases.append(
            Case(tuple(idx), label, tuple(ov), sc, case_hash(sc, case_record_spec(spec, sc)))
        )
    if problems:
        raise BatchError(problems, source)
    return ExpandedPlan(plan, axes, cases, source)


def builtin_names() -> list[str]:
    """Names of the plans shipped in the package."""
    root = resources.files("posmoor.batch") / "builtin"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def builtin_text(name: str) -> str:
    """YAML text of a built-in plan (to copy and edit)."""
    import difflib

    names = builtin_names()
    if name not in names:
        close = difflib.get_close_matches(name, names, n=1, cutoff=0.6)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        raise BatchError([f"plan '{name}' is not built in{hint}; built-in: {', '.join(names)}"])
    return (resources.files("posmoor.batch") / "builtin" / f"{name}.yaml").read_text()


def load_plan(name_or_path: str | Path | Plan | dict) -> tuple[Plan, Path | None, str]:
    """Read and validate a plan: a built-in name, a YAML path, a mapping or a :class:`Plan`.

    Returns the plan, the folder relative paths in it refer to, and a source label.
    """
    if isinstance(name_or_path, Plan):
        return name_or_path, None, f"plan '{name_or_path.name}'"
    if isinstance(name_or_path, dict):
        data, base_dir, source = name_or_path, None, "plan"
    else:
        p = Path(name_or_path)
        if p.suffix.lower() in (".yaml", ".yml") or p.exists():
            if not p.exists():
                raise BatchError([f"file not found: {p}"], str(p))
            text, base_dir, source = p.read_text(), p.parent, str(p)
        else:
            text, base_dir, source = builtin_text(str(name_or_path)), None, f"plan '{p}'"
        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise BatchError([f"not valid YAML: {e}"], source) from None
    if not isinstance(data, dict):
        raise BatchError([f"a plan is a mapping of keys, got {type(data).__name__}"], source)
    data = _extended(data, base_dir, source)
    try:
        plan = Plan.model_validate(data)
    except ValidationError as err:
        probs = []
        for e in err.errors(include_url=False):
            if e.get("type") == "extra_forbidden":
                import difflib

                key = str(e["loc"][-1])
                close = difflib.get_close_matches(key, list(Plan.model_fields), n=1, cutoff=0.6)
                hint = f" (did you mean '{close[0]}'?)" if close else ""
                probs.append(
                    f"{key}: unknown plan key{hint}; allowed: {', '.join(Plan.model_fields)}"
                )
            else:
                probs.append(_plan_msg(e))
        raise BatchError(probs, source) from None
    return plan, base_dir, source


def _plan_msg(e: dict) -> str:
    loc = ".".join(str(p) for p in e.get("loc", ())) or "(top level)"
    msg = str(e.get("msg", "invalid")).removeprefix("Value error, ")
    if msg.startswith(loc.split(".")[0]):
        return msg
    return f"{loc} = {e.get('input')!r}: {msg}"


def _extended(data: dict, base_dir: Path | None, source: str, depth: int = 0) -> dict:
    """A plan mapping with its ``extends`` parent's keys under its own (top level only)."""
    parent = data.get("extends")
    if parent is None:
        return data
    if not isinstance(parent, str):
        raise BatchError(
            [f"extends = {parent!r}: a built-in plan name or a plan YAML path"], source
        )
    if depth >= 8:
        raise BatchError([f"extends = '{parent}': more than 8 levels (a cycle?)"], source)
    p = Path(parent)
    if p.suffix.lower() in (".yaml", ".yml"):
        if not p.is_absolute() and base_dir is not None:
            p = base_dir / p
        if not p.exists():
            raise BatchError([f"extends = '{parent}': file not found"], source)
        text, pdir = p.read_text(), p.parent
    else:
        try:
            text, pdir = builtin_text(parent), None
        except BatchError as e:
            raise BatchError([f"extends: {m}" for m in e.problems], source) from None
    try:
        pdata = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise BatchError([f"extends = '{parent}': not valid YAML: {e}"], source) from None
    if not isinstance(pdata, dict):
        raise BatchError([f"extends = '{parent}': not a plan (a mapping of keys)"], source)
    pdata = _extended(pdata, pdir, source, depth + 1)
    merged = {k: v for k, v in pdata.items() if k != "extends"}
    merged.update(data)
    return merged
