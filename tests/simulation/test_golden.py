"""Golden results: every built-in scenario (and block variants) reproduces the pre-refactor run.

The golden files were recorded by ``tests/golden/record.py`` before the wiring refactor of
issue 10; the refactor must not change a single number beyond 1e-12 relative. Re-recorded once
on purpose for issue 11 (runs start at the static equilibrium and ramp the dynamic loads in);
``default-given`` keeps the earlier start (released at the origin), which reproduced the
earlier files to 1e-12.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from tests.golden.record import CASES, DATA, run_case, to_arrays

RTOL = 1e-12


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(CASES))
def test_golden_results_reproduced(name):
    ref = np.load(DATA / f"{name}.npz")
    ds = run_case(name)
    got = to_arrays(ds)
    missing = sorted(set(ref.files) - {"__events__"} - set(got))
    assert not missing, f"variables no longer recorded: {missing}"
    for key in ref.files:
        if key == "__events__":
            continue
        a, b = got[key], ref[key]
        assert a.shape == b.shape, key
        scale = max(np.nanmax(np.abs(b)), 1e-300) if b.size and np.isfinite(b).any() else 1.0
        np.testing.assert_allclose(
            a, b, rtol=RTOL, atol=RTOL * scale, equal_nan=True, err_msg=f"{name}: {key}"
        )
    assert json.loads(str(ref["__events__"][0])) == json.loads(ds.attrs.get("events", "[]"))
