"""Reader of WAMIT numeric output (.1, .3, .8/.9, .hst, .gdf) into a posmoor HydroDatabase.

Normalisations from the WAMIT User Manual (v6.3/v7, "Output files", numeric output); frame and
phase conversion to posmoor's conventions (conventions.md, hydro/database.py) done here, once.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from posmoor.hydro.database import HydroDatabase

Array = NDArray[np.float64]

# WAMIT axes: x forward, y to port, z up. posmoor (Fossen 2021): x forward, y starboard, z down.
# The change of frame is a rotation by pi about x, so y and z (and the rotations about them)
# change sign: sway, heave, pitch and yaw.
DOF_SIGN = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])

# Reflection in the body's x-z plane (y -> -y) in posmoor axes: a polar vector keeps x, z and
# flips y; an axial vector (moment) flips x and z and keeps y. Used to fill headings of a body
# that WAMIT solved with ISY = 1 for 0..180 deg only.
MIRROR_XZ = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])

# Length exponents k of the WAMIT normalisation A = Abar rho L^k (WAMIT manual, eq. of Sec.
# "Output files"): 3 translation-translation, 4 mixed, 5 rotation-rotation; B and C follow the
# same pattern with k - 1 for C (C = Cbar rho g L^k, k = 2, 3, 4).
_ROT = np.array([0, 0, 0, 1, 1, 1])
_K_AB = 3 + _ROT[:, None] + _ROT[None, :]
_K_C = 2 + _ROT[:, None] + _ROT[None, :]
# Excitation X = Xbar rho g A L^m (m = 2 forces, 3 moments); mean drift F = Fbar rho g A^2 L^m
# (m = 1 forces, 2 moments).
_M_X = 2 + _ROT
_M_D = 1 + _ROT


def _read_table(path: Path) -> list[list[float]]:
    """Whitespace table of numbers, one list per non-empty line (Fortran 'D' exponents allowed)."""
    rows = []
    with open(path) as f:
        for line in f:
            parts = line.replace("D", "E").replace("d", "e").split()
            if parts:
                rows.append([float(p) for p in parts])
    return rows


def _to_omega(per: np.ndarray, iperio: int) -> np.ndarray:
    """WAMIT's first column as radian frequency. [rad/s]"""
    if iperio == 1:  # period [s]
        return 2.0 * np.pi / per
    if iperio == 2:  # radian frequency [rad/s]
        return per.copy()
    raise ValueError(f"iperio={iperio}: only 1 (period) and 2 (radian frequency) are supported")


def read_gdf_header(path: str | Path) -> dict:
    """ULEN, GRAV and the symmetry flags ISX, ISY from a WAMIT geometric data file header.

    Parameters
    ----------
    path : str or Path
        The ``.gdf`` file.

    Returns
    -------
    dict
        ``ulen`` [m], ``g`` [m/s^2], ``isx``, ``isy`` (1 if the body is symmetric about the
        plane x = 0, respectively y = 0), ``title``.
    """
    with open(path) as f:
        title = f.readline().strip()
        ulen, grav = (float(v) for v in f.readline().split()[:2])
        isx, isy = (int(float(v)) for v in f.readline().split()[:2])
    return {"ulen": ulen, "g": grav, "isx": isx, "isy": isy, "title": title}


def _heading_key(deg: float) -> float:
    # WAMIT prints headings with 7 significant digits; round so that equal headings compare equal.
    return round(float(deg), 4)


def _map_heading(beta_wamit_deg: float) -> float:
    """posmoor relative heading [deg] of a WAMIT heading: beta_p = -beta_w mod 360.

    WAMIT's beta is the propagation direction measured from +x towards +y (port); posmoor
    measures it towards starboard, so the angle changes sign.
    """
    return _heading_key((-beta_wamit_deg) % 360.0) % 360.0


def _collect_headings(
    values: dict[float, np.ndarray], mirror: bool, label: str, attrs: dict
) -> tuple[np.ndarray, np.ndarray]:
    """Sort posmoor headings [deg] -> arrays; optionally add x-z mirrored headings.

    values maps posmoor heading [deg] to an (nw, 6) array (already in posmoor axes).
    """
    if mirror:
        for h in list(values):
            hm = _heading_key((360.0 - h) % 360.0) % 360.0
            if hm not in values:
                # x-z symmetry: the load in a wave at -beta is the reflection of that at beta.
                values[hm] = values[h] * MIRROR_XZ
        # Strings, not bools: NetCDF attributes cannot hold booleans (database.save).
        attrs[f"{label}_mirrored"] = "headings filled by x-z reflection"
    keys = np.array(sorted(values))
    return keys, np.stack([values[h] for h in keys], axis=1)


def _parse_1(path: Path, iperio: int, rho: float, ulen: float):
    rows = _read_table(path)
    per = np.array([r[0] for r in rows])
    finite = per > 0
    # PER = -1 is omega = 0, PER = 0 is omega = infinity (WAMIT manual, "zero and infinite
    # periods"): these rows carry no damping and must stay out of the finite-frequency arrays.
    omega = np.unique(_to_omega(per[finite], iperio))
    nw = omega.size
    abar = np.zeros((nw, 6, 6))
    bbar = np.zeros((nw, 6, 6))
    a0 = np.zeros((6, 6))
    ainf = np.zeros((6, 6))
    have0 = have_inf = False
    for r, p in zip(rows, per, strict=True):
        i, j = int(r[1]) - 1, int(r[2]) - 1
        if p < 0:
            a0[i, j] = r[3]
            have0 = True
        elif p == 0:
            ainf[i, j] = r[3]
            have_inf = True
        else:
            w = float(_to_omega(np.array([p]), iperio)[0])
            n = int(np.argmin(np.abs(omega - w)))
            abar[n, i, j] = r[3]
            bbar[n, i, j] = r[4]
    scale = rho * ulen**_K_AB
    s2 = np.outer(DOF_SIGN, DOF_SIGN)
    a = abar * scale * s2  # A = Abar rho L^k, then A_ij s_i s_j
    b = bbar * scale * s2 * omega[:, None, None]  # B = Bbar rho omega L^k
    return (
        omega,
        a,
        b,
        a0 * scale * s2 if have0 else None,
        ainf * scale * s2 if have_inf else None,
    )


def _parse_vector_file(
    path: Path,
    iperio: int,
    factor: np.ndarray,
    complex_values: bool,
    two_headings: bool,
    attrs: dict,
    label: str,
) -> tuple[dict[float, np.ndarray], np.ndarray, int]:
    """Parse .3 (excitation) or .8/.9 (drift) into {posmoor heading deg: (nw, 6) array}.

    Returns the mapping (posmoor axes, dimensional), the file's own sorted frequencies and its
    number of raw (WAMIT) headings.
    """
    rows = _read_table(path)
    per = np.array([r[0] for r in rows])
    w_file = np.unique(_to_omega(per[per > 0], iperio))
    col_mode = 3 if two_headings else 2
    raw: dict[float, np.ndarray] = {}
    dtype = complex if complex_values else float
    for r, p in zip(rows, per, strict=True):
        if p <= 0:
            continue
        mode = int(r[col_mode])
        if mode < 1:
            # .9 modes -4..-6: the pressure-integration moments resolved in the body-fixed
            # (moving) axes; posmoor, like MSS, uses modes 4..6 about the fixed reference axes.
            continue
        if two_headings and abs(r[1] - r[2]) > 1e-6:
            continue  # bidirectional pair (beta1 != beta2): not a mean drift in one wave
        bw = _heading_key(r[1])
        if bw not in raw:
            raw[bw] = np.full((w_file.size, 6), np.nan, dtype=dtype)
        n = int(np.argmin(np.abs(w_file - _to_omega(np.array([p]), iperio)[0])))
        re, im = r[col_mode + 3], r[col_mode + 4]
        raw[bw][n, mode - 1] = complex(re, im) if complex_values else re
    vals: dict[float, np.ndarray] = {}
    maxdiff = 0.0
    for bw, v in raw.items():
        # Modes WAMIT did not write (e.g. .8 has surge, sway, yaw only) are zero, not missing.
        v[np.isnan(v)] = 0.0
        v = v * (factor * DOF_SIGN)
        h = _map_heading(bw)
        if h in vals:
            # WAMIT -180 and +180 deg are the same wave; keep one, record how well they agree.
            scale = max(np.max(np.abs(vals[h])), 1e-300)
            maxdiff = max(maxdiff, float(np.max(np.abs(vals[h] - v)) / scale))
            continue
        vals[h] = v
    if maxdiff > 0.0:
        attrs[f"{label}_duplicate_heading_maxdiff"] = maxdiff
    return vals, w_file, len(raw)


def read_wamit(
    stem_or_dir: str | Path,
    rho: float = 1025.0,
    g: float = 9.81,
    ulen: float | None = None,
    drift: Literal["pressure", "momentum"] | None = "pressure",
    restoring_gravity: tuple[float, float] | None = None,
    mirror: bool | None = None,
    iperio: int = 1,
    water_depth: float = np.inf,
) -> HydroDatabase:
    """Read WAMIT output files into a dimensional :class:`HydroDatabase` in posmoor's frame.

    Parameters
    ----------
    stem_or_dir : str or Path
        Path without extension (``.../semisub``), or a directory holding exactly one ``*.1``.
    rho : float
        Water density used to dimensionalise. [kg/m^3]
    g : float
        Gravity used to dimensionalise. [m/s^2]
    ulen : float or None
        WAMIT length scale L. [m] ``None`` reads ULEN from the ``.gdf`` header, else 1.
    drift : {"pressure", "momentum"} or None
        Preferred mean-drift source: ``.9`` (pressure integration, all 6 modes) or ``.8``
        (momentum conservation, surge, sway, yaw only). If the preferred file is absent the
        other is used; ``attrs["drift_source"]`` says which. ``None`` skips the drift.
    restoring_gravity : (mass, z_g) or None
        Adds the gravity term m g z_G to C44 and C55 (``mass`` [kg]; ``z_g`` [m], the centre of
        gravity below CO, posmoor z down, so a centre of gravity above the waterline is
        negative and softens roll and pitch). Only for a ``.hst`` written without it (WAMIT run
        with the centre of gravity at the origin, as the IEA-15 VolturnUS-S files).
    mirror : bool or None
        Fill missing headings by reflection in the x-z plane (the load at -beta is the mirror
        image of that at beta). ``None``: do it when the ``.gdf`` says ISY = 1.
    iperio : int
        WAMIT's IPERIO: 1 if the first column is the period [s], 2 if radian frequency.
        The zero/infinite-frequency rows are recognised by the PER = -1 / 0 markers; this is
        checked on IPERIO = 1 files only.
    water_depth : float
        [m] stored in the database; WAMIT's numeric files do not carry it.

    Returns
    -------
    HydroDatabase
        Frequencies ascending; headings ascending in [0, 2 pi).

    Notes
    -----
    Dimensionalisation (WAMIT User Manual, numeric output files), L = ULEN:
    A = Abar rho L^k, B = Bbar rho omega L^k (k = 3, 4, 5), C = Cbar rho g L^k (k = 2, 3, 4),
    X = Xbar rho g A L^m (m = 2, 3), mean drift F = Fbar rho g A^2 L^m (m = 1, 2).

    Frame: WAMIT has z up and y to port; posmoor z down and y starboard. With the DOF sign
    vector s = [1, -1, -1, 1, -1, -1] matrices become A_ij s_i s_j and vectors X_i s_i.
    WAMIT's heading beta_w is measured from +x towards +y (port); posmoor's towards starboard,
    so beta = -beta_w mod 2 pi (WAMIT +-180 deg both map to pi; one copy is kept and the relative
    difference of the two is recorded in ``attrs["excitation_duplicate_heading_maxdiff"]``).

    Phase: WAMIT writes complex amplitudes for the time dependence Re{X e^{i omega t}} with the
    incident elevation at the origin Re{A e^{i omega t}}, A real; its phase is a lead. For
    zeta = a cos(omega t + eps) = Re{a e^{i(omega t + eps)}} the load is Re{a X e^{i(omega t +
    eps)}}: exactly posmoor's definition, so X is taken as Re + i Im with no conjugation. The
    wave phase at a point also agrees, since x cos beta_w + y_w sin beta_w = x cos beta +
    y sin beta when y = -y_w and beta = -beta_w.

    The reader assumes the WAMIT body origin (XBODY) is at CO, in the waterplane; it does not
    move the reference point. .9 modes -4..-6 (moments in body-fixed axes) are not used.
    """
    p = Path(stem_or_dir)
    if p.is_dir():
        ones = sorted(p.glob("*.1"))
        if len(ones) != 1:
            raise ValueError(f"{p}: expected exactly one *.1 file, found {len(ones)}")
        stem = ones[0].with_suffix("")
    else:
        stem = p
    f1, f3, fhst = (stem.with_suffix(s) for s in (".1", ".3", ".hst"))
    fgdf = stem.with_suffix(".gdf")
    attrs: dict = {"program": "WAMIT", "source": str(stem), "files": []}

    gdf = read_gdf_header(fgdf) if fgdf.exists() else None
    if ulen is None:
        ulen = gdf["ulen"] if gdf else 1.0
        attrs["ulen_source"] = "gdf" if gdf else "default 1 (no .gdf)"
    if mirror is None:
        mirror = bool(gdf and gdf["isy"] == 1)
    attrs["ulen"] = ulen

    omega, a, b, a0, ainf = _parse_1(f1, iperio, rho, ulen)
    attrs["files"].append(f1.name)

    vals3, w3, nh3 = _parse_vector_file(
        f3, iperio, rho * g * ulen**_M_X, True, False, attrs, "excitation"
    )
    if w3.size != omega.size or not np.allclose(w3, omega, rtol=1e-9):
        raise ValueError(f"{f3.name}: frequencies differ from {f1.name}")
    attrs["files"].append(f3.name)
    attrs["n_headings_source"] = nh3
    heading_deg, excitation = _collect_headings(vals3, mirror, "excitation", attrs)

    drift_arr = None
    if drift is not None:
        order = [".9", ".8"] if drift == "pressure" else [".8", ".9"]
        fd = next((stem.with_suffix(s) for s in order if stem.with_suffix(s).exists()), None)
        if fd is not None:
            valsd, wd, _ = _parse_vector_file(
                fd, iperio, rho * g * ulen**_M_D, False, True, attrs, "drift"
            )
            hd, darr = _collect_headings(valsd, mirror, "drift", attrs)
            if not np.array_equal(hd, heading_deg):
                raise ValueError(f"{fd.name}: headings differ from {f3.name}")
            if wd.size != omega.size or not np.allclose(wd, omega, rtol=1e-9):
                # Drift often comes at fewer frequencies: interpolate onto the .1 grid.
                darr = np.stack(
                    [
                        [np.interp(omega, wd, darr[:, j, i]) for i in range(6)]
                        for j in range(darr.shape[1])
                    ]
                ).transpose(2, 0, 1)
                attrs["drift_interpolated"] = "drift interpolated onto the .1 frequencies"
            drift_arr = darr
            attrs["drift_source"] = {".9": "pressure (.9)", ".8": "momentum (.8)"}[fd.suffix]
            attrs["files"].append(fd.name)

    chst = np.zeros((6, 6))
    for r in _read_table(fhst):
        chst[int(r[0]) - 1, int(r[1]) - 1] = r[2]
    c = chst * rho * g * ulen**_K_C * np.outer(DOF_SIGN, DOF_SIGN)
    attrs["files"].append(fhst.name)
    if restoring_gravity is not None:
        mass, z_g = restoring_gravity
        # Fossen 2021 eq. 4.29 / WAMIT C44 = rho g (...) - m g z_g,up; posmoor z down: + m g z_G.
        c[3, 3] += mass * g * z_g
        c[4, 4] += mass * g * z_g
        attrs["restoring_gravity"] = f"mass={mass} kg, z_g={z_g} m (posmoor z down)"

    # Volume from C33 is not exact (waterplane only); WAMIT writes the volume in .out only.
    attrs["files"] = ", ".join(attrs["files"])
    return HydroDatabase(
        omega=omega,
        heading=np.deg2rad(heading_deg),
        added_mass=a,
        damping=b,
        restoring=c,
        excitation=excitation,
        drift=drift_arr,
        added_mass_zero=a0,
        added_mass_inf=ainf,
        rho=rho,
        g=g,
        water_depth=water_depth,
        attrs=attrs,
    )


def read_frc(path: str | Path) -> dict:
    """Mass, external damping and external stiffness matrices of a WAMIT ``.frc`` (alternative
    form 2: IMASS, EXDAMP, EXSTIF each 1 followed by a 6 x 6 matrix), in posmoor axes.

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    dict
        ``mass``, ``damping``, ``stiffness``: (6, 6) arrays about the WAMIT origin (CO),
        converted with the DOF signs s_i s_j [SI, dimensional as WAMIT reads them];
        ``rho`` [kg/m^3]; ``xcg`` (3,) [m, posmoor axes].
    """
    with open(path) as f:
        lines = [ln.split() for ln in f.read().splitlines()[1:] if ln.split()]
    rho = float(lines[1][0])
    xcg = np.array([float(v) for v in lines[2][:3]]) * DOF_SIGN[:3]
    k = 3
    out: dict = {"rho": rho, "xcg": xcg}
    s2 = np.outer(DOF_SIGN, DOF_SIGN)
    for name in ("mass", "damping", "stiffness"):
        flag = int(float(lines[k][0]))
        k += 1
        if flag == 1:
            m = np.array([[float(v) for v in lines[k + r][:6]] for r in range(6)])
            k += 6
            out[name] = m * s2
        else:
            out[name] = np.zeros((6, 6))
    return out
