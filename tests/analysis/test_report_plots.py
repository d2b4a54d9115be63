"""Every plot the CLI writes, rendered small from a real run: titles, axes, units, marks."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.patches import Polygon, Rectangle

import posmoor
from posmoor.analysis.plots import (
    plot_all,
    plot_footprint,
    plot_line_tensions,
    plot_response_spectra,
    plot_thrusters,
    plot_timeseries,
)


@pytest.fixture(scope="module")
def res():
    # Lines, thrusters (PID + QP allocation) and a line break inside the record.
    sc = posmoor.load_scenario(
        "thesis-study",
        ["duration=600", "output.interval=1.0", "mooring.failures=[{line: 2, time: 400.0}]"],
    )
    return posmoor.simulate(sc)


def _title(fig) -> str:
    return fig._suptitle.get_text()


def _has_startup_span(ax) -> bool:
    return any(isinstance(p, Polygon | Rectangle) for p in ax.patches)


def test_every_figure_is_titled_with_scenario_sea_state_and_seed(res):
    ds = res.dataset
    for fig in (
        plot_timeseries(ds),
        plot_footprint(ds),
        plot_response_spectra(ds),
        plot_line_tensions(ds),
        plot_thrusters(ds),
    ):
        t = _title(fig)
        assert "thesis-study" in t and "Hs 5 m" in t and "Tp 7.854 s" in t and "seed 1" in t


def test_time_plots_mark_the_startup_and_the_line_break(res):
    ds = res.dataset
    ts = ds.attrs["startup_s"]
    assert 0 < ts <= 300.0
    for fig in (plot_timeseries(ds), plot_line_tensions(ds), plot_thrusters(ds)):
        visible = [ax for ax in fig.axes if ax.get_visible()]
        for ax in visible:
            assert _has_startup_span(ax), ax.get_ylabel()
            xs = [ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_linestyle() == "--"]
            assert 400.0 in xs, ax.get_ylabel()
            # the end of the load ramp (equilibrium start), inside the start-up
            ramp = [ln.get_xdata()[0] for ln in ax.get_lines() if ln.get_linestyle() == ":"]
            assert ramp == [pytest.approx(ds.attrs["ramp_s"])] and 0 < ramp[0] <= ts
        assert visible[-1].get_xlabel() == "time [s]"


def test_line_tensions_against_mbl_in_kN(res):
    ds = res.dataset
    fig = plot_line_tensions(ds)
    axes = [ax for ax in fig.axes if ax.get_visible()]
    n = ds.sizes["line"]
    assert [ax.get_ylabel() for ax in axes] == [f"line {i} [kN]" for i in range(1, n + 1)]
    for i, ax in enumerate(axes):
        mbl = ds["line_mbl"].values[i] / 1e3
        assert any(np.allclose(ln.get_ydata(), mbl) for ln in ax.get_lines())
        assert ax.get_ylim()[1] > mbl  # the MBL is in view
        data = ax.get_lines()[0].get_ydata()
        np.testing.assert_allclose(data, ds["line_tension_fairlead"].values[:, i] / 1e3)
    # line 2 breaks at 400 s: its tension drops to zero after
    t = ds.time.values
    assert np.all(ds["line_tension_fairlead"].values[t > 401, 1] == 0.0)


def test_thrust_and_power_per_thruster(res):
    ds = res.dataset
    fig = plot_thrusters(ds)
    thrust, power = fig.axes
    assert thrust.get_ylabel() == "thrust [kN]" and power.get_ylabel() == "power [kW]"
    n = ds.sizes["thruster"]
    assert len([ln for ln in thrust.get_lines() if ln.get_label().startswith("thruster")]) == n
    total = [ln for ln in power.get_lines() if ln.get_label() == "total"][0]
    np.testing.assert_allclose(total.get_ydata(), ds["power"].values.sum(axis=1) / 1e3)


def test_response_spectra_on_log_axes_with_natural_and_wave_peak_frequencies(res):
    ds = res.dataset
    fig = plot_response_spectra(ds)
    dof_axes = {ax.get_ylabel().split()[0]: ax for ax in fig.axes if "wave" not in ax.get_ylabel()}
    assert set(dof_axes) == {"surge", "sway", "heave", "roll", "pitch", "yaw"}
    wp = 2 * np.pi / 7.854
    for dof, ax in dof_axes.items():
        assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
        xs = [ln.get_xdata()[0] for ln in ax.get_lines()[1:]]
        assert any(np.isclose(x, wp) for x in xs), dof
        T = ds.attrs[f"natural_period_{dof}_s"]
        if np.isfinite(T):
            assert any(np.isclose(x, 2 * np.pi / T) for x in xs), dof
    assert dof_axes["roll"].get_ylabel() == "roll S [deg^2 s/rad]"


def test_footprint_with_anchors_equilibrium_setpoint_and_limits(res):
    ds = res.dataset
    fig = plot_footprint(ds)
    trace, against, spread = fig.axes
    labels = [ln.get_label() for ln in trace.get_lines()]
    assert "setpoint" in labels and "static equilibrium (mean loads)" in labels
    r_mbl = ds.attrs["offset_at_mbl_m"]
    assert 30.0 < r_mbl < 60.0
    lines = against.get_lines()
    circ = [ln for ln in lines if ln.get_label().startswith("a line reaches MBL")][0]
    np.testing.assert_allclose(np.hypot(circ.get_xdata(), circ.get_ydata()), r_mbl)
    limits = [ln for ln in lines if ln.get_label().startswith("offset limit")]
    radii = sorted(float(np.hypot(ln.get_xdata(), ln.get_ydata())[0]) for ln in limits)
    np.testing.assert_allclose(radii, [0.05 * 200.0, 0.10 * 200.0])
    for a in fig.axes:
        assert a.get_xlabel() == "East, y [m]" and a.get_ylabel() == "North, x [m]"
    # The spread: one marker per anchor at the anchor's (East, North).
    anchors = [ln for ln in spread.get_lines() if ln.get_marker() == "s" and len(ln.get_xdata())]
    assert len(anchors) == ds.sizes["line"]
    east = sorted(float(ln.get_xdata()[0]) for ln in anchors)
    np.testing.assert_allclose(east, np.sort(ds["anchor_east"].values))


def test_save_writes_every_cli_plot(res, tmp_path):
    names = [p.name for p in plot_all(res.dataset, tmp_path, dpi=30)]
    assert names == [
        "timeseries.png",
        "footprint.png",
        "response_spectra.png",
        "line_tensions.png",
        "thrusters.png",
    ]
    for n in names:
        assert (tmp_path / n).read_bytes()[:4] == b"\x89PNG"


def test_no_statistic_of_the_summary_uses_the_startup(res):
    ds = res.dataset
    keep = ds.time.values >= ds.attrs["startup_s"]
    s = res.summary()
    assert s["_run"]["statistics_window_s"] == [ds.attrs["startup_s"], float(ds.time[-1])]
    x = ds["eta"].sel(dof="surge").values[keep]
    assert s["eta"]["surge"]["mean"] == pytest.approx(x.mean(), rel=1e-12)
    assert s["eta"]["surge"]["min"] == x.min()
    tension = ds["line_tension_fairlead"].values[keep, 0]
    assert s["line_tension_fairlead"]["1"]["max"] == tension.max()
    power = np.clip(ds["power"].values[keep], 0.0, None).sum(axis=1)
    assert s["fuel"]["mean_power_W"] == pytest.approx(power.mean(), rel=1e-9)
