# Design check of the default north-sea spread, passive mooring, in the stated 100-year storm
# (docs/design-check-north-sea.md). Results paths are relative to this file: produce them with
# the commands of that page. Used by `posmoor report` (and, for the check keys, `posmoor check`).
name: north-sea spread, 100-year storm (stated), passive mooring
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
uls: [runs/passive-intact-s1, runs/passive-intact-s2, runs/passive-intact-s3]
als:
  - [runs/passive-broken8-s1, runs/passive-broken8-s2]
model_test: {scale: 100}
