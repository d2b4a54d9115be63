"""MoorDyn v1/v2 input files in and out (issue 15 item 2), converted at the boundary.

MoorDyn (Hall, MoorDyn user guide, moordyn.readthedocs.io, "Input file" v1 and v2 formats)
writes positions in a frame with x forward, y to port and z UP from the still waterline;
posmoor uses NED / body axes with y to starboard and z DOWN (conventions.md), so a vector
converts with diag(1, -1, -1) both ways. MoorDyn line types give the volume-equivalent diameter
(``Diam``), mass per length, EA (a number, or a file with a strain-tension table), damping, EI
and the drag / added-mass coefficients; they carry neither a breaking load nor a construction,
so a posmoor line-type name (``studless_chain_R4_84mm``, as ``export`` writes) restores both,
and any other name is taken as studless chain of nominal diameter Diam / 1.8, grade R3, with
its MBL marked "check" in the line type's ``source``. MoorDyn's seabed friction is global
(option ``mu_kA``, axial kinetic friction, default 0): it applies to every imported line type
when given; otherwise posmoor-named types keep their posmoor default and others get 0, as in
MoorDyn.

Every posmoor line runs from a ``Fixed`` (anchor) point to a ``Vessel``/``Coupled`` point
through ``Connect``/``Free`` points (the joints, whose mass and volume are clump weights or
buoys). Rods, bodies, branched points and options that change the statics and that posmoor
cannot represent are refused by name, never ignored.
"""

from __future__ import annotations

import dataclasses
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from posmoor.constants import GRAVITY, RHO_SEA
from posmoor.mooring.composition import solve_composition
from posmoor.mooring.line_types import (
    LineComposition,
    LineType,
    PointLoad,
    Segment,
    chain_mbl,
    polyester,
    six_strand_wire,
    spiral_strand_wire,
    studless_chain,
    studlink_chain,
    wet_weight_per_length,
)
from posmoor.mooring.system import MooringError, MooringSystem

__all__ = ["MoorDynModel", "export_moordyn", "load_moordyn", "parse_moordyn", "to_system"]

FLIP = np.array([1.0, -1.0, -1.0])
"""MoorDyn (x fwd, y port, z up) <-> posmoor NED / body (x fwd, y stbd, z down)."""

# Options that do not change the quasi-static solution (dynamic-solver settings, outputs):
# kept for export. The statics-relevant ones are read: WtrDpth (depth), WtrDnsty (density),
# g (gravity), mu_kA (seabed friction). WaveKin / Currents must be 0 (posmoor's catenaries
# carry no hydrodynamic load).
_DYNAMIC_OPTIONS = {
    "dtm", "kbot", "cbot", "dtic", "tmaxic", "cdscaleic", "threshic", "dtout", "writelog",
    "echo", "mu_kt", "mc", "cv", "fricdamp", "statdynfricscale", "writeunits", "frequency",
    "dtwave", "disablewarnings",
}  # fmt: skip
_STATIC_OPTIONS = {"wtrdpth": "depth", "wtrdnsty": "rho", "rhow": "rho", "g": "g", "gravity": "g"}
_ZERO_ONLY = {"wavekin", "currents"}
_UNSUPPORTED_SECTIONS = ("ROD", "BODY", "BODIES", "FAILURE", "CONTROL", "EXTERNAL")


@dataclass
class MoorDynModel:
    """The content of a MoorDyn input file, in MoorDyn's own frame and units (SI).

    Attributes
    ----------
    title : str
        The free-text line under the file header.
    line_types : list of dict
        ``name``, ``d`` (volume-equivalent diameter) [m], ``m`` [kg/m], ``ea`` [N] or
        ``ea_table`` (strain, tension) [-, N], ``ba`` [N s] (or -zeta), ``ei`` [N m^2],
        ``cd``, ``ca``, ``cdax``, ``caax`` [-].
    points : list of dict
        ``id``, ``kind`` (fixed, vessel, free), ``r`` (MoorDyn frame, z up) [m], ``m`` [kg],
        ``v`` [m^3], ``cda`` [m^2], ``ca`` [-].
    lines : list of dict
        ``id``, ``type``, ``a``, ``b`` (point ids), ``length`` [m], ``nsegs``, ``outputs``.
    options : dict
        Option name -> value text, in file order.
    outputs : list of str
        Output channel names.
    version : int
        1 or 2 (the table layout read).
    """

    title: str = ""
    line_types: list[dict[str, Any]] = field(default_factory=list)
    points: list[dict[str, Any]] = field(default_factory=list)
    lines: list[dict[str, Any]] = field(default_factory=list)
    options: dict[str, str] = field(default_factory=dict)
    outputs: list[str] = field(default_factory=list)
    version: int = 2


def _is_header(line: str) -> bool:
    return line.lstrip().startswith("---")


def _num(tok: str, what: str) -> float:
    try:
        return float(tok)
    except ValueError:
        raise MooringError(f"MoorDyn file: {what}={tok!r} is not a number") from None


def parse_moordyn(text: str, base_dir: Path | None = None) -> MoorDynModel:
    """Parse a MoorDyn v1 or v2 input file.

    Parameters
    ----------
    text : str
        File content.
    base_dir : Path, optional
        Folder for relative EA-table files (a line type whose EA is a file name).

    Returns
    -------
    MoorDynModel

    Raises
    ------
    MooringError
        For a section, point type, option or value posmoor does not support (named).
    """
    lines = text.splitlines()
    model = MoorDynModel()
    sections: list[tuple[str, list[str]]] = []
    cur: list[str] | None = None
    head_seen = 0
    for ln in lines:
        if _is_header(ln):
            head_seen += 1
            name = ln.strip("-= \t").upper()
            cur = []
            sections.append((name, cur))
            continue
        if cur is None:
            continue
        cur.append(ln)
    if not sections:
        raise MooringError("MoorDyn file: no '----' section headers found; not a MoorDyn input")
    # The first block (the file header) holds the title and, in some files, Echo.
    first_name, first_rows = sections[0]
    if "MOORDYN" in first_name or not any(
        k in first_name for k in ("LINE", "POINT", "NODE", "OPTION")
    ):
        rows = [r for r in first_rows if r.strip()]
        model.title = rows[0].strip() if rows else ""
        for r in rows[1:]:
            toks = r.split()
            if len(toks) >= 2 and toks[1].lower() != "echo":
                raise MooringError(f"MoorDyn file: header line {r.strip()!r} is not understood")
        sections = sections[1:]
    for name, rows in sections:
        body = [r for r in rows if r.strip()]
        if name.startswith("END") or "NEED THIS LINE" in name:
            continue
        if "TYPE" in name and "ROD" not in name or "LINE DICTIONARY" in name:
            model.line_types = _parse_types(body, base_dir, model)
        elif "POINT" in name or "NODE" in name or "CONNECTION" in name:
            model.points = _parse_points(body)
        elif name.startswith("LINE"):
            model.lines = _parse_lines(body)
        elif "OPTION" in name:
            for r in body:
                toks = r.split()
                if len(toks) >= 2:
                    model.options[toks[1]] = toks[0]
        elif name.startswith("OUTPUT"):
            for r in body:
                t = r.strip()
                if t.upper() == "END":
                    break
                model.outputs.append(t)
        elif any(name.startswith(u) or u in name.split() for u in _UNSUPPORTED_SECTIONS):
            data = [r for r in body[2:] if not r.lstrip().startswith(("(", "#"))]
            if data:
                raise MooringError(
                    f"MoorDyn file: section {name!r} ({len(data)} entries) is not supported "
                    "(posmoor reads line types, points, lines, options and outputs; rods and "
                    "bodies have no posmoor equivalent)"
                )
        else:
            raise MooringError(f"MoorDyn file: unknown section {name!r}")
    _check_options(model.options)
    return model


def _table_rows(body: list[str]) -> tuple[list[str], list[list[str]]]:
    if len(body) < 2:
        return [], []
    names = body[0].split()
    return names, [r.split() for r in body[2:]]


def _parse_types(body, base_dir, model) -> list[dict[str, Any]]:
    names, rows = _table_rows(body)
    v1 = any(n.lower() in ("can", "cdn") for n in names)
    model.version = 1 if v1 else 2
    out = []
    for toks in rows:
        need = 9 if v1 else 10
        if len(toks) < need:
            raise MooringError(
                f"MoorDyn file: line type row {' '.join(toks)!r} has {len(toks)} columns; "
                f"the v{1 if v1 else 2} table needs {need}"
            )
        nm = toks[0]
        what = f"line type {nm!r}"
        lt: dict[str, Any] = {
            "name": nm,
            "d": _num(toks[1], f"{what} Diam"),
            "m": _num(toks[2], f"{what} MassDen"),
        }
        try:
            lt["ea"] = float(toks[3])
        except ValueError:
            lt["ea_file"] = toks[3]
            lt["ea_table"] = _read_ea_table(toks[3], base_dir, what)
        lt["ba"] = _num(toks[4], f"{what} BA")
        if v1:
            lt["ei"] = 0.0
            lt["ca"], lt["caax"], lt["cd"], lt["cdax"] = (
                _num(t, f"{what} {c}")
                for t, c in zip(toks[5:9], ("Can", "Cat", "Cdn", "Cdt"), strict=True)
            )
        else:
            lt["ei"] = _num(toks[5], f"{what} EI")
            lt["cd"], lt["ca"], lt["cdax"], lt["caax"] = (
                _num(t, f"{what} {c}")
                for t, c in zip(toks[6:10], ("Cd", "Ca", "CdAx", "CaAx"), strict=True)
            )
            if lt["ei"] != 0.0:
                raise MooringError(
                    f"MoorDyn file: {what} EI={toks[5]} (bending stiffness) is not supported by "
                    "posmoor's catenary lines; use 0"
                )
        out.append(lt)
    return out


def _read_ea_table(fname: str, base_dir: Path | None, what: str) -> tuple[list[float], list]:
    p = Path(fname) if base_dir is None else base_dir / fname
    if not p.is_file():
        raise MooringError(f"MoorDyn file: {what} EA={fname!r} is neither a number nor a file")
    strain, tension = [], []
    for r in p.read_text().splitlines():
        toks = r.split()
        try:
            s, t = float(toks[0]), float(toks[1])
        except (ValueError, IndexError):
            continue  # header lines of the table file
        strain.append(s)
        tension.append(t)
    return strain, tension


def _point_kind(t: str, pid: int) -> str:
    t = t.lower()
    if t.startswith(("fix", "anch")):
        return "fixed"
    if t.startswith(("ves", "coupled", "fair")):
        return "vessel"
    if t.startswith(("con", "free")):
        return "free"
    raise MooringError(
        f"MoorDyn file: point {pid} has attachment {t!r}; posmoor supports Fixed (anchor), "
        "Vessel/Coupled (fairlead) and Connect/Free points (bodies are not supported)"
    )


def _parse_points(body) -> list[dict[str, Any]]:
    names, rows = _table_rows(body)
    v1 = len(names) >= 12 or any(n.upper() == "FX" for n in names)
    out = []
    for toks in rows:
        if len(toks) < (12 if v1 else 9):
            raise MooringError(f"MoorDyn file: point row {' '.join(toks)!r} is too short")
        pid = int(_num(toks[0], "point ID"))
        z = toks[4]
        if z.lower().startswith("seabed"):
            raise MooringError(
                f"MoorDyn file: point {pid} Z='seabed' needs a water depth; give the number"
            )
        p = {
            "id": pid,
            "kind": _point_kind(toks[1], pid),
            "r": np.array([_num(t, f"point {pid} position") for t in toks[2:5]]),
            "m": _num(toks[5], f"point {pid} M"),
            "v": _num(toks[6], f"point {pid} V"),
        }
        if v1:
            f = [_num(t, f"point {pid} F") for t in toks[7:10]]
            if any(f):
                raise MooringError(
                    f"MoorDyn file: point {pid} has an external force {f}; not supported"
                )
            p["cda"], p["ca"] = _num(toks[10], "CdA"), _num(toks[11], "CA")
        else:
            p["cda"], p["ca"] = _num(toks[7], "CdA"), _num(toks[8], "CA")
        out.append(p)
    return out


def _parse_lines(body) -> list[dict[str, Any]]:
    names, rows = _table_rows(body)
    low = [n.lower() for n in names]
    v1 = "nodeanch" in low or "nodefair" in low
    out = []
    for toks in rows:
        if len(toks) < 6:
            raise MooringError(f"MoorDyn file: line row {' '.join(toks)!r} is too short")
        lid = int(_num(toks[0], "line ID"))
        if v1:  # Line LineType UnstrLen NumSegs NodeAnch NodeFair Flags
            length, nseg, a, b = toks[2], toks[3], toks[4], toks[5]
            outs = toks[6] if len(toks) > 6 else "-"
        else:  # ID LineType AttachA AttachB UnstrLen NumSegs Outputs
            a, b, length, nseg = toks[2], toks[3], toks[4], toks[5]
            outs = toks[6] if len(toks) > 6 else "-"
        out.append({
            "id": lid, "type": toks[1], "a": int(_num(a, f"line {lid} AttachA")),
            "b": int(_num(b, f"line {lid} AttachB")),
            "length": _num(length, f"line {lid} UnstrLen"),
            "nsegs": int(_num(nseg, f"line {lid} NumSegs")), "outputs": outs,
        })  # fmt: skip
    return out


def _check_options(options: dict[str, str]) -> None:
    for k, v in options.items():
        kl = k.lower()
        if kl in _DYNAMIC_OPTIONS or kl in _STATIC_OPTIONS or kl == "mu_ka":
            continue
        if kl in _ZERO_ONLY:
            if float(v) != 0.0:
                raise MooringError(
                    f"MoorDyn file: option {k}={v} is not supported (posmoor's quasi-static "
                    "lines carry no wave or current load); use 0"
                )
            continue
        raise MooringError(
            f"MoorDyn file: option {k}={v} is not supported; posmoor reads "
            f"{', '.join(sorted(_STATIC_OPTIONS))}, mu_kA and keeps the dynamic-solver "
            f"settings {', '.join(sorted(_DYNAMIC_OPTIONS))}"
        )


# --- to posmoor -----------------------------------------------------------------------------

_NAME_RE = (
    (re.compile(r"^(studless_chain|studlink_chain)_(R\w+)_(\d+)mm$"), "chain"),
    (re.compile(r"^six_strand_wire_(iwrc|fibre)_(\d+)mm$"), "six"),
    (re.compile(r"^(spiral_strand_wire|polyester)_(\d+)mm$"), "plain"),
)
_FACTORIES = {
    "studless_chain": studless_chain,
    "studlink_chain": studlink_chain,
    "spiral_strand_wire": spiral_strand_wire,
    "polyester": polyester,
}


def _posmoor_type(spec: dict[str, Any], rho: float, g: float, mu: float | None) -> LineType:
    name = spec["name"]
    base: LineType | None = None
    for rx, how in _NAME_RE:
        m = rx.match(name)
        if not m:
            continue
        if how == "chain":
            base = _FACTORIES[m.group(1)](int(m.group(3)) / 1e3, m.group(2), rho)
        elif how == "six":
            base = six_strand_wire(int(m.group(2)) / 1e3, m.group(1), rho)  # type: ignore[arg-type]
        else:
            base = _FACTORIES[m.group(1)](int(m.group(2)) / 1e3, rho)
        break
    if base is None:
        d_nom = spec["d"] / 1.8
        base = dataclasses.replace(
            studless_chain(min(max(d_nom, 0.005), 0.3), "R3", rho),
            name=name,
            d=d_nom,
            mbl=chain_mbl(d_nom, "R3"),
            seabed_friction=0.0,
            source=(
                f"MoorDyn file line type {name!r}: MBL not in the file, taken as R3 studless "
                f"chain of nominal d = Diam/1.8 = {d_nom * 1e3:.1f} mm (check)"
            ),
        )
    table = None
    if "ea_table" in spec:
        s, t = spec["ea_table"]
        table = (tuple(s), tuple(t))
    ea = spec.get("ea", base.ea)
    return dataclasses.replace(
        base,
        mass_per_length=spec["m"],
        d_volume=spec["d"],
        w=wet_weight_per_length(spec["m"], spec["d"], rho, g),
        ea=ea,
        cd_normal=spec["cd"],
        ca_normal=spec["ca"],
        # MoorDyn's axial drag is per perimeter (pi D), posmoor's per diameter (thesis
        # eq. 2.16a; as in benchmarks/moordyn_peer.py).
        cd_axial=spec["cdax"] * math.pi,
        ca_axial=spec["caax"],
        seabed_friction=base.seabed_friction if mu is None else mu,
        load_strain=table if table is not None else base.load_strain,
    )


def to_system(model: MoorDynModel, name: str = "moordyn") -> MooringSystem:
    """The MoorDyn model as a posmoor ``MooringSystem`` (frames converted).

    Raises
    ------
    MooringError
        For lines that do not connect an anchor to a fairlead in a chain (named).
    """
    opts = {k.lower(): v for k, v in model.options.items()}
    rho = float(opts.get("wtrdnsty", opts.get("rhow", RHO_SEA)))
    g = float(opts.get("g", opts.get("gravity", GRAVITY)))
    mu = float(opts["mu_ka"]) if "mu_ka" in opts else None
    types = {t["name"]: _posmoor_type(t, rho, g, mu) for t in model.line_types}
    pts = {p["id"]: p for p in model.points}
    if len(pts) != len(model.points):
        raise MooringError("MoorDyn file: duplicate point IDs")
    at: dict[int, list[dict]] = {pid: [] for pid in pts}
    for ln in model.lines:
        if ln["type"] not in types:
            raise MooringError(
                f"MoorDyn file: line {ln['id']} has LineType {ln['type']!r}, not among "
                f"{', '.join(types)}"
            )
        for end in ("a", "b"):
            if ln[end] not in pts:
                raise MooringError(
                    f"MoorDyn file: line {ln['id']} Attach{end.upper()}={ln[end]} is not a point"
                )
            at[ln[end]].append(ln)
    anchors = [p for p in model.points if p["kind"] == "fixed"]
    if not anchors:
        raise MooringError("MoorDyn file: no Fixed (anchor) point")
    zs = {float(p["r"][2]) for p in anchors}
    depth = float(opts["wtrdpth"]) if "wtrdpth" in opts else -min(zs)
    for p in anchors:
        if abs(-p["r"][2] - depth) > 1e-6 * depth:
            raise MooringError(
                f"MoorDyn file: anchor point {p['id']} at z={p['r'][2]} m is not on the seabed "
                f"(depth {depth} m); posmoor anchors lie on a flat seabed"
            )
    used: set[int] = set()
    comps, anc, fair = [], [], []
    for p in anchors:
        if len(at[p["id"]]) != 1:
            raise MooringError(
                f"MoorDyn file: anchor point {p['id']} holds {len(at[p['id']])} lines; "
                "posmoor needs exactly one line per anchor"
            )
        segs, loads = [], []
        cur, ln = p["id"], at[p["id"]][0]
        while True:
            used.add(ln["id"])
            nxt = ln["b"] if ln["a"] == cur else ln["a"]
            segs.append(Segment(types[ln["type"]], ln["length"]))
            q = pts[nxt]
            if q["kind"] == "vessel":
                break
            if q["kind"] == "fixed":
                raise MooringError(
                    f"MoorDyn file: line {ln['id']} runs from anchor to anchor (point {nxt}); "
                    "a posmoor line ends at a Vessel point"
                )
            others = [x for x in at[nxt] if x["id"] != ln["id"]]
            if len(others) != 1:
                raise MooringError(
                    f"MoorDyn file: segments do not connect: line {ln['id']} ends at free point "
                    f"{nxt}, which "
                    + (
                        "no other line continues"
                        if not others
                        else f"joins {len(others) + 1} lines (branched lines are not supported)"
                    )
                )
            if q["m"] or q["v"]:
                loads.append(PointLoad(len(segs), q["m"], q["v"], f"point {nxt}"))
            cur, ln = nxt, others[0]
        comps.append(LineComposition(tuple(segs), tuple(loads)))
        anc.append(p["r"] * FLIP)
        fair.append(pts[nxt]["r"] * FLIP)
    unused = [ln["id"] for ln in model.lines if ln["id"] not in used]
    if unused:
        raise MooringError(
            f"MoorDyn file: segments do not connect: line(s) {unused} are not on a path from an "
            "anchor to a fairlead"
        )
    return MooringSystem(np.array(anc), np.array(fair), tuple(comps), depth, name=name)


def load_moordyn(path: str | Path, fairlead_z: float | None = None) -> MooringSystem:
    """Read a MoorDyn input file as a posmoor ``MooringSystem``.

    Parameters
    ----------
    path : str or Path
        MoorDyn v1 or v2 input file.
    fairlead_z : float, optional
        Override every fairlead's depth below the waterline (body z, down). [m]
    """
    p = Path(path)
    model = parse_moordyn(p.read_text(), p.parent)
    sys_ = to_system(model, name=p.stem)
    if fairlead_z is not None:
        fb = sys_.fairleads_body.copy()
        fb[:, 2] = fairlead_z
        sys_ = MooringSystem(sys_.anchors, fb, sys_.lines, sys_.depth, name=sys_.name)
    return sys_


def _g(x: float) -> str:
    return repr(float(x))


def export_moordyn(
    system: MooringSystem,
    path: str | Path,
    *,
    nsegs: int = 40,
    options: dict[str, str] | None = None,
    title: str | None = None,
) -> Path:
    """Write a MoorDyn v2 input file of the spread (frames converted), that MoorDyn runs.

    Line types are named by their posmoor name so that ``load_moordyn`` restores kind, MBL and
    friction; a polyester load-strain curve goes to ``<stem>_<type>_EA.txt`` beside the file
    (MoorDyn's EA-table form). Numbers are written with ``repr`` precision, so export and
    import round trip exactly.

    Parameters
    ----------
    system : MooringSystem
    path : str or Path
        Output ``.dat`` file.
    nsegs : int
        MoorDyn segments per line segment.
    options : dict, optional
        Extra MoorDyn options (name -> value), e.g. ``{"dtM": "0.0005"}``.
    title : str, optional
        Description line.

    Raises
    ------
    MooringError
        If the line types have different custom seabed friction (MoorDyn has one, mu_kA).
    """
    path = Path(path)
    types: dict[str, LineType] = {}
    for comp in system.lines:
        for sg in comp.segments:
            lt = sg.line_type
            if lt.name in types and types[lt.name] != lt:
                raise MooringError(
                    f"two different line types share the name {lt.name!r}; rename one to export"
                )
            types[lt.name] = lt
    cbs = {lt.seabed_friction for lt in types.values()}
    opts: dict[str, str] = {
        "dtM": "0.0005", "kbot": "3.0e6", "cbot": "3.0e5", "dtIC": "1.0", "TmaxIC": "60.0",
        "CdScaleIC": "4.0", "threshIC": "0.001",
    }  # fmt: skip
    opts.update(options or {})
    opts["WtrDpth"] = _g(system.depth)
    if len(cbs) == 1:
        opts["mu_kA"] = _g(cbs.pop())
    else:
        for lt in types.values():
            default = _default_friction(lt)
            if default is not None and default != lt.seabed_friction:
                raise MooringError(
                    f"line type {lt.name!r}: seabed_friction={lt.seabed_friction} differs from its "
                    "default and from the other line types; MoorDyn has one seabed friction "
                    "(mu_kA) for all lines"
                )
    out = [
        "--------------------- MoorDyn Input File ------------------------------------",
        title or f"posmoor layout {system.name!r} (exported by posmoor; MoorDyn frame z up)",
        "----------------------- LINE TYPES ------------------------------------------",
        "Name  Diam  MassDen  EA  BA/-zeta  EI  Cd  Ca  CdAx  CaAx",
        "(-)  (m)  (kg/m)  (N)  (N-s/-)  (N-m^2)  (-)  (-)  (-)  (-)",
    ]
    for nm, lt in types.items():
        if lt.load_strain is not None:
            tab = path.with_name(f"{path.stem}_{nm}_EA.txt")
            rows = ["strain tension", "(-) (N)"] + [
                f"{_g(s)} {_g(t)}" for s, t in zip(*lt.load_strain, strict=True)
            ]
            tab.write_text("\n".join(rows) + "\n")
            ea = tab.name
        else:
            ea = _g(lt.ea)
        out.append(
            f"{nm} {_g(lt.d_volume)} {_g(lt.mass_per_length)} {ea} -1.0 0.0 "
            f"{_g(lt.cd_normal)} {_g(lt.ca_normal)} {_g(lt.cd_axial / math.pi)} "
            f"{_g(lt.ca_axial)}"
        )
    out += [
        "---------------------- POINTS --------------------------------",
        "ID  Attachment  X  Y  Z  Mass  Volume  CdA  CA",
        "(-)  (-)  (m)  (m)  (m)  (kg)  (m^3)  (m^2)  (-)",
    ]
    line_rows = []
    pid = 0
    lid = 0
    for i, comp in enumerate(system.lines):
        if not system.active[i]:
            continue
        a = system.anchors[i] * FLIP
        f = system.fairleads_body[i] * FLIP
        pid += 1
        out.append(f"{pid} Fixed {_g(a[0])} {_g(a[1])} {_g(a[2])} 0 0 0 0")
        prev = pid
        loads = {pl.joint: pl for pl in comp.point_loads}
        # Joints start at posmoor's quasi-static positions (MoorDyn finds its own equilibrium).
        d = system.fairleads_body[i] - system.anchors[i]
        span = math.hypot(d[0], d[1])
        joints = solve_composition(comp, span, -d[2]) if comp.n_segments > 1 else None
        for k, sg in enumerate(comp.segments):
            pid += 1
            if k == comp.n_segments - 1:
                out.append(f"{pid} Vessel {_g(f[0])} {_g(f[1])} {_g(f[2])} 0 0 0 0")
            else:
                e = d[:2] / span
                jx, jz = joints.joints_x[k + 1], joints.joints_z[k + 1]
                r_ned = system.anchors[i] + np.array([e[0] * jx, e[1] * jx, -jz])
                r = r_ned * FLIP
                pl = loads.get(k + 1)
                m, v = (pl.mass, pl.volume) if pl else (0.0, 0.0)
                out.append(f"{pid} Free {_g(r[0])} {_g(r[1])} {_g(r[2])} {_g(m)} {_g(v)} 0 0")
            lid += 1
            line_rows.append(f"{lid} {sg.line_type.name} {prev} {pid} {_g(sg.length)} {nsegs} -")
            prev = pid
    out += [
        "---------------------- LINES --------------------------------------",
        "ID  LineType  AttachA  AttachB  UnstrLen  NumSegs  Outputs",
        "(-)  (-)  (-)  (-)  (m)  (-)  (-)",
        *line_rows,
        "---------------------- OPTIONS ---------------------------------------",
        *(f"{v} {k}" for k, v in opts.items()),
        "------------------------ OUTPUTS --------------------------------------",
        *(f"FairTen{j + 1}" for j in range(lid)),
        "END",
        "------------------------- need this line --------------------------------------",
    ]
    path.write_text("\n".join(out) + "\n")
    return path


def _default_friction(lt: LineType) -> float | None:
    for rx, _ in _NAME_RE:
        if rx.match(lt.name):
            return {"studless_chain": 1.0, "studlink_chain": 1.0, "polyester": 0.5}.get(
                lt.kind, 0.5
            )
    return None


def is_moordyn_file(path: str | Path) -> bool:
    """A ``.dat``/``.txt`` file whose first lines carry MoorDyn's section headers."""
    p = Path(path)
    if p.suffix.lower() not in (".dat", ".txt", ".in") or not p.is_file():
        return False
    head = p.read_text(errors="replace")[:4000].upper()
    return "MOORDYN" in head or ("LINE TYPES" in head and "POINTS" in head)
