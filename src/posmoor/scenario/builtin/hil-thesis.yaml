# posmoor hardware in the loop in the thesis sea (issue 16): the thesis-study rig, lines, sea,
# wind and current with posmoor's own controller off; the position reference goes out as NMEA
# 0183 over UDP (GGA, HDT, PASHR) and the thruster commands come in as UDP/JSON from an external
# controller, behind a watchdog (docs/hil-and-fmu.md). Run both sides:
#   posmoor run hil-thesis
#   python -m posmoor.hil.example_controller --datum-lat 61 --datum-lon 2
# (either order: lock-step waits up to hil.commands.startup_timeout for the first command).
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North.
name: hil-thesis
description: >
  Hardware in the loop: CyberRig I (calibrated, full scale) on the north-sea spread
  (quasi-static catenaries) in the thesis sea (JONSWAP Hs 5 m, Tp 7.854 s, head sea; 15 m/s
  wind, 0.5 m/s current); DGNSS + MRU sent as NMEA 0183 over UDP (127.0.0.1:10110), thruster
  commands received as UDP/JSON (127.0.0.1:10111) from an external controller, lock-step,
  with a 2 s watchdog; posmoor's controller off; 1 hour.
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
  mode: passive            # posmoor's controller off: the external one commands the thrusters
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
thrusters:                 # the bank the external controller commands (its dynamics act)
  enabled: true
  method: qp               # rotatable azimuths, limits, rates
  dofs: 3                  # [-] surge, sway, yaw
  allocation_sample_time: 1.0  # [s]
  thruster_sample_time: 1.0    # [s]
hil:
  pacing: lock-step        # each command answers the latest GGA (its stamp): deterministic
  nmea:
    host: 127.0.0.1        # where the sentences go (the controller's address)
    port: 10110            # [-] IANA nmea-0183; the example controller's default
    datum_lat_deg: 61.0    # [deg] WGS 84 latitude of the NED origin (North Sea)
    datum_lon_deg: 2.0     # [deg] WGS 84 longitude of the NED origin
    datum_height: 0.0      # [m]
    start_utc: 2014-06-01T00:00:00Z
    sentences: [gga, hdt, pashr]
    interval: null         # [s] null: the position sensor's sample time (0.4 s)
  commands:
    host: 127.0.0.1        # address the receiver binds
    port: 10111            # [-] the example controller's default
    period: 0.4            # [s] one command per fix
    watchdog_timeout: 2.0  # [s] wall clock without a valid command: safe state + alarm
    startup_timeout: 60.0  # [s] wall clock allowed for the first command
    safe_state: zero-thrust
# initial: none given, so the run starts at rest at the static equilibrium under the mean
# loads (initial.mode, scenario reference); ramp: the dynamic loads come in over one period
# of the slowest moored mode
output:
  interval: 0.4            # [s] results sample interval
  checkpoint_interval: 1800.0  # [s]
