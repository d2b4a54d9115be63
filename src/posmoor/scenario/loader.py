"""Loading scenarios from YAML or built-in names, with one clear message per problem."""

from __future__ import annotations

import difflib
import math
from collections.abc import Iterable
from importlib import resources
from pathlib import Path
from typing import Any, cast

import yaml
from pydantic import BaseModel, ValidationError

from posmoor.scenario.models import Scenario


class ScenarioError(ValueError):
    """Invalid scenario: ``problems`` holds one message per problem (field path, value, rule)."""

    def __init__(self, problems: list[str], source: str = "scenario"):
        self.problems = list(problems)
        self.source = source
        text = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{source}: {len(self.problems)} problem(s)\n{text}")


def builtin_names() -> list[str]:
    """Names of the scenarios shipped in the package."""
    root = resources.files("posmoor.scenario") / "builtin"
    return sorted(p.name[:-5] for p in root.iterdir() if p.name.endswith(".yaml"))


def builtin_text(name: str) -> str:
    """YAML text of a built-in scenario (to copy and edit)."""
    if name not in builtin_names():
        raise ScenarioError(
            [
                f"scenario '{name}' is not built in; built-in: {', '.join(builtin_names())}"
                + _suggest(name, builtin_names())
            ],
            "scenario",
        )
    return (resources.files("posmoor.scenario") / "builtin" / f"{name}.yaml").read_text()


def _suggest(word: object, options: Iterable[str]) -> str:
    close = difflib.get_close_matches(str(word), list(options), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _model_at(path: tuple) -> type[BaseModel] | None:
    """The pydantic model class that owns the field at ``path`` (for did-you-mean)."""
    model: Any = Scenario
    for part in path:
        if isinstance(part, int):
            continue
        field = model.model_fields.get(part)
        if field is None:
            return None
        ann = field.annotation
        sub = None
        for cand in getattr(ann, "__args__", (ann,)):
            if isinstance(cand, type) and issubclass(cand, BaseModel):
                sub = cand
        if sub is None:
            return None
        model = sub
    return cast(type[BaseModel], model)


def _describe_allowed(loc: tuple) -> str:
    model = _model_at(loc[:-1])
    if model is None:
        return ""
    field = model.model_fields.get(loc[-1]) if loc else None
    if field is None:
        return ""
    parts = []
    for m in field.metadata:
        for attr, sym in (("ge", ">="), ("gt", ">"), ("le", "<="), ("lt", "<")):
            v = getattr(m, attr, None)
            if v is not None:
                parts.append(f"{sym} {v}")
    desc = field.description or ""
    rng = " and ".join(parts)
    return "; ".join(x for x in (rng and f"allowed: {rng}", desc) if x)


def format_validation_error(err: ValidationError) -> list[str]:
    """One human message per pydantic error: field path, value given, what is allowed."""
    out = []
    for e in err.errors(include_url=False):
        loc = tuple(e.get("loc", ()))
        path = ".".join(str(p) for p in loc) or "(top level)"
        typ = e.get("type", "")
        value = e.get("input")
        if typ == "extra_forbidden":
            owner = _model_at(loc[:-1])
            names = list(owner.model_fields) if owner else []
            out.append(
                f"{path}: unknown key{_suggest(loc[-1], names)}; allowed keys here: "
                f"{', '.join(names)}"
            )
            continue
        if typ == "value_error":
            msg = str(e.get("msg", "")).removeprefix("Value error, ")
            prefixed = path == "(top level)" or msg.startswith(str(loc[-1]) if loc else "")
            out.append(msg if prefixed or msg.split(" ")[0].startswith(path) else f"{path}: {msg}")
            continue
        if typ == "missing":
            out.append(f"{path}: required field is missing")
            continue
        allowed = _describe_allowed(loc)
        shown = repr(value)
        if isinstance(value, float) and not math.isfinite(value):
            shown = str(value)
        out.append(
            f"{path} = {shown}: {e.get('msg', 'invalid')}" + (f" ({allowed})" if allowed else "")
        )
    return out


def _parse_value(text: str) -> Any:
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def apply_overrides(data: dict, overrides: list[str] | None) -> dict:
    """Apply ``key.path=value`` overrides (values parsed as YAML) to a scenario mapping."""
    problems = []
    for item in overrides or []:
        if "=" not in item:
            problems.append(f"--set '{item}': expected key.path=value")
            continue
        key, _, val = item.partition("=")
        parts = key.strip().split(".")
        node = data
        for p in parts[:-1]:
            if not isinstance(node.get(p, {}), dict):
                problems.append(f"--set {key}: '{p}' is not a section")
                break
            node = node.setdefault(p, {})
        else:
            node[parts[-1]] = _parse_value(val.strip())
    if problems:
        raise ScenarioError(problems, "--set")
    return data


def scenario_from_dict(data: Any, source: str = "scenario") -> Scenario:
    """Validate a mapping into a :class:`Scenario`, raising :class:`ScenarioError`."""
    if not isinstance(data, dict):
        raise ScenarioError(
            [f"the file must hold a mapping of keys, got {type(data).__name__}"], source
        )
    try:
        return Scenario.model_validate(data)
    except ValidationError as err:
        raise ScenarioError(format_validation_error(err), source) from None


def load_scenario(
    name_or_path: str | Path | Scenario | None = None, overrides: list[str] | None = None
) -> Scenario:
    """Load a built-in scenario by name or a YAML file by path, apply overrides, validate.

    Parameters
    ----------
    name_or_path : str, Path, Scenario or None
        Built-in name (``posmoor scenario list``), a path to a YAML file, or a Scenario
        (returned with the overrides applied). None means ``default``.
    overrides : list of str
        ``key.path=value`` items, e.g. ``["waves.hs=7", "duration=600"]``.
    """
    if isinstance(name_or_path, Scenario):
        data = name_or_path.model_dump()
        return scenario_from_dict(apply_overrides(data, overrides), name_or_path.name)
    name = "default" if name_or_path is None else str(name_or_path)
    path = Path(name)
    if path.suffix.lower() in (".yaml", ".yml") or path.exists():
        if not path.exists():
            raise ScenarioError([f"file not found: {path}"], str(path))
        text, source = path.read_text(), str(path)
    elif name in builtin_names():
        text, source = builtin_text(name), f"built-in scenario '{name}'"
    else:
        raise ScenarioError(
            [
                f"'{name}' is neither a file nor a built-in scenario"
                + _suggest(name, builtin_names())
                + f"; built-in: {', '.join(builtin_names())}"
            ],
            "scenario",
        )
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark else ""
        raise ScenarioError(
            [f"not valid YAML{where}: {getattr(err, 'problem', err)}"], source
        ) from None
    if data is None:
        data = {}
    if isinstance(data, dict):
        data = apply_overrides(data, overrides)
    return scenario_from_dict(data, source)
