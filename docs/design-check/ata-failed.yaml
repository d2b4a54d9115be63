# Design check of the north-sea spread, thruster-assisted (ATA) with the thrusters in the loop
# (QP allocation, azimuth dynamics, saturation) and thruster 2 stopped (the worst single
# failure), stated 100-year storm (docs/design-check-north-sea.md); results relative to this file.
name: north-sea spread, 100-year storm (stated), thruster-assisted (ATA, QP allocation and thrusters, thruster 2 failed)
site: {name: northern North Sea (stated design basis), water_depth: 200.0}
layout: north-sea
storm:
  label: 100-year (stated)
  hs: 15.0
  tp: 16.0
  wind_speed: 38.0
  current_speed: 1.0
  direction_deg: 180.0
  duration: 10800.0
  source: >-
    Stated storm (the site model of issue 14 had not landed): JONSWAP Hs 15 m, Tp 16 s, gamma
    3.3, 1-hour mean wind 38 m/s at 10 m, current 1.0 m/s, all going to 180 deg (from the
    north, collinear, head sea), 3 hours; of the order of the northern North Sea 100-year
    values of NORSOK N-003 (check against the site's metocean report).
consequence_class: 2
design_life_years: 20
offset_limit: 40.0
uls: [runs/atf-intact-s1, runs/atf-intact-s2, runs/atf-intact-s3]
als:
  - [runs/atf-broken8-s1, runs/atf-broken8-s2]
model_test: {scale: 100}
# CyberRig I thrust towards North after the worst single failure (thruster 2), from
# `posmoor thrusters --json` (capability.worst_single_failure_N at 0 deg).
thruster_assistance: {notation: ATA, available_thrust: 3540000.0}
