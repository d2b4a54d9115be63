# Chain-wire-chain variant of the north-sea spread (issue 15): same anchors and fairleads,
# 832 m 84 mm R4 ground chain, 430 m 90 mm spiral-strand wire, 90 m 84 mm R4 top chain.
# Pretension about 1.0 MN. Segments from the anchor to the fairlead; SI units.
name: north-sea-cwc
description: >-
  8 chain-wire-chain lines (832 m 84 mm R4 studless chain, 430 m 90 mm spiral strand, 90 m
  84 mm R4 chain), anchors on a 1400 m radius at 40/50/130/140/220/230/310/320 deg, 200 m water.
depth: 200.0
azimuths_deg: [40, 50, 130, 140, 220, 230, 310, 320]
anchor_radius: 1400.0
line_composition:
  segments:
    - {kind: studless_chain, d: 0.084, grade: R4, length: 832.0}
    - {kind: spiral_strand_wire, d: 0.090, length: 430.0}
    - {kind: studless_chain, d: 0.084, grade: R4, length: 90.0}
fairlead_corners: {half_x: 59.0, half_y: 47.5}
fairlead_z: 15.0
hull_half: [59.25, 47.75]
