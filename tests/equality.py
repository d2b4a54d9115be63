"""Bit-identity of two runs' datasets, for the tests of execution paths that must not change a
number (fused control samples, in-chunk sensor samples)."""

from __future__ import annotations

import numpy as np


def assert_same_results(a, b) -> None:
    """Every numeric variable of ``a`` equal to ``b``'s bit for bit (NaN where NaN), the same
    variables and the same events."""
    assert set(a.data_vars) == set(b.data_vars)
    for name in a.data_vars:
        x, y = np.asarray(a[name].values), np.asarray(b[name].values)
        if x.dtype.kind in "fiub":
            assert np.array_equal(x, y, equal_nan=True), name
    assert a.attrs["events"] == b.attrs["events"]
