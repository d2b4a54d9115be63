"""Frequency-domain hydrodynamic database of a floating body (A, B, excitation, mean drift).

All arrays follow posmoor's conventions (conventions.md): body frame x forward, y starboard,
z down, about the origin CO in the waterplane; DOF order surge..yaw; SI units; relative wave
heading beta = propagation direction relative to body x (0 following, 180 head sea), measured
clockwise seen from above (towards starboard), in radians. Readers convert on load.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
CArray = NDArray[np.complex128]


@dataclass
class HydroDatabase:
    """Frequency-dependent hydrodynamic coefficients, dimensional, in posmoor's frame.

    Attributes
    ----------
    omega : (nw,) array
        Wave frequencies, strictly increasing, finite and > 0. [rad/s]
    heading : (nb,) array
        Relative wave headings, increasing, in [0, 2 pi). [rad]
    added_mass : (nw, 6, 6) array
        A(omega). [kg, kg m, kg m^2]
    damping : (nw, 6, 6) array
        Radiation damping B(omega). [kg/s, kg m/s, kg m^2/s]
    added_mass_zero, added_mass_inf : (6, 6) arrays or None
        A(0) and A(inf) when the source provides them (WAMIT PER = -1 / 0).
    restoring : (6, 6) array
        Hydrostatic restoring C (including the gravity term m g z_G when known). [N/m, N, N m]
    excitation : (nw, nb, 6) complex array
        First-order excitation X per unit wave amplitude: for an incident elevation at CO of
        zeta(t) = a cos(omega t + eps), the load is Re{a X exp(i (omega t + eps))}. [N/m, N]
    drift : (nw, nb, 6) array or None
        Mean drift coefficients D: for a regular wave of amplitude a the mean load is D a^2.
        [N/m^2, N/m]
    rho, g : float
        Water density [kg/m^3] and gravity [m/s^2] the data are dimensional with.
    water_depth : float
        [m]; ``np.inf`` for deep water.
    displaced_volume : float or None
        [m^3]
    attrs : dict
        Provenance (source files, program, mesh, notes).
    radiation : RadiationModel or None
        State-space fluid-memory model (:func:`posmoor.hydro.radiation.fit_radiation`), with
        the A_inf it was fitted against; stored as the ``radiation_*`` NetCDF variables.
    """

    omega: Array
    heading: Array
    added_mass: Array
    damping: Array
    restoring: Array
    excitation: CArray
    drift: Array | None = None
    added_mass_zero: Array | None = None
    added_mass_inf: Array | None = None
    rho: float = 1025.0
    g: float = 9.81
    water_depth: float = np.inf
    displaced_volume: float | None = None
    attrs: dict = field(default_factory=dict)
    radiation: Any = None

    # -- interpolation helpers -------------------------------------------------------------
    # Linear in omega (values held at the end points outside the tabulated range) and linear
    # on the periodic heading grid. Complex data are interpolated in real and imaginary parts:
    # amplitude/phase interpolation breaks where the phase wraps and where |X| passes zero.

    def _omega_weights(self, omega: Array) -> tuple[NDArray[np.intp], NDArray[np.intp], Array]:
        """Bracketing indices i0, i1 and weight w (value = (1-w) f[i0] + w f[i1])."""
        w = np.clip(np.asarray(omega, dtype=float), self.omega[0], self.omega[-1])
        i1 = np.clip(np.searchsorted(self.omega, w, side="right"), 1, self.omega.size - 1)
        i0 = i1 - 1
        if self.omega.size == 1:
            return np.zeros_like(i0), np.zeros_like(i0), np.zeros_like(w)
        wt = (w - self.omega[i0]) / (self.omega[i1] - self.omega[i0])
        return i0, i1, wt

    def heading_weights(self, heading: Array) -> tuple[NDArray[np.intp], NDArray[np.intp], Array]:
        """Bracketing indices j0, j1 and weight on the periodic heading grid.

        Parameters
        ----------
        heading : array
            Relative wave heading, any real value (taken mod 2 pi). [rad]

        Returns
        -------
        j0, j1 : int arrays
            Grid indices either side (j1 wraps to 0 past the last heading).
        w : array
            Weight of j1, in [0, 1).
        """
        h = self.heading
        nb = h.size
        b = np.mod(np.asarray(heading, dtype=float), 2.0 * np.pi)
        if nb == 1:
            z = np.zeros(b.shape, dtype=np.intp)
            return z, z, np.zeros_like(b)
        j1 = np.searchsorted(h, b, side="right")
        j0 = j1 - 1
        # Below the first or past the last heading: the interval (h[-1], h[0] + 2 pi) closes
        # the circle.
        wrap = (j1 == 0) | (j1 == nb)
        j0 = np.where(wrap, nb - 1, j0)
        j1 = np.where(wrap, 0, j1)
        lo = h[j0]
        hi = np.where(wrap, h[0] + 2.0 * np.pi, h[j1])
        bb = np.where(wrap & (b < h[0]), b + 2.0 * np.pi, b)
        return j0, j1, (bb - lo) / (hi - lo)

    def _bilinear(self, table: np.ndarray, omega: Array, heading: Array) -> np.ndarray:
        omega, heading = np.broadcast_arrays(
            np.asarray(omega, dtype=float), np.asarray(heading, dtype=float)
        )
        i0, i1, wo = self._omega_weights(omega)
        j0, j1, wh = self.heading_weights(heading)
        wo = wo[..., None]
        wh = wh[..., None]
        f0 = (1.0 - wo) * table[i0, j0] + wo * table[i1, j0]
        f1 = (1.0 - wo) * table[i0, j1] + wo * table[i1, j1]
        return (1.0 - wh) * f0 + wh * f1

    def excitation_at(self, omega: Array, heading: Array) -> CArray:
        """First-order excitation X(omega, heading) per unit amplitude, interpolated.

        Real and imaginary parts are interpolated linearly in omega (held at the end values
        outside the tabulated range) and linearly on the periodic heading grid.

        Parameters
        ----------
        omega : array_like
            Wave frequency. [rad/s]
        heading : array_like
            Relative wave heading (broadcast against omega). [rad]

        Returns
        -------
        (..., 6) complex array
            X, same convention as :attr:`excitation`. [N/m, N]
        """
        re = self._bilinear(self.excitation.real, omega, heading)
        im = self._bilinear(self.excitation.imag, omega, heading)
        return re + 1j * im

    def drift_at(self, omega: Array, heading: Array) -> Array:
        """Mean drift coefficient D(omega, heading), interpolated as :meth:`excitation_at`.

        Returns
        -------
        (..., 6) array
            D, mean load a^2 D in a regular wave of amplitude a. [N/m^2, N/m]
        """
        if self.drift is None:
            raise ValueError("this database has no mean drift coefficients")
        return self._bilinear(self.drift, omega, heading)

    def added_mass_at(self, omega: Array) -> Array:
        """Added mass A(omega), linear in omega.

        Below the first frequency it is interpolated towards A(0) = :attr:`added_mass_zero`
        when known (else held); above the last it is held at A(omega_max) (use
        :attr:`added_mass_inf` for the infinite-frequency limit).

        Parameters
        ----------
        omega : array_like
            [rad/s]

        Returns
        -------
        (..., 6, 6) array
            [kg, kg m, kg m^2]
        """
        w = np.asarray(omega, dtype=float)
        i0, i1, wt = self._omega_weights(w)
        wt = wt[..., None, None]
        a = (1.0 - wt) * self.added_mass[i0] + wt * self.added_mass[i1]
        if self.added_mass_zero is not None:
            f = np.clip(w / self.omega[0], 0.0, 1.0)[..., None, None]
            below = (w < self.omega[0])[..., None, None]
            a = np.where(below, (1.0 - f) * self.added_mass_zero + f * self.added_mass[0], a)
        return a

    def damping_at(self, omega: Array) -> Array:
        """Radiation damping B(omega), linear in omega, towards B(0) = 0 below the first
        frequency and held above the last. [kg/s, kg m/s, kg m^2/s]"""
        w = np.asarray(omega, dtype=float)
        i0, i1, wt = self._omega_weights(w)
        wt = wt[..., None, None]
        b = (1.0 - wt) * self.damping[i0] + wt * self.damping[i1]
        f = np.clip(w / self.omega[0], 0.0, 1.0)[..., None, None]
        return np.where((w < self.omega[0])[..., None, None], f * self.damping[0], b)


_DOF = ["surge", "sway", "heave", "roll", "pitch", "yaw"]


def to_dataset(db: HydroDatabase):
    """The database as an ``xarray.Dataset`` (the NetCDF schema of posmoor hydro files).

    Complex excitation is stored as ``excitation_re`` / ``excitation_im``; headings in radians.
    """
    import xarray as xr

    dims6 = ("dof_i", "dof_j")
    data = {
        "added_mass": (("omega",) + dims6, db.added_mass, {"units": "SI (kg, kg m, kg m2)"}),
        "damping": (("omega",) + dims6, db.damping, {"units": "SI (kg/s, kg m/s, kg m2/s)"}),
        "restoring": (dims6, db.restoring, {"units": "SI (N/m, N, N m)"}),
        "excitation_re": (("omega", "heading", "dof"), db.excitation.real, {"units": "N/m, N"}),
        "excitation_im": (("omega", "heading", "dof"), db.excitation.imag, {"units": "N/m, N"}),
    }
    if db.drift is not None:
        data["drift"] = (("omega", "heading", "dof"), db.drift, {"units": "N/m2, N/m"})
    if db.added_mass_zero is not None:
        data["added_mass_zero"] = (dims6, db.added_mass_zero, {})
    if db.added_mass_inf is not None:
        data["added_mass_inf"] = (dims6, db.added_mass_inf, {})
    if db.radiation is not None:
        from posmoor.hydro.radiation import to_variables

        data.update(to_variables(db.radiation))
    # NetCDF attributes hold numbers and strings only (h5netcdf refuses booleans).
    attrs = {
        k: (v if isinstance(v, int | float | str) and not isinstance(v, bool) else str(v))
        for k, v in db.attrs.items()
    }
    attrs.update(
        rho=db.rho,
        g=db.g,
        water_depth=float(db.water_depth) if np.isfinite(db.water_depth) else -1.0,
        displaced_volume=-1.0 if db.displaced_volume is None else float(db.displaced_volume),
        conventions="posmoor: body x fwd, y stbd, z down about CO; heading = relative "
        "propagation direction, clockwise, 0 following; X per unit amplitude, Re{X e^(i w t)}",
    )
    if db.radiation is not None:
        attrs["radiation_omega_min"], attrs["radiation_omega_max"] = db.radiation.omega_range
        for k, v in db.radiation.attrs.items():
            attrs[f"radiation_attr_{k}"] = v if isinstance(v, int | float | str) else str(v)
    return xr.Dataset(
        data,
        coords={
            "omega": ("omega", db.omega, {"units": "rad/s"}),
            "heading": ("heading", db.heading, {"units": "rad"}),
            "dof": _DOF,
            "dof_i": _DOF,
            "dof_j": _DOF,
        },
        attrs=attrs,
    )


def from_dataset(ds) -> HydroDatabase:
    """Inverse of :func:`to_dataset`."""
    a = dict(ds.attrs)
    depth = float(a.pop("water_depth", -1.0))
    vol = float(a.pop("displaced_volume", -1.0))
    rho = float(a.pop("rho", 1025.0))
    g = float(a.pop("g", 9.81))
    a.pop("conventions", None)
    from posmoor.hydro.radiation import from_dataset as radiation_from_dataset

    radiation = radiation_from_dataset(ds)
    a = {k: v for k, v in a.items() if not k.startswith("radiation_")}
    return HydroDatabase(
        omega=ds["omega"].values.astype(float),
        heading=ds["heading"].values.astype(float),
        added_mass=ds["added_mass"].values,
        damping=ds["damping"].values,
        restoring=ds["restoring"].values,
        excitation=ds["excitation_re"].values + 1j * ds["excitation_im"].values,
        drift=ds["drift"].values if "drift" in ds else None,
        added_mass_zero=ds["added_mass_zero"].values if "added_mass_zero" in ds else None,
        added_mass_inf=ds["added_mass_inf"].values if "added_mass_inf" in ds else None,
        rho=rho,
        g=g,
        water_depth=np.inf if depth < 0 else depth,
        displaced_volume=None if vol < 0 else vol,
        attrs=a,
        radiation=radiation,
    )


def save(db: HydroDatabase, path) -> None:
    """Write the database as NetCDF4 (h5netcdf engine)."""
    to_dataset(db).to_netcdf(path, engine="h5netcdf")


def load(path) -> HydroDatabase:
    """Read a database written by :func:`save`."""
    import xarray as xr

    from posmoor.errors import HydroFileError
    from posmoor.hydro.schema import check_dataset

    try:
        ds_cm = xr.open_dataset(path, engine="h5netcdf")
    except (OSError, ValueError) as err:
        raise HydroFileError(
            f"not a NetCDF-4 file ({type(err).__name__}: {err}); allowed: a posmoor "
            "hydrodynamic database",
            str(path),
        ) from None
    with ds_cm as ds:
        check_dataset(ds, str(path))
        return from_dataset(ds.load())
