# posmoor batch plan of the storm study (issue 13, docs/supervision.md): the built-in
# hybrid-storm (12 h, Hs 2 -> 12 -> 2 m) under the supervisor against fixed modes and DP.
# Seeds outermost, so that a study cut short has every mode of its first seeds.
# Conventions: NED earth frame; SI units, keys ending _deg in degrees.
name: hybrid-storm-study
version: 1
base: hybrid-storm
set:
  - output.interval=2.0    # [s] results sample interval
transient: 0.0
store_timeseries: true
product:
  seed: [1, 2, 3, 4, 5]
  mode:
    - {label: supervisor}
    - {label: pid+rpd, supervisor: null}
    - label: damping
      supervisor: {initial_mode: damping, default_mode: damping, dwell_time: 600.0, rules: []}
    - {label: passive, supervisor: null, control.mode: passive, thrusters.enabled: false}
    - {label: dp, supervisor: null, detection: null, sensors.tension.enabled: false,
       control.mode: dp, mooring.type: none, mooring.layout: null}
