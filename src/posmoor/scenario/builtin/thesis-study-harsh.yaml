# posmoor thesis simulation study, harsh sea state (posmoor issue 6): as thesis-study, in a
# storm of the order of a 10-year condition in the central North Sea (Hs 9.5 m, Tp 13.5 s)
# with wind and current to match; the whole control system in the loop.
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
# Compare controllers on the same seed with `posmoor compare thesis-study --variant ...`
# (docs/closed-loop-study.md, tools/closed_loop_study.py).
name: thesis-study-harsh
description: >
  CyberRig I (calibrated, full scale) on the north-sea spread of eight catenary chain lines
  (quasi-static); JONSWAP Hs 9.5 m, Tp 13.5 s, gamma 3.3, head sea from the north, wind
  25 m/s and current 0.8 m/s from about the same side; DGNSS + MRU position
  reference and rate gyros, passive observer (rates from the observer), PID with roll-pitch
  damping, QP allocation and azimuth-thruster dynamics; 3 hours.
vessel: cyberrig1
scale: 1.0                 # [-] full scale
water_density: 1025.0      # [kg/m^3] sea water
air_density: 1.226         # [kg/m^3]
water_depth: 200.0         # [m] north-sea layout depth
duration: 10800.0          # [s] 3 hours
dt: 0.2                    # [s] RK4 step of the plant
seed: 1                    # [-] every random source (waves, gusts, sensor noise)
waves:
  spectrum: jonswap
  hs: 9.5                  # [m] storm, order of a 10-year sea in the central North Sea
  tp: 13.5                 # [s] peak period (steepness Hs/lambda_p = 0.033)
  gamma: 3.3               # [-] peak enhancement
  direction_deg: 180.0     # [deg] going to the south: a head sea from the north
  n_components: 256        # [-] one harmonic component per equal-width bin
  first_order: true
  second_order: true       # Newman slow drift
wind:
  speed: 25.0              # [m/s] 1-hour mean at 10 m (storm wind with the sea above)
  direction_deg: 190.0     # [deg] going-to
  gusts: true              # NPD (ISO 19901-1) spectrum
current:
  speed: 0.8               # [m/s] storm current (tide + surge)
  direction_deg: 200.0     # [deg] going-to
mooring:
  type: quasi-static       # elastic catenaries at every RK4 stage
  layout: north-sea        # 8 x 84 mm R4 chain, 1365 m, 200 m water
sensors:
  position:                # DGNSS (x, y) + MRU / heading (z, roll, pitch, yaw), 6 DOF
    sample_time: 0.4       # [s] 2.5 Hz fix
    dofs: 6dof
    noise_std: [0.3, 0.3, 0.05, 0.00035, 0.00035, 0.00035]  # [m, m, m, rad, rad, rad] ~0.02 deg MRU
    bias_std: [0.5, 0.5, 0.0, 0.0, 0.0, 0.0]                # [m, rad] slow DGNSS drift
    bias_time_constant: 600.0                               # [s] drift correlation time
    latency_samples: 0     # [samples] no delay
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
