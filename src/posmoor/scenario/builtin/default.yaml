# posmoor default scenario: CyberRig I at full scale in a North Sea storm.
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
name: default
description: >
  CyberRig I (calibrated, full scale) on the north-sea spread of eight catenary chain lines
  (quasi-static); JONSWAP Hs 5 m, omega_p 0.8 rad/s (thesis section 2.2.1, errata 5),
  head sea from the north, wind 15 m/s and current 0.5 m/s from the same side; 3 hours.
vessel: cyberrig1
scale: 1.0
water_density: 1025.0
air_density: 1.226
water_depth: 200.0
duration: 10800.0        # [s]
dt: 0.2                  # [s] RK4 step
seed: 1
waves:
  spectrum: jonswap
  hs: 5.0                # [m]
  tp: 7.854              # [s] = 2 pi / 0.8 rad/s
  gamma: 3.3
  direction_deg: 180.0   # travelling south: from the north, a head sea for heading 0
  spreading_s: null
  n_components: 256
  first_order: true
  second_order: true
wind:
  speed: 15.0            # [m/s] 1-hour mean at 10 m
  direction_deg: 190.0
  gusts: true
current:
  speed: 0.5             # [m/s]
  direction_deg: 200.0
mooring:
  type: quasi-static       # elastic catenaries at every RK4 stage
  layout: north-sea        # 8 x 84 mm R4 chain, 1365 m, 200 m water (posmoor mooring north-sea)
  # the thesis's linear slot instead:
  #   {type: linear, natural_periods: {surge: 166.4, sway: 157.6, yaw: 139.2}}
# initial: none given, so the run starts at rest at the static equilibrium under the mean
# loads (initial.mode, scenario reference); ramp: the dynamic loads come in over one period
# of the slowest moored mode
output:
  interval: 0.4          # [s]
  checkpoint_interval: 1800.0
