"""A store's cases as one xarray dataset with the plan's axes as dimensions."""

from __future__ import annotations

import os
from typing import Any

import numpy as np
import xarray as xr

from posmoor.batch.plan import BatchError
from posmoor.batch.store import Store


def _axis_coords(name: str, values: list[Any]) -> dict:
    """Coordinates of one axis: the values themselves when they are plain and distinct."""
    plain = all(isinstance(v, (int, float, str, bool)) for v in values)
    if plain and len(set(values)) == len(values):
        return {name: (name, list(values))}
    from posmoor.batch.plan import _label

    labels = [_label(x) for x in values]
    if len(set(labels)) != len(labels):
        labels = [f"{i}: {x}" for i, x in enumerate(labels)]
    coords: dict = {name: (name, labels)}
    keys = {k for v in values if isinstance(v, dict) for k in v if k != "label"}
    for k in sorted(keys):
        col = [v.get(k) if isinstance(v, dict) else None for v in values]
        if all(isinstance(c, (int, float)) and not isinstance(c, bool) for c in col):
            coords[f"{name}:{k}"] = (name, np.asarray(col, dtype=float))
    return coords


def open_store(store: str | os.PathLike, plan: str | None = None) -> xr.Dataset:
    """Open a plan's results as one dataset with a dimension per plan axis.

    Parameters
    ----------
    store : path
        A store written by :func:`posmoor.batch.run`.
    plan : str, optional
        The plan's name; needed when the store holds several plans.

    Returns
    -------
    xarray.Dataset
        Every record variable of :func:`posmoor.batch.extract.case_record` with the plan's
        axes in front (NaN where a case is unfinished, failed or screened), ``status`` (0
        unfinished, 1 done, 2 failed, 3 screened: cleared by the plan's frequency-domain
        screen, not run in time domain) and ``case_hash``; the screened cases' estimates as
        the ``screen_*`` variables of :func:`posmoor.batch.screen.screen_record` (NaN
        elsewhere). Grouped axes (sea states, modes) get a label
        coordinate and one numeric coordinate per key, e.g. ``sea_state:waves.hs``.
    """
    st = Store(store, create=False)
    names = st.plan_names()
    if plan is None:
        if len(names) != 1:
            raise BatchError(
                [f"{st.path}: holds plans {', '.join(names) or 'none'}; name one (plan=...)"]
            )
        plan = names[0]
    man = st.manifest(plan)
    axes: dict[str, list] = man["axes"]
    shape = tuple(len(v) for v in axes.values())
    dims = tuple(axes)
    status = np.zeros(shape, dtype=np.int8)
    hashes = np.full(shape, "", dtype=object)
    records: dict[tuple, xr.Dataset] = {}
    screens: dict[tuple, xr.Dataset] = {}
    use_screen = man.get("screen") is not None  # only a plan with a screen counts them
    for c in man["cases"]:
        idx = tuple(c["index"])
        hashes[idx] = c["hash"]
        if st.done(c["hash"]):
            status[idx] = 1
            records[idx] = st.read_case(c["hash"])
        elif use_screen and st.screened(c["hash"]):
            status[idx] = 3
            screens[idx] = st.read_screen(c["hash"])
        elif st.error(c["hash"]) is not None:
            status[idx] = 2
    coords: dict = {}
    for n, vals in axes.items():
        coords.update(_axis_coords(n, vals))
    data: dict = {
        "status": (
            dims,
            status,
            {"long_name": "case status: 0 unfinished, 1 done, 2 failed, 3 screened"},
        ),
        "case_hash": (dims, hashes.astype(str), {"long_name": "content hash of the case"}),
    }
    for recs in (records, screens):
        if not recs:
            continue
        proto = next(iter(recs.values()))
        for v in proto.data_vars:
            vdims = proto[v].dims
            arr = np.full(shape + proto[v].shape, np.nan)
            for idx, rec in recs.items():
                if v in rec and rec[v].shape == proto[v].shape:
                    arr[idx] = rec[v].values
            data[v] = (dims + vdims, arr, dict(proto[v].attrs))
        for c in proto.coords:
            coords.setdefault(c, (c, proto[c].values))
    ds = xr.Dataset(data, coords=coords)
    ds.attrs.update(
        {
            "plan": plan,
            "plan_version": man.get("version"),
            "plan_hash": man.get("plan_hash"),
            "n_cases": len(man["cases"]),
            "n_done": int((status == 1).sum()),
            "n_failed": int((status == 2).sum()),
            "n_screened": int((status == 3).sum()),
        }
    )
    return ds
