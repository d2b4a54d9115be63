"""The per-process cache of hydrodynamic databases: keyed by the file's bytes, copies out."""

from __future__ import annotations

import numpy as np

from posmoor.hydro import _CACHE, load, load_database, save


def test_cached_database_equals_a_fresh_read_and_is_a_copy():
    a = load_database("cyberrig1")
    b = load_database("cyberrig1")
    assert a is not b and a.excitation is not b.excitation
    np.testing.assert_array_equal(a.excitation, b.excitation)
    a.added_mass[:] = 0.0  # a caller changing its copy does not change the next one
    assert np.abs(load_database("cyberrig1").added_mass).max() > 0.0


def test_a_file_rewritten_under_the_same_name_is_read_again(tmp_path):
    src = load_database("cyberrig1")
    path = tmp_path / "db.nc"
    save(src, path)
    first = load_database(path)
    n = len(_CACHE)
    src.added_mass *= 2.0  # new content, same path
    save(src, path)
    second = load_database(path)
    np.testing.assert_allclose(second.added_mass, 2.0 * first.added_mass, rtol=1e-15)
    np.testing.assert_array_equal(second.added_mass, load(path).added_mass)
    assert len(_CACHE) == min(n + 1, 4)
