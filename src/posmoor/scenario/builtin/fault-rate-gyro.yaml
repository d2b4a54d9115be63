# posmoor fault scenario (issue 13): three rate-gyro units (p, q, r; DP class 2/3 practice,
# three MRUs) voted before every consumer, in the thesis-study sea, with the roll-pitch damping
# reading the gyros' rates; unit 1's roll rate drifts at 2e-5 rad/s^2 from t = 600 s. The
# median of the other two isolates it; the roll-pitch damping goes on with the median of units
# 2 and 3 (docs/supervision.md, "Rate gyros"). The no-recovery baseline:
# --set detection.rate_gyro_voting.recovery=false (unit 1 read, faults and all).
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
name: fault-rate-gyro
description: >
  The thesis-study rig, sea and control system with three rate-gyro units voted (median,
  2-out-of-3) before the roll-pitch damping, which reads the gyros; unit 1's roll rate drifts
  at 2e-5 rad/s^2 from t = 600 s; 30 minutes.
vessel: cyberrig1
scale: 1.0                 # [-] full scale
water_density: 1025.0      # [kg/m^3] sea water
air_density: 1.226         # [kg/m^3]
water_depth: 200.0         # [m] north-sea layout depth
duration: 1800.0           # [s] 30 minutes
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
    noise_std: [0.3, 0.3, 0.05, 0.00035, 0.00035, 0.00035]  # [m, m, m, rad, rad, rad] ~0.02 deg MRU
    bias_std: [0.5, 0.5, 0.0, 0.0, 0.0, 0.0]                # [m, rad] slow DGNSS drift
    bias_time_constant: 600.0                               # [s] drift correlation time
    latency_samples: 0     # [samples] no delay
  gyro:
    enabled: true          # rate gyros for the roll-pitch damping
    count: 3               # [-] three units (three MRUs), each its own noise, bias and faults
    sample_time: null      # [s] null: dt (5 Hz), voted at every sample
    noise_std: [0.0001, 0.0001, 0.0001]  # [rad/s] white noise of p, q, r
    bias_std: [1.0e-5, 1.0e-5, 1.0e-5]   # [rad/s] in-run bias (about 2 deg/h)
    bias_time_constant: 3600.0           # [s]
    faults:                # unit 1's roll rate drifts: 2e-5 rad/s^2, 1.2e-3 rad/s after 60 s
      - {unit: 1, kind: drift, start: 600.0, end: 1800.0, rate: [0, 0, 0, 2.0e-5, 0, 0]}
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
    rate_source: gyro          # the voted rate gyros (y_gyro)
  wind_feedforward:
    gain: 1.0              # [-] share of the estimated mean wind load countered
detection:
  rate_gyro_voting:        # the rate-gyro units voted before every consumer of y_gyro
    # noise_std [rad/s]: white noise (1e-4) plus room for the slow bias: a healthy unit's
    # bias difference from the mean of the other two (1.2e-5 rad/s std) stays far below the
    # CUSUM's reference value k sigma_pair = 1 x sqrt(2) x 1.5e-4 = 2.1e-4 rad/s
    noise_std: 1.5e-4
    max_rate: 0.2          # [rad/s] physical range of p, q, r
    jump_limit: 0.005      # [rad/s] largest true rate change between two samples (0.2 s)
    freeze_time: 1.0       # [s] five samples exactly repeated
    drift:
      shift: 2.0           # [sigma] CUSUM design change
      mean_time_between_false_alarms: 3.15e8   # [s] 10 years, shared among 3 units x 3 rates
    readmit_time: 600.0    # [s] an excluded unit consistent this long returns
    recovery: true         # false: unit 1 read anyway (the no-recovery baseline)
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
