"""Events of the supervisory layer: a mode switch or an alarm, with its reason and values."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Event:
    """One discrete event (a mode switch, an alarm, a reference exclusion).

    Attributes
    ----------
    time : float
        Simulation time of the event. [s]
    kind : str
        ``"mode-switch"``, ``"alarm"``, ``"exclude"``, ``"readmit"``, ``"override"``.
    source : str
        The component that raised it (``"supervisor"``, ``"line-break/tension"``, ...).
    message : str
        One sentence a user reads in a log: what happened and why.
    component : str or None
        The isolated component in user numbering (``"line 3"``, ``"thruster 5"``,
        ``"reference 1 (dgnss)"``), or the new mode for a switch.
    values : dict
        The triggering values (signal name -> value, statistic, threshold), SI units.
    """

    time: float
    kind: str
    source: str
    message: str
    component: str | None = None
    values: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        """Plain-JSON form (for ``summary.json`` and results attributes)."""
        return {
            "time": float(self.time),
            "kind": self.kind,
            "source": self.source,
            "message": self.message,
            "component": self.component,
            "values": {k: _plain(v) for k, v in self.values.items()},
        }


def _plain(v):
    try:
        return float(v)
    except (TypeError, ValueError):
        return str(v)
