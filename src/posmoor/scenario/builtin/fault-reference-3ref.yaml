# posmoor fault scenario (issue 13): DGNSS 1 drifts off at 5 cm/s due NORTH, along the sea
# (the head sea travels south), from t = 1800 s in the thesis-study sea. With DGNSS and HPR
# alone this drift is detected but not isolated (slow-drift loads move the rig's own surge
# velocity by more than the drift's step: docs/supervision.md, "Two references"); the DP
# class 3 answer is a third reference: two DGNSS receivers and the HPR, median voting.
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
name: fault-reference-3ref
description: >
  The thesis-study rig, sea and control system with two DGNSS receivers and a hydroacoustic
  position reference voted before the observer; DGNSS 1 drifts off at 5 cm/s due north,
  along the sea, from t = 1800 s; 1 hour.
vessel: cyberrig1
scale: 1.0                 # [-] full scale
water_density: 1025.0      # [kg/m^3] sea water
air_density: 1.226         # [kg/m^3]
water_depth: 200.0         # [m] north-sea layout depth
duration: 3600.0           # [s] 1 hour
dt: 0.2                    # [s] RK4 step of the plant
seed: 1                    # [-] every random source (waves, gusts, sensor noise)
waves:
  spectrum: jonswap
  hs: 5.0                  # [m] thesis section 2.2.1 text (errata 5)
  tp: 7.854                # [s] = 2 pi / (omega_0 = 0.8 rad/s)
  gamma: 3.3               # [-] peak enhancement
  direction_deg: 180.0     # [deg] going to the south: a head sea from the north
  n_components: 256        # [-] one harmonic component per equal-width bin
  first_order: true
  second_order: true       # Newman slow drift
wind:
  speed: 15.0              # [m/s] 1-hour mean at 10 m (the default scenario's)
  direction_deg: 190.0     # [deg] going-to
  gusts: true              # NPD (ISO 19901-1) spectrum
current:
  speed: 0.5               # [m/s]
  direction_deg: 200.0     # [deg] going-to
mooring:
  type: quasi-static       # elastic catenaries at every RK4 stage
  layout: north-sea        # 8 x 84 mm R4 chain, 1365 m, 200 m water
sensors:
  position:                # DGNSS (x, y) + MRU / heading (z, roll, pitch, yaw), 6 DOF
    sample_time: 0.4       # [s] 2.5 Hz fix
    dofs: 6dof
    noise_std: [0.1, 0.1, 0.05, 0.00035, 0.00035, 0.00035]  # [m, m, m, rad, rad, rad] ~0.02 deg MRU
    bias_std: [0.05, 0.05, 0.0, 0.0, 0.0, 0.0]              # [m, rad] slow DGNSS error
    bias_time_constant: 600.0                               # [s] error correlation time
    latency_samples: 0     # [samples] no delay
    faults:                # the DGNSS drift-off: 5 cm/s due north, along the sea
      - {kind: drift, start: 1800.0, end: 3600.0, rate: [0.05, 0.0, 0.0, 0.0, 0.0, 0.0]}
  position_2:              # a second DGNSS receiver on its own correction link (x, y used)
    sample_time: 0.4       # [s]
    dofs: 3dof
    noise_std: [0.1, 0.1, 0.0, 0.0, 0.0, 0.00035]  # [m, m, m, rad, rad, rad]
    bias_std: [0.05, 0.05, 0.0, 0.0, 0.0, 0.0]      # [m, rad] slow error
    bias_time_constant: 600.0                       # [s]
  hydroacoustic:           # USBL to a seabed transponder, 200 m water
    enabled: true
    sample_time: 1.0       # [s] ping interval
    noise_std: 0.3         # [m] per axis (0.15 % of the slant range)
    bias_std: 0.0          # [m] no slow sound-speed error
    latency_samples: 1     # [pings] one ping late (time-stamped)
    dropout_probability: 0.02  # [-] lost pings
  gyro:
    enabled: true          # rate gyros for the gyro rate option
    sample_time: null      # [s] null: dt
    noise_std: [0.0001, 0.0001, 0.0001]  # [rad/s] white noise of p, q, r
    bias_std: [0.0, 0.0, 0.0]            # [rad/s] no gyro drift
observer:
  kind: passive            # thesis eq. 3.1 (Fossen and Strand 1999)
  sample_time: null        # [s] null: the position sensor's (0.4 s)
  rate_source: observer    # p, q of nu_hat from the observer (gyro: low-passed gyros)
control:
  mode: pid+rpd            # passive | pid | pid+rpd | dp
  sample_time: 1.0         # [s] controller and reference model
  thruster_depth: null     # [m] null: the vessel's own azimuths (CyberRig I: 23 m down)
  pid:
    surge: {period: 100.0, damping_ratio: 0.8, integral_factor: 0.1}  # [s, -, -]
    sway: {period: 100.0, damping_ratio: 0.8, integral_factor: 0.1}   # [s, -, -]
    yaw: {period: 90.0, damping_ratio: 0.8, integral_factor: 0.1}     # [s, -, -]
  rpd:
    roll_added_damping: 0.05   # [-] damping ratio added to the roll mode
    pitch_added_damping: 0.05  # [-] damping ratio added to the pitch mode
    rate_source: observer      # observer (nu_hat) | gyro (raw y_gyro) | true (nu)
  wind_feedforward:
    gain: 1.0              # [-] share of the estimated mean wind load countered
detection:
  voting:                  # DGNSS and hydroacoustic voted before the observer
    method: median         # three references: each tested against the median of the others
    references:
      # noise_std [m]: white noise plus room for the slow errors, so that two healthy
      # references' slow disagreement stays below the CUSUM's reference value (1 sigma of
      # the pair at the 2-sigma design): 0.15 here false-alarmed on a 0.4 m slow difference
      - {name: dgnss-1, kind: dgnss, noise_std: 0.2}
      - {name: dgnss-2, kind: dgnss, noise_std: 0.2}         # sensors.position_2
      - {name: hpr, kind: hydroacoustic, noise_std: 0.4}
    prediction_std: 0.5    # [m] observer prediction while dead-reckoning (wave motion in it)
    jump_limit: 3.0        # [m] largest true motion between two fixes
    freeze_time: 5.0       # [s]
    drift:
      shift: 2.0           # [sigma] CUSUM design change
      mean_time_between_false_alarms: 3.15e8   # [s] 10 years
    sample_time: 0.4       # [s] CUSUM design interval: the voter's (every DGNSS fix)
    readmit_time: 15.0     # [s] agreement needed to come back
thrusters:
  enabled: true
  method: qp               # rotatable azimuths, limits, rates
  dofs: 3                  # [-] surge, sway, yaw
  allocation_sample_time: 1.0  # [s]
  thruster_sample_time: 1.0    # [s]
# initial: none given, so the run starts at rest at the static equilibrium under the mean
# loads (initial.mode, scenario reference); ramp: the dynamic loads come in over one period
# of the slowest moored mode
output:
  interval: 0.4            # [s] results sample interval
  checkpoint_interval: 1800.0  # [s]
