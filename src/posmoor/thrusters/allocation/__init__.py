"""Thrust allocation: configuration matrix T(alpha) (thesis eq. 2.30-2.31), a weighted
pseudo-inverse on fixed angles, and a QP for rotatable azimuths (extended-thrust form).

Modules: :mod:`.matrices` (T(alpha), T_e, DOF sets), :mod:`.common` (result, failure book,
demand helpers), :mod:`.pseudo_inverse`, :mod:`.kernels` (compiled QP set-up and unpacking,
quadprog's routine called from compiled code), :mod:`.packed` (the compiled QP call on one
packed structref), :mod:`.qp` (the QP allocator). Every public name stays importable from
``posmoor.thrusters.allocation``.
"""

from posmoor.thrusters.allocation.common import AllocationResult, FailureMode
from posmoor.thrusters.allocation.kernels import _QPGEN2
from posmoor.thrusters.allocation.matrices import (
    DOFS_3,
    DOFS_5,
    configuration_matrix,
    extended_configuration_matrix,
)
from posmoor.thrusters.allocation.pseudo_inverse import PseudoInverseAllocator
from posmoor.thrusters.allocation.qp import QPAllocator

__all__ = [
    "DOFS_3",
    "DOFS_5",
    "_QPGEN2",
    "AllocationResult",
    "FailureMode",
    "PseudoInverseAllocator",
    "QPAllocator",
    "configuration_matrix",
    "extended_configuration_matrix",
]
