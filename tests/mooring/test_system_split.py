"""mooring.system keeps every public name after its split along its seams (issue 10)."""

from __future__ import annotations

import numpy as np
import pytest

import posmoor.mooring.errors as errors
import posmoor.mooring.line_state as line_state
import posmoor.mooring.moorpy_peer as moorpy_peer
import posmoor.mooring.spread_kernel as spread_kernel
import posmoor.mooring.statics as statics
import posmoor.mooring.system as system


def test_the_public_names_are_the_moved_objects():
    moved = {
        "KERNEL_MAX_ITER": spread_kernel,
        "KERNEL_TOL": spread_kernel,
        "spread_force_kernel": spread_kernel,
        "MOORPY_FLIP": moorpy_peer,
        "moorpy_set_position": moorpy_peer,
        "to_moorpy": moorpy_peer,
        "MooringError": errors,
        "MooringWarning": errors,
        "LineState": line_state,
    }
    for name, module in moved.items():
        assert name in system.__all__
        assert getattr(system, name) is getattr(module, name), name
    assert issubclass(system.MooringSystem, statics.MooringStatics)


def test_the_statics_run_on_the_split_class():
    from posmoor.mooring.layouts import load_layout

    with pytest.warns(system.MooringWarning):  # the diagnostics warn about this layout
        ms = load_layout("thesis")
    # Equilibrium under a 1 MN surge load: the mooring's surge restoring balances it.
    eta = ms.equilibrium(np.array([1e6, 0.0, 0.0]))
    assert ms.force(eta)[0] == pytest.approx(-1e6, abs=1e-3 * 100.0)
    cases = ms.failure_cases(np.array([1e6, 0.0, 0.0]))
    assert cases[0]["broken"] is None and len(cases) == ms.n_lines + 1
