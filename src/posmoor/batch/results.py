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
        the ``screen_*`` variables of :func:`posmoor.batch.screen.screen_record` for every
        case the plan's screen computed (NaN elsewhere); ``decided_by`` (``time_domain``,
        ``screen`` or ''), and with a screen ``screen_decision`` (pass, fail, run),
        ``screen_ratio`` (largest screened extreme / limit, over the duration the plan judges)
        and ``screen_check`` (decided by the screen, run in time domain to check it).
        Grouped axes (sea states, modes) get a label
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
    decided_by = np.full(shape, "", dtype=object)
    decision = np.full(shape, "", dtype=object)
    ratio = np.full(shape, np.nan)
    check = np.zeros(shape, dtype=bool)
    records: dict[tuple, xr.Dataset] = {}
    screens: dict[tuple, xr.Dataset] = {}
    use_screen = man.get("screen") is not None  # only a plan with a screen counts them
    # the plan's screen decisions; a store written before they were kept in the manifest
    # (None) held a screen file only for the cases its screen cleared
    decisions: dict | None = man.get("screen_decisions") if use_screen else {}
    for c in man["cases"]:
        idx = tuple(c["index"])
        h = c["hash"]
        hashes[idx] = h
        d = (decisions or {}).get(h)
        if d is not None:
            decision[idx] = d["decision"]
            ratio[idx] = float(d["ratio"]) if d.get("ratio") is not None else np.nan
            check[idx] = bool(d.get("check", False))
        if use_screen and st.screened(h):
            screens[idx] = st.read_screen(h)
        cleared = d is not None and d["decision"] in ("pass", "fail") and not check[idx]
        if st.done(h):
            status[idx] = 1
            decided_by[idx] = "time_domain"
            records[idx] = st.read_case(h)
        elif use_screen and st.screened(h) and (cleared or decisions is None):
            status[idx] = 3
            decided_by[idx] = "screen"
        elif st.error(h) is not None:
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
        "decided_by": (
            dims,
            decided_by.astype(str),
            {"long_name": "what judged the case: time_domain, screen (not run), '' not yet"},
        ),
    }
    if use_screen:
        data["screen_decision"] = (
            dims,
            decision.astype(str),
            {"long_name": "the plan's screen: pass, fail (clear of the margin) or run"},
        )
        data["screen_ratio"] = (
            dims,
            ratio,
            {"units": "1", "long_name": "largest screened extreme / limit over the criteria"},
        )
        data["screen_check"] = (
            dims,
            check,
            {"long_name": "screen-decided, run in time domain all the same to check it"},
        )
    for recs in (records, screens):
        # the union of the records' variables: a variable only some cases have (the
        # supervisor's modes) is NaN in the others
        protos: dict[str, xr.DataArray] = {}
        for rec in recs.values():
            for v in rec.data_vars:
                protos.setdefault(str(v), rec[v])
            for c in rec.coords:
                coords.setdefault(str(c), (c, rec[c].values))
        for v, proto in protos.items():
            vdims = proto.dims
            arr = np.full(shape + proto.shape, np.nan)
            for idx, rec in recs.items():
                if v in rec and rec[v].shape == proto.shape:
                    arr[idx] = rec[v].values
            data[v] = (dims + vdims, arr, dict(proto.attrs))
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


def hotel_fuel_per_day(plan: Any, axis: str = "mode") -> dict[str, float]:
    """Fuel rate of the hotel load alone (no thrust) in each value of a plan's mode axis.

    The batch records' fuel (:func:`posmoor.batch.extract.case_record`) counts the power
    plant's hotel load wherever the case has thrusters in its loop, and no fuel at all where
    it has none; this gives the part of it that is the hotel load:
    :func:`posmoor.thrusters.power.fuel_rate` of the case's ``thrusters.power_plant`` with
    the hotel load only, as :func:`posmoor.thrusters.blocks.fuel_summary` computes it at
    zero thrust. For :func:`posmoor.analysis.operability.evaluate`.

    Parameters
    ----------
    plan : str, Path, dict, Plan or ExpandedPlan
        The plan (as :func:`posmoor.batch.run` takes it).
    axis : str
        The plan's axis of the control modes.

    Returns
    -------
    dict
        Mode label (the coordinate of :func:`open_store`) -> [t/day], 0 for a mode with no
        thrusters in the loop.
    """
    from posmoor.batch.plan import ExpandedPlan, expand, load_plan
    from posmoor.thrusters.power import fuel_rate

    ex = plan if isinstance(plan, ExpandedPlan) else expand(*load_plan(plan))
    if axis not in ex.axes:
        raise BatchError([f"axis '{axis}' is not an axis of plan '{ex.plan.name}'"])
    k = list(ex.axes).index(axis)
    labels = [str(x) for x in _axis_coords(axis, ex.axes[axis])[axis][1]]
    out: dict[str, float] = {}
    for c in ex.cases:
        lab = labels[c.index[k]]
        if lab in out:
            continue
        th = getattr(c.scenario, "thrusters", None)
        if th is None or not th.enabled:
            out[lab] = 0.0
            continue
        pp = th.power_plant
        fr = fuel_rate(pp.hotel_load * pp.efficiency, pp.generators, pp.rating, pp.efficiency)
        out[lab] = float(np.asarray(fr.tonnes_per_day))
    return out
