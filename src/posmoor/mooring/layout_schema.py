"""The schema of a mooring-layout file (and its inline line type): every key, unit and range.

Layout files are validated like scenarios (issue 11): unknown keys refused with "did you
mean", strict types, one message per problem naming the field. The built-in layouts
(``posmoor/mooring/data/*.yaml``) follow the same schema.
"""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

from posmoor.mooring.system import MooringError
from posmoor.validation import validate_model

__all__ = [
    "CompositionSpec",
    "FairleadCorners",
    "LayoutFile",
    "LineTypeSpec",
    "PointLoadSpec",
    "SegmentSpec",
    "validate_layout",
]

_CFG = ConfigDict(extra="forbid", allow_inf_nan=False)

Azimuth = Annotated[float, Field(ge=-360.0, le=360.0)]
Positive = Annotated[float, Field(gt=0.0, le=1e5)]
Tension = Annotated[float, Field(gt=0.0, le=1e9)]


class LineTypeSpec(BaseModel):
    """A catalogue line type (mooring/line_types.py), sized by its nominal diameter."""

    model_config = _CFG

    kind: Literal[
        "studless_chain", "studlink_chain", "spiral_strand_wire", "six_strand_wire", "polyester"
    ] = Field(description="Catalogue line type")
    d: float = Field(ge=0.005, le=0.3, description="Nominal diameter [m], in [0.005, 0.3]")
    grade: Literal["R3", "R3S", "R4", "R4S", "R5"] | None = Field(
        None, description="Chain grade (chains only) [-]; null: R4"
    )
    seabed_friction: float | None = Field(
        None, ge=0.0, le=10.0, description="Seabed friction coefficient [-]; null: catalogue"
    )

    @model_validator(mode="after")
    def _check(self) -> LineTypeSpec:
        if self.grade is not None and not self.kind.endswith("chain"):
            raise ValueError(
                f"line_type.grade = {self.grade!r}: a grade applies to chains only; "
                f"allowed: null for {self.kind}"
            )
        return self


class SegmentSpec(LineTypeSpec):
    """One segment of a line composition: a catalogue line type and its length (issue 15)."""

    length: float = Field(gt=0.0, le=1e5, description="Unstretched segment length [m]")


class PointLoadSpec(BaseModel):
    """A clump weight or buoy at the joint above segment ``after_segment`` (from the anchor)."""

    model_config = _CFG

    after_segment: int = Field(ge=1, le=100, description="Joint at the top of this segment [-]")
    mass: float = Field(0.0, ge=0.0, le=1e7, description="Mass in air [kg]")
    volume: float = Field(0.0, ge=0.0, le=1e5, description="Displaced volume [m^3]")
    name: str = Field("", description="Label (clump, buoy)")


class CompositionSpec(BaseModel):
    """Segments from the anchor to the fairlead, point loads at the joints (issue 15)."""

    model_config = _CFG

    segments: list[SegmentSpec] = Field(min_length=1, max_length=100, description="Segments")
    point_loads: list[PointLoadSpec] = Field(default_factory=list, description="Point loads")

    @model_validator(mode="after")
    def _check(self) -> CompositionSpec:
        n = len(self.segments)
        for p in self.point_loads:
            if not 1 <= p.after_segment <= n - 1:
                raise ValueError(
                    f"line_composition.point_loads.after_segment = {p.after_segment}: allowed: "
                    f"an interior joint 1..{n - 1}"
                )
        return self


class FairleadCorners(BaseModel):
    """Fairleads at the hull's column corners (+-half_x, +-half_y)."""

    model_config = _CFG

    half_x: float = Field(gt=0.0, le=1000.0, description="Half length to the corners [m]")
    half_y: float = Field(gt=0.0, le=1000.0, description="Half breadth to the corners [m]")


class LayoutFile(BaseModel):
    """A spread-mooring layout file (SI units; azimuths clockwise from the rig's x-axis)."""

    model_config = _CFG

    name: str = Field("layout", description="Layout name")
    description: str = Field("", description="Free text")
    depth: float = Field(gt=0.0, le=12000.0, description="Water depth at the anchors [m]")
    azimuths_deg: list[Azimuth] = Field(
        min_length=1, max_length=100, description="Line azimuths from the rig's x-axis [deg]"
    )
    anchor_radius: float = Field(
        gt=0.0, le=1e5, description="Horizontal distance of the anchors from CO [m]"
    )
    line_type: LineTypeSpec | None = Field(None, description="Line type of every line")
    line_composition: CompositionSpec | None = Field(
        None, description="Segments of every line, instead of line_type and length (issue 15)"
    )
    length: Positive | list[Positive] | None = Field(
        None, description="Unstretched line length, one or one per line [m]"
    )
    pretension: Tension | list[Tension] | None = Field(
        None, description="Fairlead tension at rest, one or one per line [N]"
    )
    fairleads_body: list[list[float]] | None = Field(
        None, description="Fairlead positions in the body frame, one [x, y, z] per line [m]"
    )
    fairlead_corners: FairleadCorners | None = Field(
        None, description="Fairleads at the column corners (with fairlead_z)"
    )
    fairlead_z: float | None = Field(
        None, ge=-50.0, le=500.0, description="Fairlead depth below the waterline, z down [m]"
    )
    hull_half: list[Annotated[float, Field(gt=0.0, le=1000.0)]] | None = Field(
        None,
        min_length=2,
        max_length=2,
        description="Half length and breadth of the hull plan; fairleads must lie inside [m]",
    )

    @model_validator(mode="after")
    def _check(self) -> LayoutFile:
        n = len(self.azimuths_deg)
        if (self.line_type is None) == (self.line_composition is None):
            raise ValueError("line_type / line_composition: give exactly one of them")
        if self.line_composition is not None:
            if self.length is not None or self.pretension is not None:
                raise ValueError(
                    "length / pretension: a line_composition carries its segment lengths; "
                    "allowed: neither"
                )
        elif (self.length is None) == (self.pretension is None):
            raise ValueError("length / pretension: give exactly one of them")
        for key in ("length", "pretension"):
            v = getattr(self, key)
            if isinstance(v, list) and len(v) != n:
                raise ValueError(
                    f"{key}: {len(v)} values for {n} lines (azimuths_deg); allowed: one, or "
                    f"one per line"
                )
        if self.fairleads_body is not None:
            if self.fairlead_corners is not None:
                raise ValueError("fairleads_body / fairlead_corners: give one of them, not both")
            if len(self.fairleads_body) != n or any(len(r) != 3 for r in self.fairleads_body):
                raise ValueError(
                    f"fairleads_body: {len(self.fairleads_body)} rows for {n} lines; allowed: "
                    "one [x, y, z] row per line [m]"
                )
        elif self.fairlead_corners is None:
            raise ValueError("fairleads_body / fairlead_corners: give one of them")
        elif self.fairlead_z is None:
            raise ValueError("fairlead_z: required with fairlead_corners (depth below waterline)")
        zs = (
            [r[2] for r in self.fairleads_body]
            if self.fairleads_body is not None
            else [self.fairlead_z]
        )
        if max(zs) >= self.depth:
            raise ValueError(
                f"depth = {self.depth} m: the fairleads ({max(zs)} m below the waterline) must "
                "lie above the seabed; allowed: depth > fairlead z"
            )
        return self


def validate_layout(data: Any, source: str) -> dict[str, Any]:
    """Validate a layout mapping; the mapping back, with defaults, for the layout builder.

    Raises
    ------
    MooringError
        Every problem, each naming its key, value and rule.
    """
    model = validate_model(LayoutFile, data, f"layout {source}", MooringError)
    out = model.model_dump(exclude_none=True)
    if model.line_type is not None:
        out["line_type"] = model.line_type.model_dump(exclude_none=True)
    if model.line_composition is not None:
        out["line_composition"] = model.line_composition.model_dump(exclude_none=True)
    if model.hull_half is None and "hull_half" in (data or {}):
        out["hull_half"] = None  # an explicit null: no hull check
    return out
