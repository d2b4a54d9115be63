# posmoor batch plan of the hybrid fuel study (issue 13, docs/supervision.md): the thesis-study
# sea (Hs 5 m, Tp 7.854 s, wind 15 m/s, current 0.5 m/s) for 3 hours, hybrid position mooring
# (the supervisor over PID+RPD) against DP without lines, on the same 5 seeds.
# Operating limit (stated before the runs): a 20 m watch circle, 10 % of the 200 m depth (the
# operability study's criterion); thruster power peaks below 50 % of the 32 MW installed.
# Conventions: NED earth frame; SI units, keys ending _deg in degrees.
name: hybrid-fuel
version: 2
base: thesis-study
set:
  - duration=10800.0       # [s] 3 hours per case
  - output.interval=1.0    # [s] results sample interval
transient: 0.0             # [s] the run's own start-up is left out
store_timeseries: true
product:
  seed: [1, 2, 3, 4, 5]
  mode:
    - label: hybrid
      sensors.tension.enabled: true
      sensors.tension.sample_time: 0.2
      sensors.tension.relative_noise_std: 0.02
      detection: {sample_time: 0.4, line_break_tension: {collapse_ratio: 0.3, confirm_time: 0.4},
                  tension_margins: true, mean_load_time_constant: 600.0, offset: true}
      # Allocation that bounds internal (opposing) forces while the azimuths slew
      # (docs/supervision.md, Positioning under stress): total thrust at most 1.5 times the
      # least the demand needs, rising at most 0.3 MN/s, capped at 1.8 MN (steady power
      # <= 7.86 W/N x 1.8 MN / cos(0.21 rad) = 45 % of installed, whatever the azimuths).
      thrusters.thrust_sum_bound: {ratio: 1.5, rate: 3.0e5, max: 1.8e6}
      # The rules for this sea: the mooring carries the mean load (damping once the mean load
      # is felt), thrust for the mean load only near the limit (positioning beyond 15 m, 5 m
      # below the 20 m watch circle) or when a line is lost or overloaded (dp-assist: the
      # thrusters take the mean load off the remaining lines, as in the fault scenarios).
      supervisor:
        initial_mode: passive
        default_mode: passive
        dwell_time: 600.0
        damping_gain: 0.3        # [-] 0.3 K_d: full K_d peaks at 19 MW in this sea (trial)
        transfer_rate: [2.0e5, 2.0e5, 2.0e7]
        # Power peaks (docs/supervision.md, Fuel and wear): positioning no longer pulls the rig
        # to the setpoint (there the thrusters carried the whole mean load and peaked at 100 %
        # of installed); it starts at the estimate and holds the rig's mean position, where the
        # lines hold the mean load. A 0.3 MN thrust bias towards the setpoint keeps the small
        # damping demand from reversing (reversals sent the azimuths round and the allocation
        # answered with opposing thrusts: 30-57 % peaks in damping). The power management
        # limit keeps the demand's steady power below 30 % of installed: the allocation and
        # the thruster dynamics deliver up to 1.4 times that estimate (criterion: 50 %).
        positioning_reference: mean-position
        mean_position_time_constant: 600.0   # [s]
        thrust_bias: 3.0e5       # [N]
        power_limit: 0.3         # [-] of the 32 MW installed
        rules:
          - {signal: mean_env_load, comparison: ">", threshold: 3.0e5, hysteresis: 1.0e5, mode: damping}
          - {signal: offset, comparison: ">", threshold: 15.0, hysteresis: 5.0, mode: positioning}
          - {signal: lines_broken, comparison: ">=", threshold: 1, mode: dp-assist, immediate: true}
          - {signal: tension_margin_min, comparison: "<", threshold: 0.2, hysteresis: 0.05, mode: dp-assist, immediate: true}
    - {label: dp, control.mode: dp, mooring.type: none, mooring.layout: null}
