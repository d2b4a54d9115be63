"""posmoor.sensors: position references, rate gyros, wind sensor (tension sensors: interface)."""

from posmoor.sensors.config import (
    FaultWindow,
    GyroConfig,
    PositionSensorConfig,
    SensorsConfig,
    WindSensorConfig,
)
from posmoor.sensors.gyro import Gyro
from posmoor.sensors.position import PositionReference
from posmoor.sensors.wind import WindSensor

__all__ = [
    "FaultWindow",
    "Gyro",
    "GyroConfig",
    "PositionReference",
    "PositionSensorConfig",
    "SensorsConfig",
    "WindSensor",
    "WindSensorConfig",
]
