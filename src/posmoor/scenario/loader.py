"""Loading scenarios from YAML or built-in names, with one clear message per problem."""

from __future__ import annotations

import difflib
from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from posmoor.errors import InputError, ScenarioError, excerpt
from posmoor.safe_yaml import load_yaml_file, load_yaml_text
from posmoor.scenario.models import Scenario

__all__ = [
    "ScenarioError",
    "apply_overrides",
    "builtin_names",
    "builtin_text",
    "format_validation_error",
    "load_scenario",
    "scenario_from_dict",
]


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


def _suggest(word: str, options) -> str:
    close = difflib.get_close_matches(str(word), list(options), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _model_at(path: tuple, root: type[BaseModel] = Scenario) -> type[BaseModel] | None:
    """The pydantic model class that owns the field at ``path`` (for did-you-mean)."""
    model: Any = root
    for part in path:
        if not isinstance(part, str):
            continue  # a list index or a dict key inside a field
        field = model.model_fields.get(part)
        if field is None:
            return None
        sub = _submodel(field.annotation)
        if sub is None:
            return None
        model = sub
    return model


def _submodel(ann: Any) -> type[BaseModel] | None:
    """The BaseModel inside an annotation (``X``, ``X | None``, ``list[X]``), if any."""
    if isinstance(ann, type) and issubclass(ann, BaseModel):
        return ann
    for cand in getattr(ann, "__args__", ()):
        sub = _submodel(cand)
        if sub is not None:
            return sub
    return None


def _describe_allowed(loc: tuple, root: type[BaseModel]) -> str:
    names = [p for p in loc if isinstance(p, str)]
    if not names:
        return ""
    # the field is the last name in the path whose owner is a model (list items skip)
    model = _model_at(loc[: max(i for i, p in enumerate(loc) if isinstance(p, str))], root)
    if model is None:
        return ""
    field = model.model_fields.get(names[-1])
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


def field_path(loc: tuple) -> str:
    """A pydantic location as a user reads it: ``mooring.failures[1].time`` (1-based items)."""
    out = ""
    for p in loc:
        if isinstance(p, int):
            out += f"[{p + 1}]"
        else:
            out += ("." if out else "") + str(p)
    return out or "(top level)"


def format_validation_error(err: ValidationError, root: type[BaseModel] = Scenario) -> list[str]:
    """One human message per pydantic error: field path, value given (an excerpt), what is allowed.

    List items are numbered from 1 (conventions.md); values are quoted through
    :func:`posmoor.errors.excerpt`, so a huge value costs no more than a small one.
    """
    out = []
    for e in err.errors(include_url=False, include_input=True):
        loc = tuple(e.get("loc", ()))
        # pydantic adds the tag of a union member ('function-after[...]', 'list[...]'): drop
        loc = tuple(p for p in loc if not (isinstance(p, str) and ("[" in p or "(" in p)))
        path = field_path(loc)
        typ = e.get("type", "")
        value = e.get("input")
        last = loc[-1] if loc else None
        if typ == "extra_forbidden":
            owner = _model_at(loc[:-1], root)
            names = list(owner.model_fields) if owner else []
            out.append(
                f"{path}: unknown key{_suggest(last, names)}; allowed keys here: {', '.join(names)}"
            )
            continue
        if typ in ("value_error", "assertion_error"):
            msg = (
                str(e.get("msg", ""))
                .removeprefix("Value error, ")
                .removeprefix("Assertion failed, ")
            )
            head = msg.split(" ")[0].rstrip(":")
            # a validator that already names its field (``mooring.failures: ...``) keeps its text
            named = path == "(top level)" or (
                isinstance(last, str) and (head.startswith(path) or head.endswith(last))
            )
            out.append(msg if named or "." in head or head.endswith("]") else f"{path}: {msg}")
            continue
        if typ == "missing":
            out.append(f"{path}: required field is missing")
            continue
        allowed = _describe_allowed(loc, root)
        out.append(
            f"{path} = {excerpt(value)}: {e.get('msg', 'invalid')}"
            + (f" ({allowed})" if allowed else "")
        )
    return out


def _parse_value(text: str) -> Any:
    try:
        return load_yaml_text(text, "--set", ScenarioError)
    except InputError:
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
        if any(not p.strip() for p in parts):
            problems.append(
                f"--set {excerpt(item)}: the key path {excerpt(key.strip())} has an empty part; "
                "expected key.path=value, e.g. waves.hs=7"
            )
            continue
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
        # strict: YAML ``true`` must not become 1 m, nor the text "5" a number; ints still
        # become floats
        return Scenario.model_validate(data, strict=True)
    except ValidationError as err:
        raise ScenarioError(format_validation_error(err), source) from None
    except RecursionError:
        raise ScenarioError(["nesting too deep to validate"], source) from None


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
    if path.suffix.lower() in (".yaml", ".yml") or path.exists() or "/" in name:
        data = load_yaml_file(path, ScenarioError, "scenario file")
        source = str(path)
        if isinstance(data, dict):
            data = _resolve_paths(data, path.parent)
    elif name in builtin_names():
        source = f"built-in scenario '{name}'"
        data = load_yaml_text(builtin_text(name), source, ScenarioError)
    else:
        raise ScenarioError(
            [
                f"'{excerpt(name)}' is neither a file nor a built-in scenario"
                + _suggest(name, builtin_names())
                + f"; built-in: {', '.join(builtin_names())}"
            ],
            "scenario",
        )
    if isinstance(data, dict):
        data = apply_overrides(data, overrides)
    return scenario_from_dict(data, source)


_PATH_SUFFIXES = (".yaml", ".yml", ".nc", ".1", ".3", ".hst")


def _looks_like_path(value: str) -> bool:
    return value.lower().endswith(_PATH_SUFFIXES) or "/" in value or "\\" in value


def _resolve_paths(data: dict, folder: Path) -> dict:
    """Make the file paths a scenario names (vessel, hydro, mooring.layout) relative to it.

    A path inside a scenario file means the same wherever posmoor is started from (issue 11);
    built-in names and absolute paths are left as they are.
    """

    def fix(value: Any) -> Any:
        if isinstance(value, str) and _looks_like_path(value) and not Path(value).is_absolute():
            return str(folder / value)
        return value

    out = dict(data)
    for key in ("vessel", "hydro"):
        if key in out:
            out[key] = fix(out[key])
    if isinstance(out.get("mooring"), dict) and "layout" in out["mooring"]:
        out["mooring"] = {**out["mooring"], "layout": fix(out["mooring"]["layout"])}
    return out
