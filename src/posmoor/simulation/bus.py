"""Former home of the bus protocol; the declarations now live in the leaf :mod:`posmoor.signals`
and the seeding in :mod:`posmoor.seeding`. Kept so that ``posmoor.simulation.bus.Signal`` and
friends still import."""

from __future__ import annotations

from posmoor.seeding import rng_for
from posmoor.signals import Block, Bus, Port, Signal

__all__ = ["Block", "Bus", "Port", "Signal", "rng_for"]
