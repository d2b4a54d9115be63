# Chain-polyester-chain variant of the north-sea spread (issue 15) with a 30 t clump weight at
# the ground-chain/polyester joint, which keeps the polyester clear of the seabed. Pretension
# about 1.07 MN. Segments from the anchor to the fairlead; SI units.
name: north-sea-cpc
description: >-
  8 chain-polyester-chain lines (992 m 84 mm R4 studless chain, 300 m 160 mm polyester with
  its load-strain curve, 70 m 84 mm R4 chain; 30 t steel clump at the lower joint), anchors on
  a 1400 m radius at 40/50/130/140/220/230/310/320 deg, 200 m water.
depth: 200.0
azimuths_deg: [40, 50, 130, 140, 220, 230, 310, 320]
anchor_radius: 1400.0
line_composition:
  segments:
    - {kind: studless_chain, d: 0.084, grade: R4, length: 992.0}
    - {kind: polyester, d: 0.160, length: 300.0}
    - {kind: studless_chain, d: 0.084, grade: R4, length: 70.0}
  point_loads:
    - {after_segment: 1, mass: 30000.0, volume: 3.822, name: clump}
fairlead_corners: {half_x: 59.0, half_y: 47.5}
fairlead_z: 15.0
hull_half: [59.25, 47.75]
