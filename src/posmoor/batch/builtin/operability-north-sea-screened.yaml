# posmoor built-in plan 'operability-north-sea-screened': the operability study's plan
# (operability-north-sea, every key of it) with the frequency-domain screen on: a case runs in
# time domain only when its screened 3-hour extreme is within the margin of a limit,
# |extreme / limit - 1| <= margin (posmoor.batch.screen; docs/operability-study.md). Clear
# passes and clear failures are decided by the screen ("decided_by: screen" in
# posmoor.batch.open), except `check` of them, the nearest the margin, which run all the same
# to check the screen against time domain. Closed-loop cases (PM, supervisor) always run: the
# screen has no controller. The cases and their hashes are the main plan's, so the two plans
# share a store's results.
name: operability-north-sea-screened
extends: operability-north-sea
description: >
  The operability study (operability-north-sea) with the frequency-domain screen deciding the
  passive cases clear of the limits by more than 30 %; the two decided cells nearest the
  margin run in time domain as a check.
screen:
  margin: 0.3        # [-] wider than the 10-18 % the screen misses by on long-period seas
  criteria: [offset, line_utilisation, roll_pitch_deg]
  check: 2           # [-] decided cells run in time domain all the same (a pass and a fail)
