# ---
# jupyter:
#   jupytext:
#     formats: py:percent
# ---
# %% [markdown]
# # Operability study: CyberRig I on the north-sea spread, passive vs PM vs the supervisor
#
# Regenerates the numbers and figures of `docs/operability-study.md` (posmoor issue 14):
#
#     python docs/examples/operability_study.py [--store DIR] [--workers 2] [--no-run]
#
# The cases are the built-in plan `operability-north-sea` (`posmoor batch show
# operability-north-sea`): 7 sea states x 3 headings x 3 modes (passive, PM, the hybrid
# supervisor) x 3 seeds = 189 cases of 25 min simulated, the first 5 min left out of the
# records. A killed run resumes where it stopped (the store keeps finished cases);
# `--no-run` judges the cases already in the store (cells not run are not judged).

# %%
from __future__ import annotations

import argparse
import json
from pathlib import Path

import posmoor.batch as batch
from posmoor.analysis.operability import evaluate, plot
from posmoor.metocean import contour, get_site

ap = argparse.ArgumentParser()
ap.add_argument("--store", default="posmoor-batch-operability-north-sea")
ap.add_argument("--workers", type=int, default=None)
ap.add_argument("--no-run", action="store_true", help="judge the store as it is")
ap.add_argument(
    "--out", default=str(Path(__file__).resolve().parents[1] / "figures" / "operability")
)
args = ap.parse_args()
out = Path(args.out)

# %% [markdown]
# ## The site: northern North Sea (Kvitebjorn model) and its contours

# %%
site = get_site("north-sea")
site_numbers = {
    "hs_return_m": {f"{n} y": site.hs_return_value(n) for n in (1, 10, 100)},
    "contours": {},
}
for method in ("iform", "isorm"):
    for n in (1, 10, 100):
        c = contour(site, n, method)
        site_numbers["contours"][f"{method} {n} y"] = {
            "hs_max_m": c.hs_max,
            "tp_at_hs_max_s": c.tp_at_hs_max,
            "tp_range_hs_above_90pct_s": c.tp_range_at(0.9),
        }

# %% [markdown]
# ## Run (or resume) the plan, then judge every case

# %%
plan = batch.load_plan("operability-north-sea")[0]
if args.no_run:
    from posmoor.batch.store import Store

    Store(args.store).register(batch.expand(plan), replace=True)
else:
    rep = batch.run("operability-north-sea", args.store, workers=args.workers, progress=True)
ds = batch.open(args.store, plan.name)
# the fuel's hotel-load part per mode (no power plant in the passive cases: no fuel at all)
hotel = batch.hotel_fuel_per_day(plan)
res = evaluate(ds, plan.operability, case_duration=1200.0, hotel_fuel_tonnes_per_day=hotel)
files = plot(res, out)
summ = res.summary()
summ["site_numbers"] = site_numbers
if not args.no_run:
    summ["batch"] = {"cases": rep.total, "computed": len(rep.computed), "failed": len(rep.failed)}
d = res.dataset
for m in [str(x) for x in d.mode.values if str(x) != "passive"]:
    summ[f"gain_{m}_over_passive"] = {
        "percentage_points": 100
        * float(d.operability.sel(mode=m) - d.operability.sel(mode="passive")),
        "hours_per_year": float(
            d.hours_per_year.sel(mode=m) - d.hours_per_year.sel(mode="passive")
        ),
        "hs_limit_gain_m": {
            f"{h:g}": float(
                d.hs_limit.sel(mode=m, heading=h) - d.hs_limit.sel(mode="passive", heading=h)
            )
            for h in d.heading.values
        },
    }
summ["governing"] = {
    f"{m} {h}": [
        str(
            d.criterion.values[
                int(d.ratio.fillna(-1.0).sel(mode=m, heading=h).isel(sea_state=i).argmax())
            ]
        )
        + f" {float(d.governing_ratio.sel(mode=m, heading=h)[i]):.2f} @ Hs {float(d.hs[i]):g}"
        for i in range(d.sizes["sea_state"])
        if bool(d.judged.sel(mode=m, heading=h)[i])
    ]
    for m in d.mode.values
    for h in d.heading.values
}
(out / "operability.json").write_text(json.dumps(summ, indent=2, default=float))
print(json.dumps(summ, indent=2, default=float))
