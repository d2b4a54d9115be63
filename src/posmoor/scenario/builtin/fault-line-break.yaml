# posmoor fault scenario (issue 13): windward line 1 breaks at t = 1800 s in the thesis-study
# sea, on a rig WITHOUT fairlead load cells: the model-based detector (observer bias against
# the mooring model at the estimated position and the bow wave radar's slow-drift load, CUSUM)
# finds and isolates it, and the supervisor
# escalates to reliability. The load-cell version is `fault-line-break-loadcells`.
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
name: fault-line-break
description: >
  The thesis-study rig, sea and control system without fairlead load cells: the
  estimators, the model-based line-break detector and the mode supervisor; line 1 breaks at
  t = 1800 s; 1 hour.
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
  failures:
    - {line: 1, time: 1800.0}   # windward line 1 (north-east cluster) breaks
sensors:
  position:                # DGNSS (x, y) + MRU / heading (z, roll, pitch, yaw), 6 DOF
    sample_time: 0.4       # [s] 2.5 Hz fix
    dofs: 6dof
    noise_std: [0.3, 0.3, 0.05, 0.00035, 0.00035, 0.00035]  # [m, m, m, rad, rad, rad] ~0.02 deg MRU
    bias_std: [0.5, 0.5, 0.0, 0.0, 0.0, 0.0]                # [m, rad] slow DGNSS drift
    bias_time_constant: 600.0                               # [s] drift correlation time
    latency_samples: 0     # [samples] no delay
  tension:                 # no fairlead load cells on this rig
    enabled: false
  wave_radar:              # bow wave radar: the incident sea up-wave of the rig (slow-drift load)
    enabled: true
    sample_time: 1.0       # [s]
    frame: body
    points: [[80.0, 0.0], [95.0, 0.0], [87.5, 13.0]]  # [m] 15 m triangle 20-36 m ahead of the hull
    noise_std: 0.05        # [m] white noise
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
  sample_time: 1.0         # [s] supervisor-facing detectors (the estimators run at 2 s)
  line_break_tension: null # no load cells
  line_break_residual:     # bias against the mooring model at eta_hat, multi-hypothesis CUSUM
    start_time: 600.0      # [s] ignore the observer's start-up transient
    warmup: 600.0          # [s] then learn the fault-free baseline
    update_interval: 1.0   # [s] residual evaluated every second ...
    sample_time: 10.0      # [s] ... and averaged over 10 s windows (the CUSUM samples)
    # the radar's slow drift on the lag-matched whitened design
    # (posmoor.supervision.line_residual.RADAR_DRIFT, docs/supervision.md)
    noise_std: [6.3e5, 3.3e5, 1.8e6]   # [N, N, N m] largest 160 s-horizon std of the design records x 1.1
    noise_correlation: [0.15, 0.25, 0.8] # [-] XY, XN, YN of the residual (sway and yaw move together)
    model_lag: [7.0, 7.0, 7.0]         # [s] the model's load lagged as the observer's bias lags it ...
    model_lag_order: 3                 # [-] ... in 3 first-order stages
    wave_drift: radar      # slow-drift wave load from the radar's last 40 s, taken out with the model
    wave_drift_window: 40.0            # [s]
    baseline_time_constant: 600.0      # [s] slow environment followed by the baseline
    mean_time_between_false_alarms: 3.6e6  # [s] 1000 h design, all lines together
    isolation_margin: 4.6  # [-] GLR lead (odds 100:1) before naming the line
    isolation_time: 20.0   # [s] longest wait for that lead (one more sample)
  sea_state_radar:         # the radar's mean wave direction (for the drift coefficients)
    window: 600.0          # [s] known when the residual starts
    segment: 200.0         # [s] Welch segments
    update_interval: 300.0 # [s]
  tension_margins: false   # no load cells
  mean_load_time_constant: 600.0  # [s] mean environmental load from the observer bias
  offset: true             # offset of the estimated position from the setpoint
  recovery: true           # after a detected break: observer, PID and detector use the reduced mooring
supervisor:
  initial_mode: passive
  default_mode: passive
  dwell_time: 600.0        # [s] >= 10 slow-drift periods' worth of settling
  transfer_rate: [2.0e5, 2.0e5, 2.0e7]   # [N/s, N/s, N m/s] bumpless transfer
  dp_assist:               # softer than the default (70 s, 0.3): entered at once on a detection
    periods: [100.0, 100.0, 90.0]   # [s] 40 s after a break, the default saturated 4 MN of
    damping_ratio: 0.8              # [-] thrust into a 1500 s surge cycle at 30 m (thesis sea,
    integral_factor: 0.1            # [-] seed 2; docs/supervision.md)
  rules:
    - {signal: mean_env_load, comparison: ">", threshold: 1.5e6, hysteresis: 2.0e5, mode: damping}
    - {signal: mean_env_load, comparison: ">", threshold: 3.0e6, hysteresis: 3.0e5, mode: positioning}
    - {signal: offset, comparison: ">", threshold: 15.0, hysteresis: 3.0, mode: positioning}
    - {signal: lines_broken, comparison: ">=", threshold: 1, mode: dp-assist, immediate: true}  # the thrusters take the mean load off the remaining lines
    - {signal: offset, comparison: ">", threshold: 30.0, hysteresis: 5.0, mode: dp-assist, immediate: true}
thrusters:
  enabled: true
  method: qp               # rotatable azimuths, limits, rates
  dofs: 3                  # [-] surge, sway, yaw
  allocation_sample_time: 1.0  # [s]
  thruster_sample_time: 1.0    # [s]
initial:
  position: [0.0, 0.0, 0.0]    # [m]
  angles_deg: [0.0, 0.0, 0.0]  # [deg]
  velocity: [0.0, 0.0, 0.0, 0.0, 0.0, 0.0]  # [m/s, rad/s]
output:
  interval: 0.4            # [s] results sample interval
  checkpoint_interval: 1800.0  # [s]
