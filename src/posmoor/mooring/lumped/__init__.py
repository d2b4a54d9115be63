"""Dynamic lumped-mass mooring lines (thesis section 2.3.1, eq. 2.13-2.20; Hall & Goupee 2015).

N lines of n segments each (equal, or following a line composition), anchor node fixed,
fairlead node driven by the rig motion, compiled with Numba and sub-stepped inside the vessel
step. Frames: NED positions, seabed at
z = +water_depth. The peer is MoorDyn v2 (see ``posmoor.mooring.moordyn_peer``).

Modules: :mod:`.kernels` (compiled forces, advance, end forces, energy), :mod:`.packed` (the
same kernels on one packed structref), :mod:`.composed` (the kernels with per-element
properties and point loads, for multi-segment lines), :mod:`.stability` (RK2 step-size
estimate), :mod:`.lines` (the :class:`LumpedMassLines` class, ``from_catenary`` and
``from_compositions``). Every public name stays importable from
``posmoor.mooring.lumped``.
"""

from posmoor.mooring.lumped.kernels import (
    lumped_advance,
    lumped_end_forces,
    lumped_energy,
    lumped_forces,
)
from posmoor.mooring.lumped.lines import LumpedMassLines
from posmoor.mooring.lumped.stability import rk2_stable_dt

__all__ = [
    "LumpedMassLines",
    "lumped_advance",
    "lumped_end_forces",
    "lumped_energy",
    "lumped_forces",
    "rk2_stable_dt",
]
