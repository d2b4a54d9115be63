"""Reduced run results as JSON: nested dicts and lists of numbers, strings and NumPy arrays.

Used as the studies' run caches (``posmoor.studies.reliability.run_study``). JSON, not pickle:
a cache file given on the command line is data, and loading it must never run code. Arrays are
written as ``{"__ndarray__": [...], "dtype": ..., "shape": [...]}``; NaN and infinities as
JSON's ``NaN``/``Infinity`` (Python's json reads them back).
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import numpy as np

_TAG = "__ndarray__"
_DTYPES = {"float64", "float32", "int64", "int32", "bool"}


def _encode(obj: Any) -> Any:
    if isinstance(obj, np.ndarray):
        if obj.dtype.name not in _DTYPES:
            raise TypeError(f"array of dtype {obj.dtype}: only {sorted(_DTYPES)} are stored")
        return {_TAG: obj.ravel().tolist(), "dtype": obj.dtype.name, "shape": list(obj.shape)}
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, dict):
        return {str(k): _encode(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_encode(v) for v in obj]
    if obj is None or isinstance(obj, bool | int | float | str):
        return obj
    raise TypeError(f"{type(obj).__name__} cannot be stored in a JSON record")


def _decode(obj: Any) -> Any:
    if isinstance(obj, dict):
        if _TAG in obj:
            dtype = obj.get("dtype")
            if dtype not in _DTYPES:
                raise ValueError(f"record array dtype {dtype!r}: allowed {sorted(_DTYPES)}")
            return np.asarray(obj[_TAG], dtype=dtype).reshape(obj["shape"])
        return {k: _decode(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_decode(v) for v in obj]
    return obj


def dump_records(data: Any, path: str | os.PathLike[str]) -> None:
    """Write ``data`` (dicts, lists, numbers, strings, arrays) to ``path`` as JSON, atomically
    (a temporary file renamed over the target, so an interrupted write leaves the old file)."""
    path = Path(path)
    tmp = path.with_name(path.name + ".part")
    tmp.write_text(json.dumps(_encode(data)), encoding="utf-8")
    os.replace(tmp, path)


def load_records(path: str | os.PathLike[str]) -> Any:
    """Read what :func:`dump_records` wrote (arrays come back as NumPy arrays)."""
    return _decode(json.loads(Path(path).read_text(encoding="utf-8")))
