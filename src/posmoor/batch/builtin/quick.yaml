# posmoor built-in plan 'quick': a handful of short cases to try batches in about a minute.
# Conventions: NED earth frame; SI units, keys ending _deg in degrees; waves, wind and current
# travel TOWARDS direction_deg, clockwise from North (180: a sea from the north).
name: quick
version: 1
description: >
  The default scenario (CyberRig I on the north-sea catenaries, passive mooring) for 120 s
  of simulated time, in two sea states, two wave directions and two seeds: 8 cases.
base: default
set:
  - duration=120          # [s] short: a try-out, not a design run
product:
  sea_state:              # grouped axis: each value sets several keys
    - {waves.hs: 3.0, waves.tp: 9.0}      # [m, s]
    - {waves.hs: 6.0, waves.tp: 11.0}     # [m, s]
  waves.direction_deg: [180.0, 225.0]     # [deg] going-to
  seed: [1, 2]
