"""posmoor.hil: hardware in the loop. The position reference out as NMEA 0183 over UDP (GGA,
HDT, $PASHR), thruster commands in from an external controller (UDP/JSON) behind a watchdog,
and the wall-clock pacing of the run (docs/hil-and-fmu.md)."""

from posmoor.hil.config import CommandConfig, HilConfig, NmeaConfig

__all__ = ["CommandConfig", "HilConfig", "NmeaConfig"]
