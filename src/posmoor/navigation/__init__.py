"""posmoor.navigation: nonlinear passive observer (Fossen and Strand 1999), EKF, gyro rates."""

from posmoor.navigation.blocks import build_blocks, resolve_passive_gains
from posmoor.navigation.config import EkfConfig, ObserverConfig, RawGains
from posmoor.navigation.model import (
    ControlPlantModel,
    PassiveGains,
    PassivityError,
    check_passivity,
    passivity_report,
    tune_passive,
)
from posmoor.navigation.observers import ExtendedKalmanFilter, GyroRates, PassiveObserver

__all__ = [
    "ControlPlantModel",
    "EkfConfig",
    "ExtendedKalmanFilter",
    "GyroRates",
    "ObserverConfig",
    "PassiveGains",
    "PassiveObserver",
    "PassivityError",
    "RawGains",
    "build_blocks",
    "check_passivity",
    "passivity_report",
    "resolve_passive_gains",
    "tune_passive",
]
