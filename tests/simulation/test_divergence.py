"""Divergence told right (issue 12): everything up to it kept, recorded in the results, the
state or the block that failed named."""

from __future__ import annotations

import json

import numpy as np
import pytest

import posmoor
from posmoor.signals import U_LOAD6, Signal
from posmoor.simulation.engine import Simulation, SimulationDiverged
from posmoor.simulation.results import open_results

CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0"]
UNSTABLE = CALM + [
    "mooring={type: linear, stiffness: [-2e6, 1e5, 0, 0, 0, 1e8], allow_unphysical: true}",
    "initial.position=[1,0,0]",
    "output.interval=0.2",
]


def test_divergence_keeps_the_record_up_to_it_and_records_itself():
    sc = posmoor.load_scenario("default", [*UNSTABLE, "duration=3000"])
    with pytest.raises(SimulationDiverged) as e:
        Simulation(sc).run()
    res = e.value.results
    assert res is not None and not res.completed
    ds = res.dataset
    msg = str(e.value)
    assert ds.attrs["divergence"] == msg
    events = json.loads(ds.attrs["events"])
    assert events[-1][1] == f"simulation diverged: {msg}"
    t_div = float(msg.split("t = ")[1].split(" s")[0])
    assert events[-1][0] <= t_div and ds.time.values[-1] <= t_div
    assert t_div - ds.time.values[-1] < 600.0  # at most one chunk short of the divergence
    # the saved record is the run itself: equal to a run that stops before the divergence
    n = ds.sizes["time"]
    short = Simulation(sc.model_copy(update={"duration": float(ds.time.values[-1])})).run()
    assert np.array_equal(short.dataset.eta.values[:n], ds.eta.values)
    # and it grows as the unstable mode the diagnosis names: log-slope of surge against the
    # growth time the diagnosis computes from the linearised plant (3-10 m: the growing mode
    # dominates the start from rest, and quadratic drag is still small)
    growth = float(msg.split("growth time ")[1].split(" s")[0])
    x = np.abs(ds.eta.sel(dof="surge").values)
    t = ds.time.values
    keep = (x > 3.0) & (x < 10.0)
    slope = np.polyfit(t[keep], np.log(x[keep]), 1)[0]
    assert abs(slope * growth - 1.0) < 0.05, (slope, growth)


class _NaNThrust:
    """A user's thruster block whose output becomes NaN at 50 s (a diverging controller)."""

    name = "bad_thrusters"
    sample_time = 1.0
    inputs: dict = {}
    outputs = {"tau_thrusters": Signal((6,), ("dof",), U_LOAD6, "thrust", record=False)}

    def reset(self, t0, bus):
        bus["tau_thrusters"] = np.zeros(6)

    def update(self, t, bus):
        bus["tau_thrusters"] = np.full(6, np.nan) if t >= 50.0 else np.zeros(6)


class _Raises(_NaNThrust):
    name = "failing_block"

    def update(self, t, bus):
        if t >= 30.0:
            raise FloatingPointError("overflow in the update")
        super().update(t, bus)


@pytest.mark.parametrize(
    "block, t_fail, words",
    [
        (_NaNThrust(), 50.0, ["tau_thrusters (from bad_thrusters)", "not finite"]),
        (_Raises(), 30.0, ["block failing_block failed", "FloatingPointError"]),
    ],
)
def test_a_block_that_fails_or_feeds_nan_is_named_not_a_plant_state(block, t_fail, words):
    sc = posmoor.load_scenario("default", ["duration=200", "waves.n_components=16"])
    with pytest.raises(SimulationDiverged) as e:
        Simulation(sc, blocks=[block], control_system=False).run()
    msg = str(e.value)
    for w in words:
        assert w in msg
    assert f"t = {t_fail:.2f} s" in msg
    assert "state eta" not in msg  # not blamed on the plant, which was still fine
    ds = e.value.results.dataset
    assert ds.time.values[-1] <= t_fail and np.all(np.isfinite(ds.eta.values))


def test_cli_writes_the_results_up_to_the_divergence(tmp_path):
    # in this process (the command's code path, without a second interpreter loading posmoor
    # and its compiled kernels: the exit codes of a real process are the SIGTERM tests')
    from typer.testing import CliRunner

    from posmoor.cli import app

    out = tmp_path / "run"
    sets = [a for s in [*UNSTABLE, "duration=3000"] for a in ("--set", s)]
    r = CliRunner().invoke(app, ["run", "default", "-o", str(out), *sets])
    assert r.exit_code == 3, r.output
    assert isinstance(r.exception, SystemExit)  # a clean exit, no exception escaped
    assert "diverged" in r.stderr and "Traceback" not in r.output
    res = open_results(out / "results.nc")
    assert not res.completed
    assert "unstable in a mode dominated by surge" in res.dataset.attrs["divergence"]
    assert json.loads(res.dataset.attrs["events"])[-1][1].startswith("simulation diverged")


def test_catenary_non_convergence_inside_the_run_is_an_event(monkeypatch):
    from posmoor.simulation import engine as E

    real = E.spread_force_kernel

    def flaky(eta, *args):
        # line 3's Newton iteration fails once the rig is past 2 m of surge (the kernel's
        # signal for it: warm start set to zero, a count returned)
        nf = real(eta, *args)
        if eta[0] > 2.0 or eta[0] < -2.0:
            args[7][2] = 0.0
            return nf + 1
        return nf

    monkeypatch.setattr(E, "spread_force_kernel", flaky)
    sc = posmoor.load_scenario(
        "default", ["duration=1000", "output.checkpoint_interval=100", "waves.n_components=16"]
    )
    res = Simulation(sc).run()
    assert res.completed
    events = json.loads(res.dataset.attrs["events"])
    hits = [e for e in events if "catenary of line 3 did not converge" in e[1]]
    assert len(hits) == 1  # logged once per line
    t_hit = hits[0][0]
    surge = res.dataset.eta.sel(dof="surge")
    assert abs(float(surge.sel(time=t_hit, method="nearest"))) > 2.0
    assert not [e for e in events if "line 1 " in e[1] or "line 2 " in e[1]]
