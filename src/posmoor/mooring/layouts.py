"""Spread-mooring layouts: a builder from azimuths and radius, a line-setup (pretension) solver,
and the built-in ``north-sea`` (default) and ``thesis`` (Table B.3, errata 15) layouts."""

from __future__ import annotations

import dataclasses
import math
import warnings
from importlib import resources
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from posmoor.errors import LayoutError
from posmoor.mooring.catenary import catenary_kernel
from posmoor.mooring.layout_schema import validate_layout
from posmoor.mooring.line_types import (
    LineComposition,
    LineType,
    PointLoad,
    Segment,
    polyester,
    six_strand_wire,
    spiral_strand_wire,
    studless_chain,
    studlink_chain,
)
from posmoor.mooring.system import MooringError, MooringSystem, MooringWarning

Array = NDArray[np.float64]

__all__ = [
    "CYBERRIG1_HULL",
    "DEFAULT_LAYOUT",
    "corner_fairleads",
    "layout_from_dict",
    "length_for_pretension",
    "list_layouts",
    "load_layout",
    "spread",
]

DEFAULT_LAYOUT = "north-sea"
CYBERRIG1_HULL = (59.25, 47.75)
"""Half length and half breadth of the CyberRig I hull plan (fairleads must lie inside). [m]"""

_LINE_TYPES = {
    "studless_chain": studless_chain,
    "studlink_chain": studlink_chain,
    "spiral_strand_wire": spiral_strand_wire,
    "six_strand_wire": six_strand_wire,
    "polyester": polyester,
}


def corner_fairleads(azimuths_deg: ArrayLike, half_x: float, half_y: float, z: float) -> Array:
    """Fairleads at the column corners, each line to the corner in its own quadrant.

    Parameters
    ----------
    azimuths_deg : (n,) array
        Line azimuths from the rig's x-axis, clockwise (towards starboard). [deg]
    half_x, half_y : float
        Corner coordinates ``(+-half_x, +-half_y)`` in the body frame. [m]
    z : float
        Fairlead depth below the waterline (body z, down). [m]

    Returns
    -------
    (n, 3) array
        Body-frame fairlead positions. [m]
    """
    a = np.radians(np.asarray(azimuths_deg, dtype=float))
    c, s = np.cos(a), np.sin(a)
    if np.any(np.isclose(c, 0.0, atol=1e-12)) or np.any(np.isclose(s, 0.0, atol=1e-12)):
        raise MooringError(
            f"azimuths_deg={np.degrees(a).tolist()}: a line on a body axis (0, 90, 180, 270 deg) "
            "has no quadrant corner; give the fairleads explicitly"
        )
    return np.column_stack((np.sign(c) * half_x, np.sign(s) * half_y, np.full(a.size, z)))


def length_for_pretension(
    pretension: float, span: float, rise: float, line_type: LineType
) -> float:
    """Unstretched length giving a fairlead tension at rest (the line-setup solver).

    The fairlead tension ``T(L)`` of the elastic catenary (Jonkman 2007) falls monotonically
    with the length L, from the taut value at ``L = chord / (1 + T/EA)`` to the hanging value
    ``w rise`` when the whole span lies on the seabed; Brent's method finds L.

    Parameters
    ----------
    pretension : float
        Target fairlead tension. [N]
    span, rise : float
        Horizontal anchor-fairlead distance and fairlead height above the anchor. [m]
    line_type : LineType

    Returns
    -------
    float
        Length. [m]

    Raises
    ------
    MooringError
        If the target is outside ``(w rise, MBL)``.
    """
    from scipy.optimize import brentq

    ea, w, cb, mbl = line_type.ea, line_type.w, line_type.seabed_friction, line_type.mbl
    t_min = w * rise
    if not (t_min < pretension < mbl):
        raise MooringError(
            f"pretension={pretension!r} N is outside the reachable range "
            f"({t_min:.4g}, {mbl:.4g}) N: above the hanging weight w*rise and below the MBL"
        )

    def tension(length):
        r = catenary_kernel(span, rise, length, ea, w, cb, True, 0.0, 0.0, 1e-12, 200)
        return math.hypot(r[0], r[1]) - pretension

    chord = math.hypot(span, rise)
    lo = chord / (1.0 + 1.05 * pretension / ea)
    hi = span + rise
    return float(brentq(tension, lo, hi, xtol=1e-9, rtol=1e-14))


def spread(
    azimuths_deg: ArrayLike,
    anchor_radius: float,
    fairleads_body: ArrayLike,
    line_type: LineType | LineComposition,
    depth: float,
    *,
    length: float | ArrayLike | None = None,
    pretension: float | ArrayLike | None = None,
    name: str = "spread",
    hull_half: tuple[float, float] | None = CYBERRIG1_HULL,
    warn: bool = True,
    **diagnostics: Any,
) -> MooringSystem:
    """A spread mooring from azimuths, anchor radius, fairleads and one line type.

    Parameters
    ----------
    azimuths_deg : (n,) array
        Anchor azimuths from the rig's x-axis (North at rest), clockwise. [deg]
    anchor_radius : float
        Horizontal distance of the anchors from the rig centre (CO at rest). [m]
    fairleads_body : (n, 3) array
        Fairlead positions, body frame about CO (z down). [m]
    line_type : LineType or LineComposition
        Material of every line (one homogeneous segment), or the composition of every line
        (segments anchor to fairlead with their lengths; then neither ``length`` nor
        ``pretension`` is given). A polyester segment on the seabed at rest is an error.
    depth : float
        Water depth; anchors lie on the seabed. [m]
    length : float or (n,) array, optional
        Unstretched line length(s). [m]
    pretension : float or (n,) array, optional
        Fairlead tension(s) at rest, instead of ``length``: each length is solved by
        :func:`length_for_pretension`. [N]
    name : str
        Layout name.
    hull_half : (float, float) or None
        Half length and half breadth of the hull plan; fairleads outside are an error
        (``None`` skips the check). [m]
    warn : bool
        Issue :class:`MooringWarning` for the diagnostics (taut, uplift, MBL close).
    **diagnostics
        Passed to :meth:`MooringSystem.diagnostics`.

    Returns
    -------
    MooringSystem
    """
    az = np.atleast_1d(np.asarray(azimuths_deg, dtype=float))
    n = az.size
    fb = np.array(fairleads_body, dtype=float, ndmin=2)
    if fb.shape != (n, 3):
        raise MooringError(f"fairleads_body has shape {fb.shape}; it must be ({n}, 3)")
    if not (math.isfinite(anchor_radius) and anchor_radius > 0.0):
        raise MooringError(f"anchor_radius={anchor_radius!r} m must be finite and > 0")
    if not (math.isfinite(depth) and depth > 0.0):
        raise MooringError(f"depth={depth!r} m must be finite and > 0")
    if hull_half is not None:
        hx, hy = hull_half
        for i, f in enumerate(fb):
            if abs(f[0]) > hx or abs(f[1]) > hy:
                raise MooringError(
                    f"line {i + 1}: fairlead (x, y) = ({f[0]:g}, {f[1]:g}) m is outside the hull "
                    f"plan |x| <= {hx:g}, |y| <= {hy:g} m"
                )
    for i, f in enumerate(fb):
        if not (0.0 <= f[2] < depth):
            raise MooringError(
                f"line {i + 1}: fairlead z={float(f[2])!r} m (body, down) must lie between the "
                f"waterline (0) and the seabed ({depth!r} m)"
            )
    a = np.radians(az)
    anchors = np.column_stack(
        (anchor_radius * np.cos(a), anchor_radius * np.sin(a), np.full(n, float(depth)))
    )
    if isinstance(line_type, LineComposition):
        if length is not None or pretension is not None:
            raise MooringError(
                "a line composition carries its segment lengths: give neither length= nor "
                "pretension="
            )
        lines = (line_type,) * n
    elif (length is None) == (pretension is None):
        raise MooringError("give exactly one of length= or pretension=")
    if isinstance(line_type, LineComposition):
        pass
    elif length is not None:
        lengths = np.broadcast_to(np.asarray(length, dtype=float), (n,)).copy()
        for i, L in enumerate(lengths.tolist()):
            if not (math.isfinite(L) and L > 0.0):
                raise MooringError(f"line {i + 1}: length={L!r} m must be finite and > 0")
    else:
        pt = np.broadcast_to(np.asarray(pretension, dtype=float), (n,))
        lengths = np.empty(n)
        for i in range(n):
            d = fb[i] - anchors[i]
            lengths[i] = length_for_pretension(
                float(pt[i]), math.hypot(d[0], d[1]), float(-d[2]), line_type
            )
    if not isinstance(line_type, LineComposition):
        lines = tuple(LineComposition.single(line_type, float(L)) for L in lengths)
    system = MooringSystem(anchors, fb, lines, float(depth), name=name)
    if isinstance(line_type, LineComposition):
        from posmoor.mooring.composition import check_fibre_off_seabed

        try:
            check_fibre_off_seabed(system)
        except ValueError as e:
            raise MooringError(f"layout {name!r}: {e}") from None
    if warn:
        msgs = system.diagnostics(**diagnostics)
        for m in msgs:
            warnings.warn(f"mooring layout {name!r}: {m}", MooringWarning, stacklevel=2)
    return system


# --- built-in layouts (YAML) -----------------------------------------------------------------


def _data_dir():
    return resources.files("posmoor.mooring") / "data"


def list_layouts() -> list[str]:
    """Names of the built-in layouts."""
    return sorted(p.name[:-5] for p in _data_dir().iterdir() if p.name.endswith(".yaml"))


def _line_type_from(spec: dict[str, Any], where: str) -> LineType:
    kind = spec.get("kind")
    if kind not in _LINE_TYPES:
        raise MooringError(
            f"{where}.kind={kind!r} is not a known line type; use one of {', '.join(_LINE_TYPES)}"
        )
    d = spec.get("d")
    if not isinstance(d, (int, float)):
        raise MooringError(f"{where}.d={d!r} must be the nominal diameter in m")
    if "grade" in spec and not kind.endswith("_chain"):
        raise MooringError(f"{where}.grade={spec['grade']!r}: only chain has a grade")
    kwargs = {"grade": spec["grade"]} if "grade" in spec else {}
    lt = _LINE_TYPES[kind](float(d), **kwargs)
    if "seabed_friction" in spec:
        cb = spec["seabed_friction"]
        if not (isinstance(cb, (int, float)) and cb >= 0.0):
            raise MooringError(f"{where}.seabed_friction={cb!r} must be a number >= 0")
        lt = dataclasses.replace(lt, seabed_friction=float(cb))
    return lt


def _composition_from(spec: Any, where: str) -> LineComposition:
    """A ``line_composition`` mapping: ``segments`` (anchor first; each a line type with its
    ``length`` [m]) and optional ``point_loads`` (``after_segment`` (1-based: the joint at the
    top of that segment), ``mass`` [kg], ``volume`` [m^3], ``name``)."""
    if not isinstance(spec, dict) or not isinstance(spec.get("segments"), list):
        raise MooringError(f"{where}.segments must be a list of segments (anchor first)")
    segs = []
    for k, sg in enumerate(spec["segments"]):
        w = f"{where}.segments[{k + 1}]"
        if not isinstance(sg, dict):
            raise MooringError(f"{w}={sg!r} must be a mapping with kind, d and length")
        length = sg.get("length")
        if not (isinstance(length, (int, float)) and math.isfinite(length) and length > 0):
            raise MooringError(f"{w}.length={length!r} must be the unstretched length in m (> 0)")
        lt_spec = {k2: v for k2, v in sg.items() if k2 != "length"}
        segs.append(Segment(_line_type_from(lt_spec, w), float(length)))
    pls = []
    for k, pl in enumerate(spec.get("point_loads") or []):
        w = f"{where}.point_loads[{k + 1}]"
        j = pl.get("after_segment") if isinstance(pl, dict) else None
        if not (isinstance(j, int) and 1 <= j <= len(segs) - 1):
            raise MooringError(
                f"{w}.after_segment={j!r} must be an interior joint 1..{len(segs) - 1} "
                "(the joint at the top of that segment, counted from the anchor)"
            )
        mass, vol = pl.get("mass", 0.0), pl.get("volume", 0.0)
        for nm, v in (("mass", mass), ("volume", vol)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise MooringError(f"{w}.{nm}={v!r} must be a number >= 0 (kg, m^3)")
        pls.append(PointLoad(j, float(mass), float(vol), str(pl.get("name", ""))))
    return LineComposition(tuple(segs), tuple(pls))


def layout_from_dict(data: dict[str, Any], **overrides: Any) -> MooringSystem:
    """A spread from a layout mapping (the built-in YAML format).

    Keys: ``name``, ``depth`` [m], ``azimuths_deg``, ``anchor_radius`` [m], ``line_type``
    (``kind``, ``d`` [m], optional ``grade`` and ``seabed_friction``) with ``length`` [m] or
    ``pretension`` [N], or instead ``line_composition`` (``segments`` anchor first, each a
    line type with ``length`` [m]; ``point_loads`` with ``after_segment``, ``mass`` [kg],
    ``volume`` [m^3]), and either ``fairleads_body`` ((n, 3) [m]) or ``fairlead_corners``
    (``half_x``, ``half_y`` [m]) with ``fairlead_z`` [m, body z down]; optional ``hull_half``
    [m]. ``overrides`` replace keys (e.g. ``fairlead_z=0.0``).
    """
    if not isinstance(data, dict):
        raise LayoutError(
            f"the layout must be a mapping of keys, got {type(data).__name__}", "layout"
        )
    d = {**data, **{k: v for k, v in overrides.items() if v is not None}}
    name = str(d.get("name", "layout"))
    d = validate_layout(d, repr(name))  # every key, unit and range (layout_schema.py)
    if "line_composition" in d:
        lt = _composition_from(d["line_composition"], f"layout {name!r}: line_composition")
    else:
        lt = _line_type_from(d["line_type"], f"layout {name!r}: line_type")
    if "fairleads_body" in d:
        fb = np.asarray(d["fairleads_body"], dtype=float)
    else:
        c = d["fairlead_corners"]
        fb = corner_fairleads(d["azimuths_deg"], c["half_x"], c["half_y"], d["fairlead_z"])
    hull = d.get("hull_half", CYBERRIG1_HULL)
    return spread(
        d["azimuths_deg"], float(d["anchor_radius"]), fb, lt, float(d["depth"]),
        length=d.get("length"), pretension=d.get("pretension"), name=name,
        hull_half=None if hull is None else tuple(hull),
    )  # fmt: skip


def load_layout(name: str = DEFAULT_LAYOUT, **overrides: Any) -> MooringSystem:
    """A built-in layout by name (``north-sea``, ``thesis``), a YAML file or a MoorDyn input
    file (``.dat``, :func:`posmoor.mooring.moordyn_io.load_moordyn`).

    Parameters
    ----------
    name : str
        Layout name or path.
    **overrides
        Keys of the layout mapping to replace, e.g. ``fairlead_z=0.0`` for the thesis
        layout with its fairleads at the waterline.

    Returns
    -------
    MooringSystem
        Diagnostics are issued as :class:`MooringWarning`.
    """
    from pathlib import Path

    from posmoor.safe_yaml import load_yaml_file, load_yaml_text

    p = Path(name)
    from posmoor.mooring.moordyn_io import is_moordyn_file, load_moordyn

    if is_moordyn_file(p):
        return load_moordyn(p, fairlead_z=overrides.get("fairlead_z"))
    if p.suffix in (".yaml", ".yml") or p.exists() or "/" in str(name):
        data = load_yaml_file(p, LayoutError, "layout file")
    else:
        f = _data_dir() / f"{name}.yaml"
        if not f.is_file():
            raise MooringError(
                f"layout={name!r} is not a built-in layout ({', '.join(list_layouts())}) "
                "or a YAML file"
            )
        data = load_yaml_text(f.read_text(), f"built-in layout {name!r}", LayoutError)
    return layout_from_dict(data, **overrides)
