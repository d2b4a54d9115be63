"""Summary extremes on synthetic Gaussian processes of known mean and spectrum (issue 11 item 2)."""

from __future__ import annotations

import json

import numpy as np
import pytest
import xarray as xr

from posmoor.analysis.summary import startup_mask, summary_statistics

DOF = ["surge", "sway", "heave", "roll", "pitch", "yaw"]


def _gaussian(mean: float, sigma: float, t: np.ndarray, seed: int, band=(0.5, 1.0), n=400):
    """A Gaussian process with a flat spectrum on ``band`` [rad/s]: known sigma and T_z.

    Random phases with amplitudes from the spectrum (random-in-bin frequencies), scaled to
    the given sigma exactly in expectation; T_z = 2 pi sqrt(m0 / m2) (Rice 1945).
    """
    rng = np.random.default_rng(seed)
    a, b = band
    edges = np.linspace(a, b, n + 1)
    w = rng.uniform(edges[:-1], edges[1:])
    amp = sigma * np.sqrt(2.0 / n)
    x = mean + (amp * np.cos(np.outer(t, w) + rng.uniform(0, 2 * np.pi, n))).sum(axis=1)
    tz = 2.0 * np.pi * np.sqrt(3.0 * (b - a) / (b**3 - a**3))
    return x, tz


def _dataset(t, eta, tension=None, startup=None):
    data = {"eta": (("time", "dof"), eta, {"units": "m (surge, sway, heave), rad (roll, ...)"})}
    coords = {"time": t, "dof": DOF}
    if tension is not None:
        data["line_tension_fairlead"] = (("time", "line"), tension, {"units": "N"})
        coords["line"] = np.arange(1, tension.shape[1] + 1)
    attrs = {} if startup is None else {"startup_s": startup}
    return xr.Dataset(data, coords=coords, attrs=attrs)


def test_mpm_of_both_tails_follows_sigma_sqrt_2lnN_about_the_mean():
    # 3 hours at 0.5 s; surge mean -7.5 m (a downwind offset), sigma 0.8 m.
    t = np.arange(0.0, 10800.0, 0.5)
    mean, sigma = -7.5, 0.8
    eta = np.zeros((t.size, 6))
    eta[:, 0], tz = _gaussian(mean, sigma, t, seed=3)
    eta[:, 1], _ = _gaussian(2.0, 0.3, t, seed=4)  # positive mean: the extreme is the max
    s = summary_statistics(_dataset(t, eta))["eta"]
    r = sigma * np.sqrt(2.0 * np.log(t[-1] / tz))
    su = s["surge"]
    assert su["units"] == "m"
    assert su["mpm_max"] - mean == pytest.approx(r, rel=0.03)
    assert mean - su["mpm_min"] == pytest.approx(r, rel=0.03)
    # The extreme in the direction of the mean offset is the negative one, as is the sample's.
    assert su["extreme_mean_side"] == su["mpm_min"] < mean
    assert su["sample_extreme_mean_side"] == su["min"]
    # The sample extremes lie near the estimates (a 3-hour record of ~1 000 cycles).
    assert abs(su["min"] - su["mpm_min"]) < 0.15 * r
    assert "Rayleigh" in su["extreme_method"]
    sw = s["sway"]
    assert sw["extreme_mean_side"] == sw["mpm_max"] > 2.0
    assert sw["sample_extreme_mean_side"] == sw["max"]


def test_angles_in_degrees_with_deg_keys():
    t = np.arange(0.0, 3600.0, 0.5)
    eta = np.zeros((t.size, 6))
    eta[:, 5], _ = _gaussian(np.deg2rad(-2.0), np.deg2rad(0.5), t, seed=5)
    yaw = summary_statistics(_dataset(t, eta))["eta"]["yaw"]
    assert yaw["units"] == "deg"
    assert yaw["mean_deg"] == pytest.approx(-2.0, abs=0.05)
    assert yaw["std_deg"] == pytest.approx(0.5, rel=0.05)
    assert yaw["extreme_mean_side_deg"] == yaw["mpm_min_deg"] < -2.0
    assert not any(k in yaw for k in ("mean", "max", "mpm_min"))


def test_startup_is_excluded_from_every_statistic():
    t = np.arange(0.0, 4000.0, 0.5)
    eta = np.zeros((t.size, 6))
    eta[:, 0], _ = _gaussian(-5.0, 0.5, t, seed=6)
    eta[t < 500.0, 0] = 0.0  # a release transient at the origin
    ds = _dataset(t, eta, startup=500.0)
    assert startup_mask(ds).sum() == 1000
    su = summary_statistics(ds)["eta"]["surge"]
    assert su["max"] < -3.0  # the origin of the start-up is not in the record's max
    assert su["mean"] == pytest.approx(-5.0, abs=0.05)
    with_startup = summary_statistics(ds, startup=0.0)["eta"]["surge"]
    assert with_startup["max"] == 0.0


def test_tension_extremes_from_a_weibull_fit_of_peaks_with_the_sample_max_beside():
    # Rayleigh peaks of a narrow-band Gaussian tension: the Weibull fit finds shape ~2 and
    # the 3-hour MPM near mean + sigma sqrt(2 ln N).
    t = np.arange(0.0, 10800.0, 0.5)
    x, tz = _gaussian(1.2e6, 1.0e5, t, seed=7, band=(0.55, 0.7))
    ds = _dataset(t, np.zeros((t.size, 6)), tension=x[:, None])
    s = summary_statistics(ds)
    line = s["line_tension_fairlead"]["1"]
    assert line["units"] == "N"
    assert 1.7 < line["weibull_shape"] < 2.3
    mpm = 1.2e6 + 1.0e5 * np.sqrt(2.0 * np.log(t[-1] / tz))
    assert line["mpm_max_weibull"] == pytest.approx(mpm, rel=0.03)
    assert "Weibull" in line["weibull_method"] and line["max"] > line["mean"]
    # The horizontal offset magnitude is summarised too (Weibull, no lower tail).
    assert s["offset_horizontal"]["mpm_min"] is None
    json.dumps(s, allow_nan=False)
