"""Loading scenarios from YAML or built-in names, with one clear message per problem."""

from __future__ import annotations

from importlib import resources
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from posmoor.errors import InputError, ScenarioError, excerpt
from posmoor.safe_yaml import load_yaml_file, load_yaml_text
from posmoor.scenario.models import Scenario
from posmoor.validation import _suggest
from posmoor.validation import format_validation_error as _format


def format_validation_error(err: ValidationError, root: type[BaseModel] = Scenario) -> list[str]:
    """One message per pydantic error of a scenario (see :mod:`posmoor.validation`)."""
    return _format(err, root)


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
    data = _normalise_hydro(data, source)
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

    out = _normalise_hydro(dict(data), str(folder))
    for key in ("vessel", "hydro"):
        if key in out:
            out[key] = fix(out[key])
    if isinstance(out.get("mooring"), dict) and "layout" in out["mooring"]:
        out["mooring"] = {**out["mooring"], "layout": fix(out["mooring"]["layout"])}
    return out


_HYDRO_KEYS = ("database", "consistency", "radiation")


def _normalise_hydro(data: dict, source: str) -> dict:
    """``hydro: {database: X, consistency: warn, radiation: memory}`` -> ``hydro: X,
    hydro_consistency: warn, hydro_radiation: memory``."""
    h = data.get("hydro")
    if not isinstance(h, dict):
        return data
    problems = [
        f"hydro.{k}: unknown key{_suggest(k, _HYDRO_KEYS)}; allowed keys here: "
        + ", ".join(_HYDRO_KEYS)
        for k in h
        if k not in _HYDRO_KEYS
    ]
    if problems:
        raise ScenarioError(problems, source)
    out = {k: v for k, v in data.items() if k != "hydro"}
    out["hydro"] = h.get("database")
    if "consistency" in h:
        out["hydro_consistency"] = h["consistency"]
    if "radiation" in h:
        out["hydro_radiation"] = h["radiation"]
    return out
