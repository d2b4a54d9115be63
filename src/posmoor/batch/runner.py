"""Running a plan's cases on ``dask.distributed`` (or in this process), into a store.

Dask is the scheduler (a ``LocalCluster`` on this machine's cores, or any running cluster by
its address); this module only decides which cases still need running, hands them out, and
writes each result into the store as it arrives.
"""

from __future__ import annotations

import os
import time
import traceback
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from posmoor.batch.extract import case_record
from posmoor.batch.plan import BatchError, ExpandedPlan, expand, load_plan
from posmoor.batch.store import Store


def run_case(
    scenario: Any,
    timeseries: bool = False,
    transient: float = 0.0,
    layout_warnings: bool = True,
) -> dict[str, Any]:
    """Simulate one case (on a worker) and return its record, or its error as text.

    ``scenario`` is the case's validated scenario (pickled to the worker as it is: the plan
    was validated once, up front, by :func:`posmoor.batch.plan.expand`) or its JSON text
    (validated here). Never raises for a failing case: the error (type, message, last frames)
    comes back as data so that one bad case does not stop the batch. ``layout_warnings=False``
    silences the mooring layout's diagnostics (:class:`posmoor.mooring.system.MooringWarning`)
    in the case: :func:`run` issues them once per layout before the cases start.
    """
    import json

    t0 = time.perf_counter()
    try:
        from posmoor.mooring.system import MooringWarning
        from posmoor.simulation.engine import simulate

        if isinstance(scenario, str):
            from posmoor.scenario.loader import scenario_from_dict

            scenario = scenario_from_dict(json.loads(scenario), "case")
        with warnings.catch_warnings():
            if not layout_warnings:
                warnings.simplefilter("ignore", MooringWarning)
            res = simulate(scenario)
        rec = case_record(res, transient)
        out: dict[str, Any] = {"record": rec, "wall": time.perf_counter() - t0}
        if timeseries:
            out["timeseries"] = res.dataset
        rec.attrs["wall_time_s"] = out["wall"]
        rec.attrs["real_time_factor"] = float(res.dataset.attrs.get("real_time_factor", 0.0))
        return out
    except Exception as e:  # noqa: BLE001 - any failure of a case is recorded, not raised
        tb = traceback.format_exception(e, limit=-3)
        wall = time.perf_counter() - t0
        return {"error": f"{type(e).__name__}: {e}\n{''.join(tb)}", "wall": wall}


@dataclass
class BatchReport:
    """What a run did: counts, hashes computed this time, wall time."""

    plan: str
    store: Path
    total: int
    skipped: int = 0
    computed: list[str] = field(default_factory=list)
    failed: dict[str, str] = field(default_factory=dict)
    wall_s: float = 0.0
    case_wall_s: float = 0.0
    #: wall time of each case computed this time, inside its worker (the spread) [s]
    case_walls: list[float] = field(default_factory=list)
    workers: int = 1
    #: cases decided by the frequency-domain screen (hash -> pass / fail), not run
    screened: dict[str, str] = field(default_factory=dict)
    #: screen-decided cases run in time domain all the same, to check the screen
    checked: set[str] = field(default_factory=set)

    @property
    def done(self) -> int:
        return self.skipped + len(self.computed)


class _Progress:
    """Rich progress bar: done, running, failed and the time left."""

    def __init__(self, enabled: bool, total: int, workers: int, title: str):
        self.enabled = enabled
        self.workers = workers
        self.done = self.failed = self.submitted = 0
        if not enabled:
            return
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.p = Progress(
            TextColumn("[bold]{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TextColumn("{task.fields[state]}"),
            TimeElapsedColumn(),
            TextColumn("left"),
            TimeRemainingColumn(),
            transient=False,
        )
        self.task = self.p.add_task(title, total=total, state="")
        self.p.start()

    def update(self) -> None:
        if not self.enabled:
            return
        running = min(self.workers, self.submitted - self.done - self.failed)
        self.p.update(
            self.task,
            completed=self.done + self.failed,
            state=f"done {self.done}  running {running}  failed {self.failed}",
        )

    def stop(self) -> None:
        if self.enabled:
            self.update()
            self.p.stop()


def _client(scheduler: str | None, workers: int | None, connect_timeout: float):
    """A dask client: connected to ``scheduler``, or to a new LocalCluster of processes."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover - dask is a dependency
        raise BatchError(
            ["dask.distributed is not installed: pip install 'dask[distributed]'"]
        ) from None
    if scheduler:
        if "://" not in scheduler and ":" not in scheduler:
            raise BatchError(
                [f"--scheduler {scheduler!r}: expected an address such as tcp://host:8786"]
            )
        try:
            return Client(scheduler, timeout=f"{connect_timeout}s"), None
        except (OSError, TimeoutError, ValueError) as e:
            raise BatchError(
                [
                    f"--scheduler {scheduler}: no dask scheduler answered within "
                    f"{connect_timeout:g} s ({type(e).__name__}); start one with "
                    "'dask scheduler' or leave --scheduler out to use this machine's cores"
                ]
            ) from None
    n = int(workers or os.cpu_count() or 1)
    cluster = LocalCluster(
        n_workers=n,
        threads_per_worker=1,
        processes=True,
        dashboard_address=":0",  # a free port: never clashes with a running cluster
        silence_logs=40,
    )
    return Client(cluster), cluster


def run(
    plan: Any,
    store: str | os.PathLike,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    serial: bool = False,
    progress: bool = True,
    replace_plan: bool = False,
    connect_timeout: float = 10.0,
) -> BatchReport:
    """Run every unfinished case of a plan and store each result as it arrives.

    Parameters
    ----------
    plan : str, Path, dict, Plan or ExpandedPlan
        A built-in plan name, a plan YAML, a mapping or a plan object; validated (every case's
        scenario built) before anything runs.
    store : path
        The results store folder (:class:`posmoor.batch.store.Store`); created if absent.
    scheduler : str, optional
        Address of a running dask scheduler (``tcp://host:8786``). Default: a LocalCluster of
        ``workers`` processes on this machine.
    workers : int, optional
        Worker processes of the LocalCluster (default: the machine's cores).
    serial : bool
        Run in this process, no cluster (tests, debugging).
    replace_plan : bool
        Replace the store's manifest of a plan of the same name but other content.
    connect_timeout : float
        Seconds to wait for ``scheduler`` to answer. [s]

    Returns
    -------
    BatchReport
    """
    t0 = time.perf_counter()
    ex = plan if isinstance(plan, ExpandedPlan) else expand(*_loaded(plan))
    st = Store(store)
    st.register(ex, replace=replace_plan)
    rep = BatchReport(ex.plan.name, st.path, total=len(ex.cases))
    todo: dict[str, Any] = {}
    clear: set[str] = set()
    if ex.plan.screen is not None:  # frequency-domain screen: time domain only near a limit
        from posmoor.batch.screen import check_subset, screen_plan, screen_record, write_table

        results: dict = {}
        rows = screen_plan(ex, results=results, closed_loop=False)
        rep.checked = check_subset(ex, rows, ex.plan.screen.check)
        for r in rows:
            r["check"] = r["hash"] in rep.checked
        write_table(rows, st.path / "screen" / f"{ex.plan.name}.csv")
        rep.screened = {
            r["hash"]: r["decision"]
            for r in rows
            if r["decision"] != "run" and r["hash"] not in rep.checked
        }
        clear = set(rep.screened)
        for h, res in results.items():  # every screened case keeps its estimates
            if not st.screened(h):
                st.write_screen(h, screen_record(res))
        st.write_decisions(
            ex.plan.name,
            {
                r["hash"]: {"decision": r["decision"], "ratio": r["ratio"], "check": r["check"]}
                for r in rows
                if "offset_max_m" in r
            },
        )
    n_clear = 0
    for c in ex.cases:
        if c.hash in clear and not st.done(c.hash):
            n_clear += 1
            continue
        if st.done(c.hash):
            rep.skipped += 1
        elif c.hash not in todo:  # a case listed twice in a plan runs once
            todo[c.hash] = c
    dup = len(ex.cases) - rep.skipped - len(todo) - n_clear
    ts = bool(ex.plan.store_timeseries)
    tr = float(ex.plan.transient)

    _layout_diagnostics([c.scenario for c in todo.values()])

    def _finish(h: str, out: dict) -> None:
        rep.case_wall_s += float(out.get("wall", 0.0))
        rep.case_walls.append(float(out.get("wall", 0.0)))
        if "error" in out:
            st.write_error(h, todo[h].label, out["error"])
            rep.failed[h] = out["error"].splitlines()[0]
        else:
            st.write_case(h, out["record"], out.get("timeseries"))
            rep.computed.append(h)

    if serial or not todo:
        bar = _Progress(progress and bool(todo), len(todo), 1, ex.plan.name)
        try:
            for h, c in todo.items():
                bar.submitted += 1
                bar.update()
                out = run_case(c.scenario, ts, tr, False)
                _finish(h, out)
                bar.done, bar.failed = len(rep.computed), len(rep.failed)
                bar.update()
        finally:
            bar.stop()
    else:
        from distributed import as_completed

        client, cluster = _client(scheduler, workers, connect_timeout)
        try:
            nw = max(1, len(client.scheduler_info().get("workers", {})))
            rep.workers = nw
            bar = _Progress(progress, len(todo), nw, ex.plan.name)
            futs = {}
            for h, c in todo.items():
                f = client.submit(run_case, c.scenario, ts, tr, False, key=f"case-{h}", pure=False)
                futs[f] = h
            bar.submitted = len(futs)
            bar.update()
            try:
                for fut in as_completed(futs):
                    h = futs[fut]
                    try:
                        out = fut.result()
                    except Exception as e:  # noqa: BLE001 - a lost worker fails the case only
                        out = {"error": f"{type(e).__name__}: {e}"}
                    _finish(h, out)
                    fut.release()
                    bar.done, bar.failed = len(rep.computed), len(rep.failed)
                    bar.update()
            finally:
                bar.stop()
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    rep.skipped += dup
    rep.wall_s = time.perf_counter() - t0
    return rep


def _layout_diagnostics(scenarios: list[Any]) -> None:
    """Issue each distinct mooring layout's diagnostics once, here, before the cases run.

    A case would issue them again in every case (every case builds its plant, and the
    libraries' own ``warnings.catch_warnings`` blocks reset Python's once-per-location
    registry), so the cases run with them silenced (:func:`run_case`). A layout that fails to
    load is left to its cases, which record the error.
    """
    from posmoor.mooring.layouts import load_layout

    seen: set[tuple] = set()
    for sc in scenarios:
        moor = getattr(sc, "mooring", None)
        layout = getattr(moor, "layout", None)
        if layout is None or getattr(sc, "scale", 1.0) != 1.0:
            continue
        key = (str(layout), moor.fairlead_z)
        if key in seen:
            continue
        seen.add(key)
        over = {} if moor.fairlead_z is None else {"fairlead_z": moor.fairlead_z}
        try:
            load_layout(layout, **over)
        except Exception:  # noqa: BLE001, S110 - the cases report a layout that fails
            pass


def _loaded(plan: Any) -> tuple:
    p, base_dir, source = load_plan(plan)
    return p, base_dir, source
