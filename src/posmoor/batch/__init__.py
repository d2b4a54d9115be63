"""Batch runs: plans of many cases on ``dask.distributed``, a resumable results store.

Quick use::

    import posmoor.batch
    report = posmoor.batch.run("quick", "store/")       # LocalCluster on this machine
    ds = posmoor.batch.open("store/")                   # one dataset, a dimension per axis
"""

from __future__ import annotations

from posmoor.batch.plan import (
    BatchError,
    Plan,
    builtin_names,
    builtin_text,
    expand,
    load_plan,
)
from posmoor.batch.results import hotel_fuel_per_day, open_store
from posmoor.batch.runner import BatchReport, run
from posmoor.batch.screen import screen_plan, screen_scenario

open = open_store  # noqa: A001 - posmoor.batch.open(store), as the issue names it

__all__ = [
    "BatchError",
    "BatchReport",
    "Plan",
    "builtin_names",
    "builtin_text",
    "expand",
    "hotel_fuel_per_day",
    "load_plan",
    "open",
    "open_store",
    "run",
    "screen_plan",
    "screen_scenario",
]
