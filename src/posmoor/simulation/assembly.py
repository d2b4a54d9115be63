"""Block assembly: a scenario's blocks from the builders each package offers, then wired.

Every block package offers ``scenario_blocks(scenario, plant) -> list`` (the blocks its
section of the scenario asks for, dependencies given at build time: vessel, mooring system,
thrusters, sea state) and ``PROVIDES`` (signal -> what in a scenario switches its producer
on, for the message of a missing producer). :func:`assemble` runs them in the order of
thesis Fig. 3.1 and hands the list to :func:`posmoor.signals.wire`.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from posmoor.control import blocks as control_blocks
from posmoor.errors import ScenarioError
from posmoor.guidance import blocks as guidance_blocks
from posmoor.mooring import dynamic_block
from posmoor.navigation import blocks as navigation_blocks
from posmoor.signals import Wiring, WiringError, wire
from posmoor.simulation.plant import PLANT_INPUTS, Plant, plant_signals
from posmoor.thrusters import blocks as thruster_blocks

if TYPE_CHECKING:
    from posmoor.scenario.models import Scenario

#: The builders, in the order of thesis Fig. 3.1: the dynamic lines first (their force at the
#: step's start is known before any controller runs), then sensors -> navigation -> guidance
#: -> control -> allocation -> thrusters.
BUILDERS: tuple = (
    dynamic_block,
    navigation_blocks,
    guidance_blocks,
    control_blocks,
    thruster_blocks,
)


def providers() -> dict[str, str]:
    """Signal name -> what in a scenario produces it (merged from every builder package)."""
    out: dict[str, str] = {}
    for pkg in BUILDERS:
        out.update(getattr(pkg, "PROVIDES", {}))
    return out


def scenario_blocks(
    scenario: Scenario, plant: Plant, extra: Sequence = (), control_system: bool = True
) -> list:
    """The blocks a scenario asks for, with ``extra`` (a caller's own blocks) after the
    dynamic lines and before the control system (``control_system=False``: the caller's
    blocks replace it). Configuration errors that need the plant (a thruster that does not
    exist, ...) become a :class:`ScenarioError`."""
    builders = BUILDERS if control_system else BUILDERS[:1]
    try:
        built = [pkg.scenario_blocks(scenario, plant) for pkg in builders]
    except ValueError as err:
        if isinstance(err, ScenarioError):
            raise
        raise ScenarioError([str(err)], scenario.name) from None
    return built[0] + list(extra) + [b for group in built[1:] for b in group]


def assemble(
    scenario: Scenario,
    plant: Plant,
    extra: Sequence = (),
    check: Callable[[list], None] | None = None,
    control_system: bool = True,
) -> Wiring:
    """Build and wire the scenario's blocks; refuses a bad diagram before t = 0.

    ``check(blocks)`` runs on the list before the wiring (the engine checks sample times).

    Raises
    ------
    ScenarioError
        The wiring's problems (one per line: block, signal, what could provide it).
    """
    blocks = scenario_blocks(scenario, plant, extra, control_system)
    if check is not None:
        check(blocks)
    try:
        return wire(blocks, plant_signals(plant), PLANT_INPUTS, providers())
    except WiringError as err:
        raise ScenarioError(str(err).split("\n"), scenario.name) from None
