"""Names that moved up to their layer (issue 10) keep working, with a deprecation warning."""

from __future__ import annotations

import importlib
import sys

import numpy as np
import pytest

from posmoor.control.impedance import controller_impedance
from posmoor.scenario.loader import load_scenario
from posmoor.simulation.scaling import scale_scenario
from posmoor.studies import compare


def test_control_compare_is_a_deprecated_alias_of_studies_compare():
    sys.modules.pop("posmoor.control.compare", None)
    with pytest.warns(DeprecationWarning, match="posmoor.studies.compare"):
        old = importlib.import_module("posmoor.control.compare")
    assert old.run_variants is compare.run_variants
    assert old.METRICS is compare.METRICS
    assert old.parse_variant("pid:control.kp_deg=1") == compare.parse_variant(
        "pid:control.kp_deg=1"
    )


def test_vessel_scaling_scale_scenario_forwards_with_a_warning():
    from posmoor.vessel import scaling

    sc = load_scenario("default", ["duration=10"])
    with pytest.warns(DeprecationWarning, match="posmoor.simulation.scaling"):
        old = scaling.scale_scenario(sc, 0.01)
    new = scale_scenario(sc, 0.01)
    assert old.model_dump() == new.model_dump()
    # Froude: the duration scales by sqrt(lambda) = 0.1.
    assert new.duration == pytest.approx(1.0, rel=1e-12)


def test_analysis_rao_controller_impedance_forwards_with_a_warning():
    from posmoor.analysis import rao
    from posmoor.simulation.stability import analyse_scenario

    _, model = analyse_scenario(load_scenario("default", ["duration=10"]))
    w = np.array([0.05, 0.2])
    with pytest.warns(DeprecationWarning, match="posmoor.control.impedance"):
        old = rao.controller_impedance(model, w)
    np.testing.assert_array_equal(old, controller_impedance(model, w))
