"""The statistics and the reliability index moved (issue 10); the old names keep working."""

from __future__ import annotations

import importlib
import sys

import pytest

import posmoor.analysis.extremes as analysis_extremes
import posmoor.analysis.statistics as analysis_statistics
import posmoor.mooring.reliability as mooring_reliability
import posmoor.stats.extremes as stats_extremes
import posmoor.stats.short_term as stats_short_term


def test_analysis_modules_re_export_the_leaf_statistics_as_the_same_objects():
    for name in analysis_extremes.__all__:
        assert getattr(analysis_extremes, name) is getattr(stats_extremes, name)
    for name in analysis_statistics.__all__:
        assert getattr(analysis_statistics, name) is getattr(stats_short_term, name)


def test_guidance_reliability_is_a_deprecated_alias_of_the_mooring_module():
    sys.modules.pop("posmoor.guidance.reliability", None)
    with pytest.warns(DeprecationWarning, match="posmoor.mooring.reliability"):
        old = importlib.import_module("posmoor.guidance.reliability")
    for name in (
        "reliability_index",
        "reliability_index_gust",
        "reliability_index_gumbel",
        "line_reliability_indices",
    ):
        assert getattr(old, name) is getattr(mooring_reliability, name)
    # The same index as before the move: eq. 3.47 by hand, (10 - 5.85) / 0.5 = 8.3.
    assert old.reliability_index_gust(10e6, 0.05, 4e6, 0.5e6, 3.7) == pytest.approx(8.3)
