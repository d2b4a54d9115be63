"""Summary statistics, zero-upcrossing period and Rayleigh extremes against analytic values."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr
from scipy.optimize import minimize_scalar

from posmoor.analysis.statistics import most_probable_maximum_rayleigh, zero_upcrossing_period
from posmoor.analysis.summary import summary_statistics

DOF = ["surge", "sway", "heave", "roll", "pitch", "yaw"]


def _dataset() -> tuple[xr.Dataset, np.ndarray, np.ndarray, np.ndarray]:
    """Sinusoids of known mean, amplitude and period in every DOF; a constant current load."""
    t = np.arange(0.0, 1000.0, 0.05)
    means = np.array([5.0, -2.0, 0.0, 0.01, -0.02, 0.1])
    amps = np.array([1.0, 0.5, 0.2, 0.02, 0.03, 0.05])
    periods = np.array([100.0, 50.0, 20.0, 40.0, 25.0, 125.0])
    eta = means + amps * np.sin(2.0 * np.pi * t[:, None] / periods + 0.1)
    nu = np.gradient(eta, t, axis=0)
    tau_current = np.tile([1e5, -2e4, 0.0, 0.0, 0.0, 3e6], (t.size, 1))
    tension = 1e6 + 1e5 * np.cos(2.0 * np.pi * t[:, None] / np.array([10.0, 12.5]))
    ds = xr.Dataset(
        {
            "eta": (("time", "dof"), eta, {"units": "m, rad", "long_name": "position"}),
            "nu": (("time", "dof"), nu, {"units": "m/s, rad/s", "long_name": "velocity"}),
            "tau_current": (("time", "dof"), tau_current, {"units": "N, N m"}),
            "wave_elevation": (("time",), 1.5 * np.cos(2.0 * np.pi * t / 10.0), {"units": "m"}),
            "line_tension_fairlead": (("time", "line"), tension, {"units": "N"}),
        },
        coords={"time": t, "dof": DOF, "line": [1, 2]},
        attrs={"seed": 7},
    )
    return ds, means, amps, periods


def test_summary_statistics_match_sinusoids_and_are_json_safe():
    ds, means, amps, periods = _dataset()
    s = summary_statistics(ds)
    assert set(s) == {
        "eta",
        "nu",
        "tau_current",
        "wave_elevation",
        "line_tension_fairlead",
        "offset_horizontal",
    }
    assert list(s["eta"]) == DOF
    for j, dof in enumerate(DOF):
        e = s["eta"][dof]
        if dof in ("roll", "pitch", "yaw"):  # angles in degrees, keys ending _deg
            assert e["units"] == "deg"
            e = {
                k.removesuffix("_deg"): v * (np.pi / 180 if k.endswith("_deg") else 1)
                for k, v in e.items()
                if isinstance(v, float)
            }
        # Whole periods in the record: the sample mean and std are the analytic ones.
        assert e["mean"] == pytest.approx(means[j], abs=1e-6 * amps[j])
        assert e["std"] == pytest.approx(amps[j] / np.sqrt(2.0), rel=1e-4)
        # Samples miss the crest by up to half a step: 1 - cos(pi dt / T) < 1e-4.
        assert e["max"] == pytest.approx(means[j] + amps[j], abs=1e-4 * amps[j])
        assert e["min"] == pytest.approx(means[j] - amps[j], abs=1e-4 * amps[j])
        assert e["tz"] == pytest.approx(periods[j], rel=1e-4)
        n = 1000.0 / periods[j]
        mpm = means[j] + amps[j] / np.sqrt(2.0) * np.sqrt(2.0 * np.log(n))
        assert e["mpm_max"] == pytest.approx(mpm, rel=1e-4)
        assert e["mpm_min"] == pytest.approx(2 * means[j] - mpm, rel=1e-4)
        # d/dt of A sin(w t) has amplitude A w.
        assert s["nu"][dof]["max"] == pytest.approx(amps[j] * 2 * np.pi / periods[j], rel=1e-3)
    c = s["tau_current"]["yaw"]
    assert c["units"] == "N m"
    assert {k: c[k] for k in ("mean", "std", "min", "max", "tz", "mpm_max", "mpm_min")} == {
        "mean": 3e6,
        "std": 0.0,
        "min": 3e6,
        "max": 3e6,
        "tz": None,
        "mpm_max": None,
        "mpm_min": None,
    }
    assert s["wave_elevation"]["std"] == pytest.approx(1.5 / np.sqrt(2.0), rel=1e-4)
    assert s["line_tension_fairlead"]["2"]["tz"] == pytest.approx(12.5, rel=1e-4)

    text = json.dumps(s, allow_nan=False)
    assert json.loads(text) == s
    for name in ("eta", "nu", "tau_current"):
        for stats in s[name].values():
            assert all(v is None or type(v) in (float, str) for v in stats.values())


def test_zero_upcrossing_period_of_gaussian_process_follows_rice():
    # Equal-amplitude random-phase components, one drawn inside each equal bin of [a, b]
    # rad/s: a nearly Gaussian process with T_z = 2 pi sqrt(m0 / m2) (Rice 1945), here
    # 2 pi sqrt(3 (b - a) / (b^3 - a^3)) for the flat band, 8.23 s.
    a, b, n = 0.5, 1.0, 500
    rng = np.random.default_rng(11)
    edges = np.linspace(a, b, n + 1)
    w = rng.uniform(edges[:-1], edges[1:])
    phase = rng.uniform(0.0, 2.0 * np.pi, n)
    t = np.arange(0.0, 10000.0, 0.5)
    x = np.cos(np.outer(t, w) + phase).sum(axis=1)
    tz_rice = 2.0 * np.pi * np.sqrt(3.0 * (b - a) / (b**3 - a**3))
    # About 1200 crossings: over seeds the estimate scatters by about 0.5 %.
    assert zero_upcrossing_period(t, x) == pytest.approx(tz_rice, rel=0.02)


def test_zero_upcrossing_period_none_without_oscillation():
    t = np.linspace(0.0, 10.0, 101)
    assert zero_upcrossing_period(t, t) is None


def test_rayleigh_mpm_analytic_and_mode_of_exact_extreme_distribution():
    # 3 h at T_z = 10.8 s: N = 1000, sqrt(2 ln 1000) = 3.7169.
    assert most_probable_maximum_rayleigh(2.0, 10800.0, 10.8) == pytest.approx(
        2.0 * 3.716922, rel=1e-6
    )

    # The largest of N independent Rayleigh maxima has density N F^(N-1) f, with
    # F = 1 - exp(-x^2 / (2 sigma^2)); its mode tends to sigma sqrt(2 ln N).
    sigma, n = 1.3, 1000

    def neg_log_density(x):
        u = x**2 / (2.0 * sigma**2)
        return -((n - 1) * np.log1p(-np.exp(-u)) + np.log(x / sigma**2) - u)

    mode = minimize_scalar(neg_log_density, bounds=(0.1, 10.0), method="bounded").x
    mpm = most_probable_maximum_rayleigh(sigma, n * 8.0, 8.0)
    assert mpm == pytest.approx(mode, rel=0.01)


def test_rayleigh_mpm_rejects_too_short_duration():
    with pytest.raises(ValueError, match="must exceed 1"):
        most_probable_maximum_rayleigh(1.0, 5.0, 10.0)


def test_nan_padding_of_an_interrupted_run_is_skipped():
    ds, means, amps, _ = _dataset()
    eta = ds["eta"].values.copy()
    eta[-100:, :] = np.nan
    eta[:, 5] = np.nan
    s = summary_statistics(ds.assign(eta=(("time", "dof"), eta)), variables=["eta"])
    assert s["eta"]["surge"]["max"] == pytest.approx(means[0] + amps[0], abs=1e-4 * amps[0])
    assert all(v is None for k, v in s["eta"]["yaw"].items() if k != "units")
    json.dumps(s, allow_nan=False)
