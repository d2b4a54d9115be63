"""Reading YAML input files safely: bounded size, nesting and alias expansion, no duplicate keys.

Every posmoor input file (scenario, vessel, layout, line type) is read here, once. The limits
below are stated in every refusal and can be raised through environment variables:

=================================  =========  ============================================
limit                              default    environment variable
=================================  =========  ============================================
file size                          10 MB      ``POSMOOR_MAX_INPUT_MB``
nesting depth (mappings, lists)    50         ``POSMOOR_MAX_YAML_DEPTH``
nodes after alias expansion        1 000 000  ``POSMOOR_MAX_YAML_NODES``
=================================  =========  ============================================

PyYAML's ``SafeLoader`` already refuses arbitrary Python objects; what it does not refuse is
written here by hand because no maintained YAML library does it for us (ruamel.yaml refuses
duplicate keys but neither bounds alias expansion nor nesting): duplicate keys (PyYAML keeps
the last one), alias bombs (a few hundred bytes expanding to billions of nodes), deep nesting
(the composer recurses and hits ``RecursionError``), files that are not UTF-8 and explicit
tags whose value cannot be read (``!!int abc``).
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from posmoor.errors import InputError, ResourceLimitError, excerpt

__all__ = ["YamlLimits", "load_yaml_file", "load_yaml_text", "read_text_file"]

try:  # libyaml's parser: iterative and ~10x faster; PyYAML's pure-Python one otherwise
    _Base = yaml.CSafeLoader
except AttributeError:  # pragma: no cover
    _Base = yaml.SafeLoader


@dataclass(frozen=True)
class YamlLimits:
    """Resource limits of the input readers (see the module docstring)."""

    max_bytes: int = 10 * 1024 * 1024
    max_depth: int = 50
    max_nodes: int = 1_000_000

    @classmethod
    def from_env(cls) -> YamlLimits:
        """The defaults, overridden by ``POSMOOR_MAX_INPUT_MB`` / ``_YAML_DEPTH`` / ``_NODES``."""
        d = cls()

        def num(name: str, default: float) -> float:
            raw = os.environ.get(name)
            if raw is None:
                return default
            try:
                v = float(raw)
            except ValueError:
                raise InputError(
                    f"environment variable {name} = {excerpt(raw)}: allowed: a number > 0"
                ) from None
            if not v > 0:
                raise InputError(f"environment variable {name} = {raw}: allowed: a number > 0")
            return v

        return cls(
            max_bytes=int(num("POSMOOR_MAX_INPUT_MB", d.max_bytes / 2**20) * 2**20),
            max_depth=int(num("POSMOOR_MAX_YAML_DEPTH", d.max_depth)),
            max_nodes=int(num("POSMOOR_MAX_YAML_NODES", d.max_nodes)),
        )


# YAML 1.2 numbers that YAML 1.1 (PyYAML) reads as text: 1e-6, 2E3, 1.5e3 (exponent without
# sign). Engineers write them; reading them as strings would turn ``dt: 1e-6`` into text.
_FLOAT_12 = re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$")


class _StrictLoader(_Base):  # type: ignore[misc,valid-type]
    """SafeLoader that refuses duplicate keys and reports unreadable tagged values."""

    def construct_object(self, node, deep=False):
        try:
            return super().construct_object(node, deep=deep)
        except (yaml.YAMLError, RecursionError):
            raise
        except Exception as err:  # a tagged value its constructor cannot read (!!int abc)
            raise yaml.constructor.ConstructorError(
                None,
                None,
                f"cannot read {excerpt(getattr(node, 'value', ''))} as {node.tag}: {err}",
                node.start_mark,
            ) from None

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen: dict = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    raise yaml.constructor.ConstructorError(
                        None, None, f"a key must be a name, got {excerpt(key)}", key_node.start_mark
                    ) from None
                if key in seen:
                    raise yaml.constructor.ConstructorError(
                        f"key {excerpt(key)} first given at line {seen[key].line + 1}",
                        None,
                        f"duplicate key {excerpt(key)} (PyYAML would silently keep the last one); "
                        "give each key once",
                        key_node.start_mark,
                    )
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)


_StrictLoader.add_implicit_resolver("tag:yaml.org,2002:float", _FLOAT_12, list("-+0123456789"))


def _where(err: yaml.YAMLError) -> str:
    mark = getattr(err, "problem_mark", None)
    if mark is None:
        return ""
    return f" at line {mark.line + 1}, column {mark.column + 1}"


def _describe(err: yaml.YAMLError) -> str:
    problem = getattr(err, "problem", None) or str(err)
    context = getattr(err, "context", None)
    extra = f" ({context})" if context and "duplicate" in str(problem) else ""
    return f"not valid YAML{_where(err)}: {problem}{extra}"


def _check_events(text: str, source: str, limits: YamlLimits, error: type[InputError]) -> None:
    """Refuse nesting deeper than the limit before the (recursive) composer sees it."""
    loader = _StrictLoader(text)
    depth = 0
    try:
        while loader.check_event():
            ev = loader.get_event()
            if isinstance(ev, yaml.CollectionStartEvent):
                depth += 1
                if depth > limits.max_depth:
                    line = ev.start_mark.line + 1 if ev.start_mark else "?"
                    raise ResourceLimitError(
                        f"nesting deeper than {limits.max_depth} levels at line {line}; "
                        "allowed: at most that many nested mappings or lists "
                        "(raise POSMOOR_MAX_YAML_DEPTH if this is intended)",
                        source,
                    )
            elif isinstance(ev, yaml.CollectionEndEvent):
                depth -= 1
    except yaml.YAMLError as err:
        if "nesting depth" in str(err):  # PyYAML >= 6.0.5 has a parser depth limit of its own
            raise ResourceLimitError(
                f"nesting deeper than {limits.max_depth} levels ({_describe(err)}); allowed: at "
                "most that many nested mappings or lists",
                source,
            ) from None
        raise error(_describe(err), source) from None
    finally:
        loader.dispose()


def _expanded_size(root, limit: int) -> int:
    """Number of nodes the document holds once every alias is expanded (stops past ``limit``).

    Memoised on node identity, so an alias bomb is counted in time linear in its text.
    """
    size: dict[int, int] = {}
    on_path: set[int] = set()
    stack: list[tuple[Any, bool]] = [(root, False)]
    while stack:
        node, done = stack.pop()
        nid = id(node)
        if done:
            on_path.discard(nid)
            if isinstance(node, yaml.SequenceNode):
                kids = node.value
            else:
                kids = [n for kv in node.value for n in kv]
            total = 1 + sum(size[id(k)] for k in kids)
            size[nid] = min(total, limit + 1)
            continue
        if nid in size:
            continue
        if isinstance(node, yaml.ScalarNode):
            size[nid] = 1
            continue
        if nid in on_path:
            return limit + 1  # a recursive alias (&a [*a]) expands without end
        on_path.add(nid)
        stack.append((node, True))
        kids = (
            node.value
            if isinstance(node, yaml.SequenceNode)
            else [n for kv in node.value for n in kv]
        )
        for k in kids:
            if id(k) in on_path:
                return limit + 1
            if id(k) not in size:
                stack.append((k, False))
    return size[id(root)]


def load_yaml_text(
    text: str,
    source: str,
    error: type[InputError] = InputError,
    limits: YamlLimits | None = None,
) -> Any:
    """Parse one YAML document within the limits; ``None`` for an empty document.

    Raises ``error`` (a subclass of :class:`~posmoor.errors.InputError`) naming ``source``
    and the line for malformed YAML and duplicate keys; :class:`ResourceLimitError` past a limit.
    """
    lim = limits or YamlLimits.from_env()
    n_bytes = len(text.encode("utf-8", errors="replace"))
    if n_bytes > lim.max_bytes:
        raise ResourceLimitError(
            f"{n_bytes / 2**20:.1f} MB of text; allowed: at most {lim.max_bytes / 2**20:.0f} MB "
            "(raise POSMOOR_MAX_INPUT_MB if this is intended)",
            source,
        )
    _check_events(text, source, lim, error)
    loader = _StrictLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        n = _expanded_size(node, lim.max_nodes)
        if n > lim.max_nodes:
            raise ResourceLimitError(
                f"more than {lim.max_nodes} values once its aliases (*name) are expanded; "
                "allowed: at most that many (raise POSMOOR_MAX_YAML_NODES if this is intended)",
                source,
            )
        return loader.construct_document(node)
    except yaml.YAMLError as err:
        raise error(_describe(err), source) from None
    except InputError:
        raise
    except (ValueError, TypeError, OverflowError, ArithmeticError, RecursionError) as err:
        raise error(f"not valid YAML: {excerpt(str(err))}", source) from None
    finally:
        loader.dispose()


def read_text_file(
    path: str | Path,
    error: type[InputError] = InputError,
    what: str = "file",
    limits: YamlLimits | None = None,
) -> str:
    """The text of a UTF-8 input file, refused before reading if missing, a folder or too big."""
    lim = limits or YamlLimits.from_env()
    p = Path(path)
    source = str(p)
    try:
        if p.is_dir():
            raise error(f"{source} is a folder; allowed: a {what} (YAML file)", source)
        if not p.is_file():
            raise error(f"{what} not found: it does not exist; allowed: an existing file", source)
        n = p.stat().st_size
        if n > lim.max_bytes:
            raise ResourceLimitError(
                f"{n / 2**20:.1f} MB; allowed: at most {lim.max_bytes / 2**20:.0f} MB "
                "(raise POSMOOR_MAX_INPUT_MB if this is intended)",
                source,
            )
        raw = p.read_bytes()
    except OSError as err:
        raise error(f"cannot read {what} {source}: {err.strerror or err}", source) from None
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as err:
        line = raw[: err.start].count(b"\n") + 1
        raise error(
            f"not UTF-8 text: byte {raw[err.start : err.start + 1]!r} at line {line}; "
            "allowed: a UTF-8 encoded YAML file",
            source,
        ) from None


def load_yaml_file(
    path: str | Path,
    error: type[InputError] = InputError,
    what: str = "file",
    limits: YamlLimits | None = None,
    allow_empty: bool = False,
) -> Any:
    """Read and parse a YAML input file within the limits (see :func:`load_yaml_text`).

    An empty or comment-only file is refused unless ``allow_empty``: running the defaults
    because a file came out empty is a silent wrong answer.
    """
    lim = limits or YamlLimits.from_env()
    text = read_text_file(path, error, what, lim)
    data = load_yaml_text(text, str(path), error, lim)
    if data is None and not allow_empty:
        raise error(
            f"the {what} is empty (or holds only comments); allowed: a mapping of keys", str(path)
        )
    return data
