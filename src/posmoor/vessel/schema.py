"""The schema of a vessel file: every top-level key with its unit and range (issue 11).

The 6x6 matrices keep their own reader (:func:`posmoor.vessel.io.parse_matrix`: full lists or
``diag``/``offdiag``); this schema checks the keys around them, so unknown keys get a "did you
mean" and booleans never pass for numbers.
"""

from __future__ import annotations

from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field

from posmoor.errors import VesselError
from posmoor.validation import validate_model

__all__ = ["VesselFile", "WindSpec", "validate_vessel"]

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False)


class _Model(BaseModel):
    model_config = _CFG


class WindSpec(_Model):
    """Projected wind areas and the coefficient table (thesis eq. 2.11)."""

    frontal_area: float = Field(ge=0.0, le=1e6, description="Frontal projected area [m^2]")
    lateral_area: float = Field(ge=0.0, le=1e6, description="Lateral projected area [m^2]")
    frontal_height: float = Field(
        ge=-1e3, le=1e3, description="Height of the frontal area's centre above CO [m]"
    )
    lateral_height: float = Field(
        ge=-1e3, le=1e3, description="Height of the lateral area's centre above CO [m]"
    )
    length_overall: float = Field(ge=0.0, le=1e4, description="Length overall [m]")
    coefficients: str = Field("semisub-default", description="Coefficient table name or path")


class Matrices(_Model):
    """The 6x6 matrices about CO (each a 6x6 list or ``{diag, offdiag}``)."""

    M_RB: Any = Field(description="Rigid-body mass matrix [kg, kg m, kg m^2]")
    M_A: Any = Field(description="Added mass (low-frequency) [kg, kg m, kg m^2]")
    D_L: Any = Field(description="Linear damping [N s/m, N m s/rad]")
    D_Q: Any = Field(None, description="Quadratic damping [N s^2/m^2, N m s^2/rad^2]; null: 0")
    G: Any = Field(description="Hydrostatic restoring [N/m, N, N m/rad]")


class VesselFile(_Model):
    """A vessel file (SI, body frame about CO; conventions.md)."""

    name: str = Field(description="Vessel name")
    description: str = Field("", description="Free text")
    scale: float = Field(1.0, ge=1.0, le=1000.0, description="Froude lambda (1: full scale) [-]")
    rho: float = Field(
        1025.0, gt=900.0, le=1100.0, description="Water density of the matrices [kg/m^3]"
    )
    mass: float = Field(gt=0.0, le=1e10, description="Mass [kg]")
    r_g: Annotated[list[float], Field(min_length=3, max_length=3)] = Field(
        [0.0, 0.0, 0.0], description="Centre of gravity from CO, body axes [m]"
    )
    draught: float = Field(0.0, ge=0.0, le=200.0, description="Draught [m]")
    hydro: str | None = Field(
        None, description="Hydrodynamic database name or path (relative to this file); null"
    )
    matrices: Matrices = Field(description="The 6x6 matrices")
    wind: WindSpec | None = Field(None, description="Wind areas; null: no wind loads")
    allow_unphysical: bool = Field(
        False, description="Accept negative damping or added-mass diagonals (energy-feeding)"
    )
    extras: dict[str, Any] = Field(default_factory=dict, description="Thrusters and other data")
    source: dict[str, Any] = Field(
        default_factory=dict, description="Where each number came from (provenance)"
    )


def validate_vessel(data: Any, where: str) -> VesselFile:
    """Validate the keys of a vessel mapping (matrices are parsed by the reader).

    Raises
    ------
    VesselError
        Every problem, naming the key, its value and the rule.
    """
    return validate_model(VesselFile, data, where, VesselError)
