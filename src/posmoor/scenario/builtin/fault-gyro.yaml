# posmoor fault scenario (issue 13): three gyrocompasses voted for the observer's heading in
# the thesis-study sea; gyrocompass 1 drifts at 0.5 deg/min from t = 1800 s. The median of the
# other two isolates it and it is excluded before its heading error reaches 0.5 deg; the
# observer goes on with the voted heading of compasses 2 and 3 (docs/supervision.md,
# "Gyrocompasses: voting, isolation and recovery").
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
name: fault-gyro
description: >
  The thesis-study rig, sea and control system with three gyrocompasses voted (median,
  2-out-of-3) before the observer; gyrocompass 1 drifts at 0.5 deg/min from t = 1800 s;
  1 hour.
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
  position:                # DGNSS (x, y) + MRU (z, roll, pitch), 6 DOF; its yaw is replaced
                           # by the voted gyrocompass heading
    sample_time: 0.4       # [s] 2.5 Hz fix
    dofs: 6dof
    noise_std: [0.1, 0.1, 0.05, 0.00035, 0.00035, 0.00035]  # [m, m, m, rad, rad, rad] ~0.02 deg MRU
    bias_std: [0.05, 0.05, 0.0, 0.0, 0.0, 0.0]              # [m, rad] slow DGNSS error
    bias_time_constant: 600.0                               # [s] error correlation time
    latency_samples: 0     # [samples] no delay
  gyrocompasses:           # three gyrocompasses (DP class 2/3 practice), each its own errors
    count: 3
    sample_time: null      # [s] null: the position sensor's (0.4 s), voted at every fix
    noise_std: [0.00035]   # [rad] white heading noise, every unit (0.02 deg)
    bias_std: [0.0005]     # [rad] slow heading error, every unit (0.03 deg std)
    bias_time_constant: 1800.0  # [s]
    faults:                # gyrocompass 1 drifts at 0.5 deg/min = 1.454e-4 rad/s
      - {unit: 1, kind: drift, start: 1800.0, end: 3600.0, rate: [0, 0, 0, 0, 0, 1.454e-4]}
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
  heading_voting:          # the gyrocompasses voted before the observer
    # noise_std [rad]: white noise plus room for the slow errors: a unit's slow disagreement
    # with the median of the others (0.0006 rad std) must stay below the CUSUM's reference
    # value k sigma_pair = sqrt(2) x 0.0025 = 0.0035 rad (5.8 std); 0.0015 (3.4 std)
    # excluded a healthy unit in 6 fault-free hours
    noise_std: 0.0025
    jump_limit: 0.01       # [rad] largest true heading change between two fixes
    freeze_time: 5.0       # [s]
    drift:
      shift: 2.0           # [sigma] CUSUM design change
      mean_time_between_false_alarms: 3.15e8   # [s] 10 years, shared among the units
    readmit_time: 600.0    # [s] longer than a slow drift stays inside the 3-sigma readmission
                           # gate after its exclusion (60 s cycled at 0.1 deg/min)
    rate_aided: null       # three compasses: the median arbitrates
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
