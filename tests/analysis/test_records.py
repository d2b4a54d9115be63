"""Run caches as JSON: what goes in comes back, and nothing else is accepted."""

import numpy as np
import pytest

from posmoor.analysis.records import dump_records, load_records


def test_records_round_trip_arrays_nan_and_nesting(tmp_path):
    rows = [
        {
            "case": "storm",
            "max": np.float64(1.5e6),
            "line": 3,
            "ok": True,
            "series": {"t": np.arange(4.0), "v": np.array([[1.0, np.nan], [np.inf, -2.0]])},
            "idx": np.array([1, 2], dtype=np.int64),
        }
    ]
    p = tmp_path / "runs.json"
    dump_records((rows, 12.5), p)
    back, wall = load_records(p)
    assert wall == 12.5 and back[0]["case"] == "storm" and back[0]["line"] == 3
    assert back[0]["max"] == 1.5e6 and back[0]["ok"] is True
    np.testing.assert_array_equal(back[0]["series"]["v"], rows[0]["series"]["v"])
    assert back[0]["series"]["v"].shape == (2, 2) and back[0]["idx"].dtype == np.int64
    assert not (tmp_path / "runs.json.part").exists()


def test_records_refuse_objects_and_foreign_dtypes(tmp_path):
    with pytest.raises(TypeError, match="cannot be stored"):
        dump_records({"f": object()}, tmp_path / "x.json")
    with pytest.raises(TypeError, match="dtype"):
        dump_records({"a": np.array(["a"])}, tmp_path / "x.json")
    bad = tmp_path / "bad.json"
    bad.write_text('{"a": {"__ndarray__": [1], "dtype": "object", "shape": [1]}}')
    with pytest.raises(ValueError, match="dtype 'object'"):
        load_records(bad)
