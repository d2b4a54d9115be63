"""Checkpoints of a run and their resume (issue 12: no lost work).

A run writes into ``OUTDIR/checkpoint/``:

- ``rows-NNNNN.npz``: the recorder rows completed since the previous checkpoint, one file
  per checkpoint: a checkpoint appends, it never rewrites what is written. (NumPy ``.npz``
  rather than NetCDF: a NetCDF part cost 0.25-0.5 s to create through h5py, as long as
  the simulation of 1 000 s; ``benchmarks/bench_checkpoint.py``. The results a user reads
  are the ``results.nc`` written at the end or at an interrupt.)
- ``state.npz`` + ``state.json``: the engine's whole state at the checkpoint's step: the
  plant state and its line arrays (active lines, catenary warm starts), any further plant
  arrays the plant names in a ``STATE`` attribute (none yet), the bus, every
  block's declared ``STATE`` (random generators, filters, lumped-mass line nodes and their
  seabed stick state, pending failures), the event list and the scheduler's position;
- ``manifest.json``, written last: what the checkpoint holds (step, rows, parts) and the
  scenario hash and posmoor version it belongs to.

Every file is written under a temporary name in the same folder and moved into place with
:func:`os.replace`, so a run killed at any instant (even SIGKILL) leaves the previous
complete checkpoint. No pickle: a results folder is user input, and unpickling it would run
code (the state is arrays in an ``.npz`` read with ``allow_pickle=False`` and JSON).

Block state is declared, not guessed: a block (and every object inside it that carries
state) lists its mutable attributes in a class attribute ``STATE``; objects that rebuild
derived data from that state name the method in ``STATE_REBUILD``. A run with a block that
declares no ``STATE`` still writes its rows at every checkpoint, but cannot be resumed (the
resume says which block).
"""

from __future__ import annotations

import hashlib
import importlib
import json
import os
import shutil
from collections import deque
from pathlib import Path
from typing import Any

import numpy as np
from numba import njit

from posmoor.errors import InputError

CHECKPOINT_DIR = "checkpoint"
#: Version of the checkpoint layout (a resume refuses another one).
FORMAT = 1


class CheckpointError(InputError):
    """A checkpoint that cannot be written in full or cannot be resumed."""


@njit(cache=True)
def plant_radiation_states(data):  # pragma: no cover - compiled
    """The fluid-memory states ``xr`` of a packed plant (the kernel's own array, not a copy:
    the structref proxy has no Python attribute for it)."""
    return data.xr


def scenario_hash(scenario) -> str:
    """SHA-256 of the scenario's canonical JSON: a resume refuses any other scenario."""
    text = json.dumps(scenario.model_dump(mode="json"), sort_keys=True)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


def _atomic_write_bytes(path: Path, data: bytes) -> None:
    tmp = path.with_name(path.name + ".part")
    with open(tmp, "wb") as fh:
        fh.write(data)
        fh.flush()
        os.fsync(fh.fileno())
    os.replace(tmp, path)


def _atomic_json(path: Path, obj: Any) -> None:
    _atomic_write_bytes(path, json.dumps(obj, indent=1).encode("utf-8"))


# --------------------------------------------------------------------------------------------
# state codec: declared attributes to JSON + arrays, and back in place
# --------------------------------------------------------------------------------------------


class _Arrays:
    def __init__(self, arrays: dict | None = None):
        self.arrays: dict[str, np.ndarray] = {} if arrays is None else arrays

    def put(self, a: np.ndarray) -> str:
        key = f"a{len(self.arrays)}"
        self.arrays[key] = np.array(a, copy=True)
        return key


def _encode(v: Any, path: str, store: _Arrays) -> Any:
    from pydantic import BaseModel

    if v is None or isinstance(v, bool | int | float | str):
        return v
    if isinstance(v, np.generic):
        return {"__scalar__": v.dtype.str, "v": v.item()}
    if isinstance(v, np.ndarray):
        if v.dtype == object:
            raise CheckpointError(f"{path}: an object array cannot be checkpointed")
        return {"__array__": store.put(v)}
    if isinstance(v, np.random.Generator):
        st = v.bit_generator.state
        return {"__rng__": st}
    if isinstance(v, deque):
        return {
            "__deque__": [_encode(e, f"{path}[{i}]", store) for i, e in enumerate(v)],
            "maxlen": v.maxlen,
        }
    if isinstance(v, tuple):
        return {"__tuple__": [_encode(e, f"{path}[{i}]", store) for i, e in enumerate(v)]}
    if isinstance(v, list):
        return {"__list__": [_encode(e, f"{path}[{i}]", store) for i, e in enumerate(v)]}
    if isinstance(v, dict):
        return {
            "__dict__": [
                [_encode(k, path, store), _encode(e, f"{path}[{k!r}]", store)] for k, e in v.items()
            ]
        }
    if isinstance(v, BaseModel):  # configuration items (pending failures): by value
        cls = type(v)
        return {
            "__model__": f"{cls.__module__}:{cls.__qualname__}",
            "data": v.model_dump(mode="json"),
        }
    names = getattr(type(v), "STATE", None)
    if names is None:
        raise CheckpointError(
            f"{path}: a {type(v).__name__} declares no STATE; allowed: objects listing "
            "their mutable attributes in a class attribute STATE"
        )
    return {"__obj__": {n: _encode(getattr(v, n), f"{path}.{n}", store) for n in names}}


def _model_class(ref: str):
    from pydantic import BaseModel

    module, _, qual = ref.partition(":")
    if not module.startswith("posmoor."):  # only posmoor's own configuration classes
        raise CheckpointError(f"checkpoint names the class {ref!r}; allowed: posmoor classes")
    obj: Any = importlib.import_module(module)
    for part in qual.split("."):
        obj = getattr(obj, part)
    if not (isinstance(obj, type) and issubclass(obj, BaseModel)):
        raise CheckpointError(f"checkpoint names {ref!r}, not a configuration class")
    return obj


_RNGS = {"PCG64": np.random.PCG64, "PCG64DXSM": np.random.PCG64DXSM, "Philox": np.random.Philox}


def _decode(spec: Any, current: Any, path: str, arrays: dict) -> Any:
    """The value to assign for ``spec``; arrays and objects are filled in place if possible."""
    if not isinstance(spec, dict):
        return spec
    if "__scalar__" in spec:
        return np.dtype(spec["__scalar__"]).type(spec["v"])
    if "__array__" in spec:
        saved = arrays[spec["__array__"]]
        if (
            isinstance(current, np.ndarray)
            and current.shape == saved.shape
            and current.dtype == saved.dtype
            and current.flags.writeable
        ):
            current[...] = saved  # in place: views and packed (structref) copies follow
            return current
        return saved.copy()
    if "__rng__" in spec:
        st = spec["__rng__"]
        if isinstance(current, np.random.Generator):
            gen = current
        else:
            name = st.get("bit_generator")
            if name not in _RNGS:
                raise CheckpointError(f"{path}: bit generator {name!r} is not known")
            gen = np.random.Generator(_RNGS[name]())
        gen.bit_generator.state = st
        return gen
    if "__deque__" in spec:
        return deque(
            (_decode(e, None, path, arrays) for e in spec["__deque__"]), maxlen=spec["maxlen"]
        )
    if "__tuple__" in spec or "__list__" in spec:
        items = spec.get("__tuple__", spec.get("__list__"))
        # elements restored into the present ones where the shapes agree (lists of objects
        # with STATE, e.g. moving windows, are filled in place)
        same = isinstance(current, list | tuple) and len(current) == len(items)
        out = [
            _decode(e, current[i] if same else None, f"{path}[{i}]", arrays)
            for i, e in enumerate(items)
        ]
        return tuple(out) if "__tuple__" in spec else out
    if "__dict__" in spec:
        return {
            _decode(k, None, path, arrays): _decode(e, None, path, arrays)
            for k, e in spec["__dict__"]
        }
    if "__model__" in spec:
        return _model_class(spec["__model__"]).model_validate(spec["data"])
    if "__obj__" in spec:
        if current is None or getattr(type(current), "STATE", None) is None:
            raise CheckpointError(
                f"{path}: the checkpoint holds an object the rebuilt run does not have"
            )
        restore_state(current, spec, arrays, path)
        return current
    raise CheckpointError(f"{path}: unreadable state entry")


def snapshot_state(obj: Any, path: str, store: _Arrays) -> dict:
    """The declared ``STATE`` of ``obj`` as JSON with its arrays put in ``store``."""
    return _encode(obj, path, store)


def restore_state(obj: Any, spec: dict, arrays: dict, path: str = "") -> None:
    """Put a :func:`snapshot_state` back into a freshly reset ``obj`` (arrays in place)."""
    for name, sub in spec["__obj__"].items():
        setattr(obj, name, _decode(sub, getattr(obj, name, None), f"{path}.{name}", arrays))
    rebuild = getattr(type(obj), "STATE_REBUILD", None)
    if rebuild:
        getattr(obj, rebuild)()


def stateless_blocks(blocks) -> list[str]:
    """Names of the blocks that declare no ``STATE`` (their run cannot be resumed)."""
    return [b.name for b in blocks if getattr(type(b), "STATE", None) is None]


# --------------------------------------------------------------------------------------------
# the folder
# --------------------------------------------------------------------------------------------


def checkpoint_dir(outdir: str | os.PathLike) -> Path:
    return Path(outdir) / CHECKPOINT_DIR


class CheckpointWriter:
    """Writes the checkpoints of one run into ``OUTDIR/checkpoint`` (appending row parts).

    Parameters
    ----------
    outdir : path
        The run's output folder.
    scenario : Scenario
    version : str
        posmoor version of the run.
    manifest : dict, optional
        The manifest of the checkpoint a resumed run continues from (its parts are kept).
    """

    def __init__(self, outdir, scenario, version: str, manifest: dict | None = None):
        self.dir = checkpoint_dir(outdir)
        self.dir.mkdir(parents=True, exist_ok=True)
        self.scenario = scenario
        self.version = version
        self.hash = scenario_hash(scenario)
        self.manifest = manifest or {
            "format": FORMAT,
            "posmoor_version": version,
            "scenario_hash": self.hash,
            "scenario": scenario.model_dump(mode="json"),
            "parts": [],
            "rows": 0,
            "step": 0,
        }
        self.written = len(self.manifest["parts"])

    def write(self, sim, k: int, engine: dict, rows: int) -> None:
        """Append the rows ``manifest.rows .. rows - 1`` and replace the state (step ``k``)."""
        rec = sim.recorder
        r0 = int(self.manifest["rows"])
        parts = list(self.manifest["parts"])
        if rows > r0:
            name = f"rows-{len(parts) + 1:05d}.npz"
            self._save_npz(
                name,
                {
                    "row0": np.array(r0),
                    "x": rec.x[r0:rows],
                    "loads": rec.loads[r0:rows],
                    "zeta": rec.zeta[r0:rows],
                    "kernel_tensions": rec.kernel_tensions[r0:rows],
                    "bus_table": rec._table[r0:rows],
                },
            )
            parts.append(name)
        store = _Arrays()
        state = {"engine": _encode(engine, "engine", store)}
        resumable = stateless_blocks(sim.blocks)
        if not resumable:
            state["blocks"] = [snapshot_state(b, f"block {b.name}", store) for b in sim.blocks]
        # the .npz first, then the JSON naming it, then the manifest: each one atomic
        n = len(parts)
        npz = f"state-{n:05d}.npz"
        self._save_npz(npz, store.arrays)
        js = f"state-{n:05d}.json"
        _atomic_json(self.dir / js, state)
        old = self.manifest.get("state")
        self.manifest.update(
            {
                "parts": parts,
                "rows": int(rows),
                "step": int(k),
                "time_s": float(k * self.scenario.dt),
                "state": [npz, js],
                "not_resumable": resumable,
            }
        )
        _atomic_json(self.dir / "manifest.json", self.manifest)
        if old and old != [npz, js]:
            for f in old:
                (self.dir / f).unlink(missing_ok=True)

    def _save_npz(self, name: str, arrays: dict) -> None:
        tmp = self.dir / (name + ".part")
        with open(tmp, "wb") as fh:
            np.savez(fh, **arrays)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, self.dir / name)

    def remove(self) -> None:
        """Delete the checkpoint folder (the final results are written)."""
        shutil.rmtree(self.dir, ignore_errors=True)


def read_manifest(outdir) -> dict:
    """The manifest of the checkpoint in ``outdir`` (clear error when there is none)."""
    path = checkpoint_dir(outdir) / "manifest.json"
    if not path.is_file():
        raise CheckpointError(
            f"{outdir}: no checkpoint to resume ({CHECKPOINT_DIR}/manifest.json not found); "
            "allowed: the output folder of an interrupted or killed posmoor run"
        )
    try:
        man = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        raise CheckpointError(f"{path}: unreadable checkpoint manifest ({e})") from None
    if not isinstance(man, dict) or man.get("format") != FORMAT:
        raise CheckpointError(
            f"{path}: checkpoint format {man.get('format') if isinstance(man, dict) else '?'}; "
            f"allowed: format {FORMAT}"
        )
    return man


def check_resumable(man: dict, scenario, version: str, where) -> None:
    """Refuse a resume whose scenario or posmoor version differs from the checkpoint's."""
    if man.get("posmoor_version") != version:
        raise CheckpointError(
            f"{where}: the checkpoint was written by posmoor {man.get('posmoor_version')}, "
            f"this is posmoor {version}; allowed: resume with the same version"
        )
    if man.get("scenario_hash") != scenario_hash(scenario):
        saved = man.get("scenario", {})
        now = scenario.model_dump(mode="json")
        diff = sorted(k for k in set(saved) | set(now) if saved.get(k) != now.get(k))
        raise CheckpointError(
            f"{where}: the scenario differs from the checkpoint's (in {', '.join(diff[:6])}); "
            "allowed: resume with the same scenario, seed and --set values (or none: the "
            "checkpoint's own)"
        )
    if man.get("not_resumable"):
        raise CheckpointError(
            f"{where}: block(s) {', '.join(man['not_resumable'])} declare no STATE, so the "
            "run cannot be resumed; allowed: rerun it"
        )


def load_checkpoint(outdir, sim) -> dict:
    """Fill ``sim``'s recorder rows from the parts; return the engine state and block specs."""
    d = checkpoint_dir(outdir)
    man = read_manifest(outdir)
    rec = sim.recorder
    r = 0
    for name in man["parts"]:
        with np.load(d / name, allow_pickle=False) as z:
            part = {k: z[k] for k in z.files}
        r0, r1 = int(part["row0"]), int(part["row0"]) + part["x"].shape[0]
        if r0 != r:
            raise CheckpointError(f"{d / name}: rows from {r0}, expected {r}")
        rec.x[r0:r1] = part["x"]
        rec.loads[r0:r1] = part["loads"]
        rec.zeta[r0:r1] = part["zeta"]
        rec.kernel_tensions[r0:r1] = part["kernel_tensions"]
        rec._table[r0:r1] = part["bus_table"]
        r = r1
    if r != man["rows"]:
        raise CheckpointError(f"{d}: the parts hold {r} rows, the manifest {man['rows']}")
    npz, js = man["state"]
    with np.load(d / npz, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    state = json.loads((d / js).read_text(encoding="utf-8"))
    return {"manifest": man, "arrays": arrays, "state": state}


def decode_engine(spec: Any, arrays: dict) -> dict:
    """The engine part of a checkpoint's state as Python values."""
    return _decode(spec, None, "engine", arrays)
