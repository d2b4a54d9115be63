# The thesis's model-test problem (section 4.4, ch. 5) as a scenario: roll-pitch damping on
# the 1:100 CyberRig I with rates from a passive observer fed by a delayed camera.
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units at MODEL scale,
# keys ending _deg in degrees; waves travel TOWARDS direction_deg, clockwise from North.
# Built as: thesis-study on the linear mooring slot (surge/sway/yaw 166.4/157.6/139.2 s full
# scale), Froude-scaled by posmoor.simulation.scaling.scale_scenario(..., 0.01), controller from
# ControlConfig.froude_scaled(100) of thesis-study's, then the tank sea of Table B.2.
# Variants: docs/closed-loop-study.md part 2 (gyro rates: observer.rate_source=gyro; no
# delay: sensors.position.latency_samples=0; real thrusters: thrusters.enabled=true).
name: model-tank-rpd
description: >
  1:100 CyberRig I in fresh tank water on the linear mooring slot, JONSWAP Hs 0.06 m, Tp
  1.25 s (thesis Table B.2) going to 225 deg (quartering, so that roll is excited as well as
  pitch); 50 Hz camera giving 6-DOF position only, delayed by 1.5 s; passive observer with the
  full-scale tuning locked in (as in the thesis's test); PID + roll-pitch damping with rates
  from the observer; the demand delivered by an ideal actuator (set thrusters.enabled: true
  for the QP allocation and the scaled azimuth thrusters).
vessel: cyberrig1
scale: 100.0               # [-] 1:100 model
water_density: 1000.0      # [kg/m^3] fresh tank water
air_density: 1.196         # [kg/m^3] 1.226 x 1000/1025 (scaled with the water density)
water_depth: 1.5           # [m] MCLab tank (deep water for these waves)
duration: 1080.0           # [s] = 3 hours full scale
dt: 0.02                   # [s] RK4 step = 0.2 s full scale
seed: 1                    # [-]
waves:
  spectrum: jonswap
  hs: 0.06                 # [m] thesis Table B.2 (6 m full scale)
  tp: 1.25                 # [s] thesis Table B.2 (12.5 s full scale)
  gamma: 3.3               # [-]
  direction_deg: 225.0     # [deg] going to the south-west: quartering sea, roll and pitch
  n_components: 256        # [-]
  first_order: true
  second_order: true       # Newman slow drift (excites the roll/pitch resonance)
wind:
  speed: 0.0               # [m/s] no wind in the tank
current:
  speed: 0.0               # [m/s] no current
mooring:
  type: linear             # horizontal springs (thesis section 4.4.4)
  natural_periods: {surge: 16.64, sway: 15.76, yaw: 13.92}   # [s] 166.4/157.6/139.2 s / 10
sensors:
  position:                # the 3-camera reference system (thesis eq. 4.4): 6-DOF position
    sample_time: null      # [s] null: dt, 50 Hz
    dofs: 6dof
    noise_std: [0.0005, 0.0005, 0.0005, 0.001, 0.001, 0.001]  # [m, m, m, rad, rad, rad]
    latency_samples: 75    # [samples] 75 x 0.02 s = 1.5 s delay (needed for > 90 deg lag)
  gyro:
    enabled: true          # rate gyros, used by the gyro variant only
    noise_std: [0.001, 0.001, 0.001]   # [rad/s]
observer:
  kind: passive
  omega_o: [0.8, 0.8, 0.8, 0.8, 0.8, 0.8]       # [rad/s] full-scale wave peak, not scaled
  omega_c: [0.88, 0.88, 0.88, 0.88, 0.88, 0.88] # [rad/s] 1.1 omega_o (MSS example)
  bias_time_constant: [1000.0, 1000.0, 1000.0, 1000.0, 1000.0, 1000.0]  # [s] not scaled
  omega_4: [0.2, 0.2, 0.2, 0.2, 0.2, 0.2]       # [rad/s] 0.25 omega_o
  omega_b: [0.08, 0.08, 0.08, 0.08, 0.08, 0.08] # [rad/s] 0.1 omega_o
  rate_source: observer    # p, q from the observer (gyro: low-passed gyros)
control:
  mode: pid+rpd
  sample_time: 0.1         # [s] 1 s full scale
  thruster_depth: null     # [m] null: 0.23 m (23 m full scale)
  reference:
    surge: {period: 15.0, damping_ratio: 1.0, filter_time: 2.0}  # [s, -, s]
    sway: {period: 15.0, damping_ratio: 1.0, filter_time: 2.0}   # [s, -, s]
    yaw: {period: 15.0, damping_ratio: 1.0, filter_time: 2.0}    # [s, -, s]
    max_speed: 0.05                # [m/s] 0.5 m/s full scale
    max_acceleration: 0.01         # [m/s^2] Froude-invariant
    max_yaw_rate_deg: 5.0          # [deg/s] 0.5 deg/s full scale
    max_yaw_acceleration_deg: 1.0  # [deg/s^2] 0.01 deg/s^2 full scale
  pid:
    surge: {period: 10.0, damping_ratio: 0.8, integral_factor: 0.1}  # [s, -, -] 100 s full
    sway: {period: 10.0, damping_ratio: 0.8, integral_factor: 0.1}   # [s, -, -] 100 s full
    yaw: {period: 9.0, damping_ratio: 0.8, integral_factor: 0.1}     # [s, -, -] 90 s full
  rpd:
    roll_added_damping: 0.2    # [-] damping ratio the law adds to roll (large, to show it)
    pitch_added_damping: 0.2   # [-] damping ratio added to pitch
    rate_source: observer      # reads nu_hat (the gyro variant swaps nu_hat's p, q)
    derivative_filter_time: 0.2  # [s] 2 s full scale (unused without acceleration feedback)
  wind_feedforward:
    gain: 0.0              # [-] no wind
thrusters:
  enabled: false           # ideal actuator; true: QP allocation + azimuth dynamics
  method: qp
  dofs: 3                  # [-]
  allocation_sample_time: 0.1  # [s] 1 s full scale
  thruster_sample_time: 0.1    # [s] 1 s full scale
output:
  interval: 0.04           # [s]
  checkpoint_interval: 180.0   # [s]
