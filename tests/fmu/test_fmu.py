"""FMU export: fmpy (an FMI tool nobody here wrote) loads the FMU, passes its validation, and
simulates a free decay and a constant-thrust offset that match posmoor.simulate to 1e-6."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from posmoor.errors import InputError, ScenarioError
from posmoor.fmu.build import build_fmu
from posmoor.fmu.slave import open_loop
from posmoor.scenario.loader import load_scenario, scenario_from_dict
from posmoor.signals import U_LOAD6, Signal
from posmoor.simulation.engine import simulate

fmpy = pytest.importorskip("fmpy")  # in the test extra: absent only outside make test
from fmpy.validation import validate_fmu  # noqa: E402

CALM = ["waves.spectrum=none", "wind.speed=0", "current.speed=0", "duration=60"]
STOP, STEP = 40.0, 0.4  # [s] stop time and communication step (2 plant steps)
OUT = ["eta.surge", "eta.sway", "eta.yaw", "nu.surge", "y_position.surge", "y_gyro.yaw"]


# pythonfmu 0.7 cannot instantiate an FMU a second time in one process (NTNU-IHB/PythonFMU
# issue 228: "module has no attribute" on the second load): every simulation runs fmpy in a
# fresh process, as a tool would, and hands its results back as a NumPy file
_CHILD = """
import json, os, sys
import numpy as np, fmpy
a = json.loads(sys.argv[1])
if a.get("input") is not None:
    names = ["time"] + [f"tau_thrusters.{d}" for d in
                        ("surge", "sway", "heave", "roll", "pitch", "yaw")]
    a["input"] = np.array([tuple(r) for r in a["input"]], dtype=[(n, float) for n in names])
out = a.pop("out")
try:
    res = fmpy.simulate_fmu(**a)
    np.save(out, res)
except Exception as err:
    print("FMU ERROR:", err, flush=True)
    os._exit(3)
os._exit(0)  # skip the interpreter's teardown of the embedded FMU (pythonfmu issue 228)
"""


def _simulate(fmu: Path, tmp: Path, **kw):
    out = tmp / f"res_{len(list(tmp.glob('res_*')))}.npy"
    args = {"filename": str(fmu), "out": str(out), **kw}
    env = dict(os.environ)
    src = Path(__file__).resolve().parents[2] / "src"
    env["PYTHONPATH"] = os.pathsep.join([str(src), env.get("PYTHONPATH", "")])
    run = subprocess.run(
        [sys.executable, "-c", _CHILD, json.dumps(args)], env=env, capture_output=True,
        text=True, timeout=600,
    )  # fmt: skip
    if run.returncode != 0:
        raise RuntimeError(run.stdout[-2000:] + run.stderr[-2000:])
    return np.load(out)


class ConstantThrust:
    """The reference's thruster load: constant, body axes about CO [N, N m]."""

    name = "constant_thrust"
    inputs: dict = {}

    def __init__(self, tau, dt):
        self.tau, self.sample_time = np.asarray(tau, float), dt
        self.outputs = {"tau_thrusters": Signal((6,), ("dof",), U_LOAD6, "constant load")}

    def reset(self, t0, bus):
        bus["tau_thrusters"] = self.tau

    def update(self, t, bus):
        bus["tau_thrusters"] = self.tau


@pytest.fixture(scope="module")
def rig_fmu(tmp_path_factory):
    return build_fmu("thesis-study", tmp_path_factory.mktemp("fmu") / "rig.fmu", CALM)


def _reference(tau, initial_x: float):
    sc = load_scenario("thesis-study", CALM)
    d = open_loop(sc.model_dump(mode="json"))
    d["duration"] = STOP + sc.dt  # what the FMU runs (one step past the stop time)
    d["initial"]["position"][0] = initial_x
    ref = scenario_from_dict(d)
    return simulate(ref, blocks=[ConstantThrust(tau, ref.dt)]).dataset


def _compare(res, ds):
    t = res["time"]
    dof = {"surge": 0, "sway": 1, "yaw": 5}
    for name in OUT:
        sig, d = name.split(".")
        ref = ds[sig].sel(time=t, method="nearest").values[:, dof.get(d, 5)]
        assert np.allclose(res["time"], ds["time"].sel(time=t, method="nearest").values)
        scale = max(1.0, float(np.max(np.abs(ref))))
        np.testing.assert_allclose(res[name], ref, rtol=0, atol=1e-6 * scale, err_msg=name)
        worst = np.max(np.abs(res[name] - ref)) / scale
        print(f"{name}: largest |FMU - simulate| / scale = {worst:.2e}")


def test_fmu_passes_fmpy_validation_and_declares_the_interface(rig_fmu):
    assert validate_fmu(str(rig_fmu)) == []
    md = fmpy.read_model_description(str(rig_fmu))
    by = {v.name: v for v in md.modelVariables}
    assert md.fmiVersion == "2.0" and md.coSimulation is not None
    assert [n for n, v in by.items() if v.causality == "input"] == [
        f"tau_thrusters.{d}" for d in ("surge", "sway", "heave", "roll", "pitch", "yaw")
    ]
    assert {"y_position.surge", "y_gyro.yaw", "eta.surge", "line_tension[8]"} <= set(by)
    assert by["waves.hs"].causality == "parameter" and by["seed"].type == "Integer"
    assert "y_gyro.surge" not in by  # a gyro measures p, q, r only


@pytest.mark.slow  # two fresh Python processes load posmoor through the FMU
def test_free_decay_matches_posmoor_simulate(rig_fmu, tmp_path):
    res = _simulate(
        rig_fmu, tmp_path, stop_time=STOP, step_size=STEP, output_interval=STEP, output=OUT,
        start_values={"initial.position[1]": 10.0},
    )  # fmt: skip
    ds = _reference(np.zeros(6), 10.0)
    _compare(res, ds)
    assert res["eta.surge"][0] == 10.0 and res["eta.surge"][-1] < 9.0  # it decays


@pytest.mark.slow  # two fresh Python processes load posmoor through the FMU
def test_constant_thrust_offset_matches_posmoor_simulate(rig_fmu, tmp_path):
    tau = [2.0e6, 0.0, 0.0, 0.0, 0.0, 0.0]  # [N] 2 MN of surge thrust
    res = _simulate(
        rig_fmu, tmp_path, stop_time=STOP, step_size=STEP, output_interval=STEP, output=OUT,
        input=[[0.0, *tau], [STOP, *tau]],
    )  # fmt: skip
    ds = _reference(tau, 0.0)
    _compare(res, ds)
    assert res["eta.surge"][-1] > 1.0  # pushed forward by the thrust


def test_bad_build_input_is_refused(tmp_path):
    with pytest.raises(ScenarioError, match="no-such-rig"):
        build_fmu("no-such-rig", tmp_path / "x.fmu")
    with pytest.raises(InputError, match="ending in .fmu"):
        build_fmu("thesis-study", tmp_path / "x.zip")
    with pytest.raises(InputError, match="does not exist"):
        build_fmu("thesis-study", tmp_path / "missing" / "x.fmu")


def test_step_not_a_multiple_of_dt_is_refused(rig_fmu, tmp_path):
    # the slave itself, in this process (no FMU binary loaded: pythonfmu issue 228)
    import zipfile

    from posmoor.fmu.slave import PosmoorSlave

    with zipfile.ZipFile(rig_fmu) as z:
        z.extractall(tmp_path)
    slave = PosmoorSlave(instance_name="t", resources=str(tmp_path / "resources"))
    slave.setup_experiment(0.0, 2.0, None)
    slave.exit_initialization_mode()
    try:
        assert slave.do_step(0.0, 0.4)
        with pytest.raises(ValueError, match="0.3 s is not a whole multiple of .* dt = 0.2 s"):
            slave.do_step(0.4, 0.3)
    finally:
        slave.terminate()
    with pytest.raises(ValueError, match="startTime = 5.0 s; allowed: 0"):
        slave.setup_experiment(5.0, 10.0, None)


def test_open_loop_keeps_sensors_and_drops_the_control_system():
    d = yaml.safe_load(yaml.safe_dump(load_scenario("thesis-study").model_dump(mode="json")))
    o = open_loop(d)
    assert "sensors" in o and not {"control", "thrusters", "observer", "hil"} & set(o)


def test_cli_fmu_build_writes_a_valid_fmu(tmp_path):
    from typer.testing import CliRunner

    from posmoor.cli.app import app

    out = tmp_path / "cli.fmu"
    run = CliRunner().invoke(app, ["fmu", "build", "thesis-study", "-o", str(out),
                                   "--set", "duration=30"])  # fmt: skip
    assert run.exit_code == 0, run.output
    assert validate_fmu(str(out)) == []
    run = CliRunner().invoke(app, ["fmu", "build", "no-such-rig", "-o", str(out)])
    assert run.exit_code == 2 and "no-such-rig" in run.output
