"""Record the golden results the refactor must reproduce (issue 10: golden first, then move).

Run from the repository root: ``python tests/golden/record.py``. It writes one compressed
``.npz`` per case into ``tests/golden/data/``: every recorded variable of a short run of each
built-in scenario, plus variants that switch on the blocks the built-ins leave off. The test
``tests/simulation/test_golden.py`` replays the same cases and compares.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
DATA = HERE / "data"

# name -> (scenario, overrides). Short runs (a few hundred seconds full scale) that still see
# every block update many times; line-break's failure is moved inside the window.
CASES: dict[str, tuple[str, list[str]]] = {
    "default": ("default", ["duration=300", "output.interval=1.0"]),
    # the start before issue 11 (released at the origin under the full loads), kept in view
    "default-given": ("default", ["duration=300", "output.interval=1.0", "initial.mode=given"]),
    "default-dynamic": ("default", ["duration=60", "output.interval=1.0", "mooring.type=dynamic"]),
    "default-linear": ("default", ["duration=300", "output.interval=1.0", "mooring.type=linear"]),
    "line-break": (
        "line-break",
        ["duration=300", "output.interval=1.0", "mooring.failures=[{line: 1, time: 150.0}]"],
    ),
    "model-tank": ("model-tank", ["duration=30", "output.interval=0.1"]),
    "model-tank-rpd": ("model-tank-rpd", ["duration=30", "output.interval=0.1"]),
    "storm-reliability": ("storm-reliability", ["duration=300", "output.interval=1.0"]),
    "storm-backstepping": (
        "storm-reliability",
        ["duration=300", "output.interval=1.0", "control.mode=backstepping"],
    ),
    "storm-chasing": (
        "storm-reliability",
        ["duration=300", "output.interval=1.0", "setpoint_chasing={}"],
    ),
    "thesis-study": ("thesis-study", ["duration=300", "output.interval=1.0"]),
    "thesis-study-harsh": ("thesis-study-harsh", ["duration=300", "output.interval=1.0"]),
    "thesis-study-pid": (
        "thesis-study",
        ["duration=300", "output.interval=1.0", "control.mode=pid"],
    ),
    "thesis-study-pinv": (
        "thesis-study",
        ["duration=200", "output.interval=1.0", "thrusters.method=pseudo-inverse"],
    ),
    "thesis-study-ekf": (
        "thesis-study",
        ["duration=200", "output.interval=1.0", "observer.kind=ekf"],
    ),
}

#: attributes that legitimately differ between runs (clock, paths, version strings)
VOLATILE_ATTRS = {"wall_time_s", "real_time_factor", "created", "posmoor_version"}


def run_case(name: str):
    """Run one golden case and return its dataset."""
    import posmoor

    scen, ov = CASES[name]
    sc = posmoor.load_scenario(scen, ov)
    return posmoor.simulate(sc).dataset


def to_arrays(ds) -> dict[str, np.ndarray]:
    """Every numeric data variable and coordinate of a results dataset, as plain arrays."""
    out = {}
    for k, v in {**ds.data_vars, **ds.coords}.items():
        a = np.asarray(v.values)
        if a.dtype.kind in "fiub":
            out[str(k)] = a
    return out


def main(names: list[str]) -> None:
    DATA.mkdir(parents=True, exist_ok=True)
    for name in names or list(CASES):
        ds = run_case(name)
        arrs = to_arrays(ds)
        events = np.array([str(ds.attrs.get("events", "[]"))])
        np.savez_compressed(DATA / f"{name}.npz", __events__=events, **arrs)
        print(f"{name}: {len(arrs)} arrays, {ds.sizes['time']} samples")


if __name__ == "__main__":
    main(sys.argv[1:])
