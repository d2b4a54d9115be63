"""Turning pydantic errors into posmoor messages: field path, value excerpt, rule, did-you-mean.

Shared by every input schema (scenario, vessel, layout, hydro), at the bottom of the imports.
"""

from __future__ import annotations

import difflib
from typing import Any

from pydantic import BaseModel, ValidationError

from posmoor.errors import InputError, excerpt

__all__ = ["field_path", "format_validation_error", "validate_model"]


def _suggest(word: str, options) -> str:
    close = difflib.get_close_matches(str(word), list(options), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""


def _model_at(path: tuple, root: type[BaseModel]) -> type[BaseModel] | None:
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


def format_validation_error(err: ValidationError, root: type[BaseModel]) -> list[str]:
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


def validate_model(
    model: type[BaseModel], data: Any, source: str, error: type[InputError] = InputError
) -> Any:
    """Validate a mapping into ``model`` (strict types), raising ``error`` with every problem.

    Strict: YAML ``true`` does not become 1.0, nor the text ``"5"`` a number; ints still
    become floats.
    """
    if not isinstance(data, dict):
        raise error([f"the file must hold a mapping of keys, got {type(data).__name__}"], source)
    try:
        return model.model_validate(data, strict=True)
    except ValidationError as err:
        raise error(format_validation_error(err, model), source) from None
    except RecursionError:
        raise error(["nesting too deep to validate"], source) from None
