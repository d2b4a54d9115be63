# FLS of the default north-sea spread, passive mooring, over the scatter diagram of the
# north-sea site model (docs/design-check-north-sea.md). Results paths are relative to this
# file: produce them with the commands of that page. Every 1 m x 1 s bin of the site's scatter
# goes to the block of the lowest Hs at or above its own (posmoor.design.checks.assign_scatter).
name: north-sea spread, FLS over the north-sea site scatter, passive mooring
layout: north-sea
design_life_years: 20
fls:
  site: north-sea
  hs_step: 1.0
  tp_step: 1.0
  blocks:
    - {hs: 2.0, tp: 8.8, results: [runs/fls-hs2]}
    - {hs: 4.0, tp: 10.5, results: [runs/fls-hs4]}
    - {hs: 6.0, tp: 11.8, results: [runs/fls-hs6]}
    - {hs: 9.0, tp: 13.4, results: [runs/fls-hs9]}
    - {hs: 12.0, tp: 14.8, results: [runs/fls-hs12]}
    - {hs: 15.0, tp: 16.0, results: [runs/fls-hs15]}
