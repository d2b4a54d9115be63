"""Azimuth thrusters: data, shaft dynamics with a local speed controller, and azimuth servo.

Shaft model of Smogeli et al. (2005) as stated in thesis eq. 2.28-2.29; Appendix D layout.

Modules: :mod:`.angles` (wrapping, forbidden sectors), :mod:`.data` (one thruster's data,
the CyberRig I set, Froude scaling), :mod:`.kernels` (compiled shaft and servo steps),
:mod:`.packed` (the bank step on one packed structref), :mod:`.bank` (the thruster bank).
Every public name stays importable from ``posmoor.thrusters.azimuth``.
"""

from posmoor.thrusters.azimuth.angles import TWO_PI, in_sector, wrap_pi
from posmoor.thrusters.azimuth.bank import BankOutput, ThrusterBank
from posmoor.thrusters.azimuth.data import (
    D_4MW,
    IS_4MW,
    KQ0_4MW,
    KT0_4MW,
    NMAX_4MW,
    PMAX_4MW,
    QMAX_4MW,
    ThrusterData,
    check_layout,
    cyberrig1_thrusters,
    propeller_power,
    scale_thruster_data,
)
from posmoor.thrusters.azimuth.kernels import slew_azimuths

__all__ = [
    "D_4MW",
    "IS_4MW",
    "KQ0_4MW",
    "KT0_4MW",
    "NMAX_4MW",
    "PMAX_4MW",
    "QMAX_4MW",
    "TWO_PI",
    "BankOutput",
    "ThrusterBank",
    "ThrusterData",
    "check_layout",
    "cyberrig1_thrusters",
    "in_sector",
    "propeller_power",
    "scale_thruster_data",
    "slew_azimuths",
    "wrap_pi",
]
