# posmoor hybrid position mooring in a changing storm (issue 13): the thesis-study rig, lines and
# control system, with a 12-hour storm that builds from Hs 2 m to 12 m and decays (slowly
# varying amplitudes of one component set), load cells, the estimators and detectors, and the
# mode supervisor choosing passive, damping, positioning, reliability or dp-assist.
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
name: hybrid-storm
description: >
  CyberRig I (calibrated, full scale) on the north-sea spread (quasi-static catenaries); a
  12-hour storm (Hs 2 -> 12 -> 2 m, Tp 7 -> 14 -> 7 s, wind 10 -> 30 -> 10 m/s, current
  0.3 -> 1.0 -> 0.3 m/s, all going to the south-ish as in thesis-study); DGNSS + MRU, gyros,
  fairlead load cells, passive observer; mode supervisor over PID+RPD with bumpless transfer;
  QP allocation and azimuth thrusters.
vessel: cyberrig1
scale: 1.0                 # [-] full scale
water_density: 1025.0      # [kg/m^3] sea water
air_density: 1.226         # [kg/m^3]
water_depth: 200.0         # [m] north-sea layout depth
duration: 43200.0          # [s] 12 hours
dt: 0.2                    # [s] RK4 step of the plant
seed: 1                    # [-] every random source (waves, gusts, sensor noise)
waves:
  spectrum: jonswap
  hs: 2.0                  # [m] the components' sea; the weather history sets the amplitudes
  tp: 7.0                  # [s]
  gamma: null              # [-] DNV rule at each instant of the history
  omega_min: 0.3           # [rad/s] the union band of the history's sea states
  omega_max: 2.5           # [rad/s] (the database's highest frequency)
  direction_deg: 180.0     # [deg] going to the south: a head sea from the north
  n_components: 256        # [-] one harmonic component per equal-width bin
  first_order: true
  second_order: true       # Newman slow drift
wind:
  speed: 10.0              # [m/s] the gust record's mean; the history scales it
  direction_deg: 190.0     # [deg] going-to
  gusts: true              # NPD (ISO 19901-1) spectrum
current:
  speed: 0.3               # [m/s]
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
  tension:                 # fairlead load cells
    enabled: true
    sample_time: 0.2       # [s] 5 Hz
    relative_noise_std: 0.02   # [-] 2 % of the reading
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
  sample_time: 0.4         # [s] line-break detector (the estimators run at 2 s)
  line_break_tension:      # load cells: tension below 0.3 x its slow mean for 0.4 s
    collapse_ratio: 0.3
    confirm_time: 0.4
  tension_margins: true    # tension_max, tension_margin_min from the load cells
  mean_load_time_constant: 600.0  # [s] mean environmental load from the observer bias
  offset: true             # offset of the estimated position from the setpoint
supervisor:
  initial_mode: passive
  default_mode: passive
  dwell_time: 600.0        # [s] >= 10 slow-drift periods' worth of settling
  transfer_rate: [2.0e5, 2.0e5, 2.0e7]   # [N/s, N/s, N m/s] bumpless transfer
  rules:                   # mean-load thresholds: the lines alone hold about 1.3 MN within
                           # the 15 m offset limit (measured in this storm)
    - {signal: mean_env_load, comparison: ">", threshold: 0.8e6, hysteresis: 1.0e5, mode: damping}
    - {signal: mean_env_load, comparison: ">", threshold: 1.3e6, hysteresis: 1.5e5, mode: positioning}
    - {signal: offset, comparison: ">", threshold: 15.0, hysteresis: 3.0, mode: positioning}
    # No rule leaves positioning for dp-assist at a 55 % MBL peak any more: in the storm
    # study (docs/supervision.md) that switch lowered the largest tension by at most 4 %, but
    # the smallest reliability index went either way (seed 5 up, seed 1 down, released at the
    # dwell time or held an hour): at the peak the thrusters are saturated, the one wave
    # group that sets the index loads the lines about as much under either law, and switches
    # and hand-backs disturb the PID's integral. Positioning through the peak is fixed
    # PID+RPD's own trajectory (seed 1: the two agree to 1e-6 m from 14 000 s to the first
    # switch of the old rules).
    # A lost line: dp-assist at once, as in the fault scenarios (recovery pays with it).
    - {signal: lines_broken, comparison: ">=", threshold: 1, mode: dp-assist, immediate: true}
    # A fairlead above 80 % of MBL: dp-assist at once, held until every fairlead has stayed
    # below 75 % for an hour (release_time, an off-delay: the measured margin swings with each
    # wave group, and a release in the trough between two would hand back mid-peak).
    - {signal: tension_margin_min, comparison: "<", threshold: 0.2, hysteresis: 0.05, mode: dp-assist, immediate: true, release_time: 3600.0}
backstepping:              # the reliability mode's law (thesis eq. 3.53-3.54)
  threshold: 3.0           # [-] every line's reliability index kept above it
  ramp_full: 20.0          # [-] fully on whenever the supervisor picks it (margins < 20)
  ramp_off: 25.0           # [-]
thrusters:
  enabled: true
  method: qp               # rotatable azimuths, limits, rates
  dofs: 3                  # [-] surge, sway, yaw
  allocation_sample_time: 1.0  # [s]
  thruster_sample_time: 1.0    # [s]
weather:                   # a 12-hour storm: build-up over 6 h, decay over 6 h
  time: [0.0, 21600.0, 43200.0]          # [s]
  hs: [2.0, 12.0, 2.0]                   # [m]
  tp: [7.0, 14.0, 7.0]                   # [s] steepness below 1/15 throughout
  wind_speed: [10.0, 30.0, 10.0]         # [m/s] 1-hour mean at 10 m
  current_speed: [0.3, 1.0, 0.3]         # [m/s]
  update_interval: 1.0                   # [s] amplitudes follow the history every second
initial:
  position: [0.0, 0.0, 0.0]    # [m]
  angles_deg: [0.0, 0.0, 0.0]  # [deg]
  velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # [m/s, rad/s]
output:
  interval: 2.0            # [s] results sample interval (12 h)
  checkpoint_interval: 1800.0  # [s]
