"""Physical constants and defaults (docs/conventions.md: SI units, full scale by default)."""

GRAVITY = 9.81  # [m/s^2]
RHO_SEA = 1025.0  # sea water [kg/m^3]
RHO_FRESH = 1000.0  # tank water, model scale [kg/m^3]
RHO_AIR = 1.226  # [kg/m^3]
DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
CONVENTIONS_HELP = (
    "Conventions: NED earth frame, body frame x forward / y starboard / z down, origin in the "
    "waterplane; eta=[x,y,z,phi,theta,psi], nu=[u,v,w,p,q,r]; SI units (keys ending _deg are in "
    "degrees); waves, wind and current are given by the direction they travel TOWARDS, degrees "
    "clockwise from North (a wave from the north has direction 180)."
)
