# posmoor reliability study, harsh weather (posmoor issue 7; docs/reliability-study.md,
# tools/reliability_study.py): a 3-hour storm from the north near the limit of the PASSIVE rig
# on the north-sea spread (passive worst line 0.66 MBL, smallest 1200-s-window reliability
# index 0.8 against the threshold delta_s = 3: thrusters needed, passive spread not broken),
# with a positioning loop on a fixed setpoint (fixed setpoint + PID).
# The study's variants switch on setpoint chasing (setpoint_chasing: {}) and the backstepping
# law (control.mode: backstepping) on the same seed.
# Conventions: NED earth frame; body x forward, y starboard, z down; SI units, keys ending
# _deg in degrees; waves, wind and current travel TOWARDS direction_deg, clockwise from North:
# direction_deg 180 is a storm FROM the north, a head sea for heading 0.
# Why this storm: sea states near the 100-year contour (Hs 12-14 m, Tp 14.5-15.5 s,
# references.md) with wind 30 m/s and current 1 m/s take the passive rig's worst line to
# 0.8-1.1 MBL with indices below zero (the report's survey): the passive reference is broken
# there. At Hs 10 m with the median Tp given Hs (14 s) the passive spread holds (0.66 MBL) but
# misses the reliability threshold: the thrusters are needed, and the controllers differ.
name: storm-reliability
description: >
  CyberRig I (calibrated, full scale) on the north-sea spread of eight catenary chain lines
  (quasi-static); JONSWAP Hs 10 m, Tp 14 s, DNV gamma, wind 26 m/s and current 0.8 m/s, all
  going to 180 deg (from the north, head sea, collinear); PID on a fixed setpoint at the
  mooring centre, ideal actuator (no thruster dynamics); 3 hours.
vessel: cyberrig1
scale: 1.0                 # [-] full scale
water_density: 1025.0      # [kg/m^3] sea water (conventions.md)
air_density: 1.226         # [kg/m^3] (conventions.md)
water_depth: 200.0         # [m] depth of the north-sea layout
duration: 10800.0          # [s] a 3-hour sea state (references.md: 3-hour storm MPM)
dt: 0.2                    # [s] RK4 step of the plant (as default.yaml)
seed: 1                    # [-] one seed for every variant (conventions.md)
waves:
  spectrum: jonswap
  hs: 10.0                 # [m] about the 1-year 3-hour Hs of the Kvitebjorn marginal Weibull
                           #     (shape 1.503, scale 2.691; references.md, "check")
  tp: 14.0                 # [s] median Tp given Hs = 10 m: exp(1.134 + 0.892 Hs^0.225) = 13.9 s
                           #     (Johannessen and Nygaard 2000 / Haver 2002; references.md)
  gamma: null              # [-] DNV-RP-C205 rule: k = Tp/sqrt(Hs) = 4.43 -> gamma 1.93
  direction_deg: 180.0     # [deg] going to the south: from the north, a head sea
  n_components: 256        # [-] one harmonic component per equal-width bin (default.yaml)
  first_order: true
  second_order: true       # Newman slow drift: the main source of the line-tension dynamics
wind:
  speed: 26.0              # [m/s] 1-hour mean at 10 m; storm wind of the order of the 1-year
                           #     value, within the thesis Table B.1 range 0-33.4 m/s
  direction_deg: 180.0     # [deg] collinear with the waves: the mean loads add (worst case)
  gusts: true              # NPD (ISO 19901-1) spectrum
current:
  speed: 0.8               # [m/s] storm current (tide + surge), thesis Table B.1 range 0-1.5
  direction_deg: 180.0     # [deg] collinear with the waves and wind
mooring:
  type: quasi-static       # elastic catenaries at every RK4 stage
  layout: north-sea        # 8 x 84 mm R4 chain, 1365 m, 200 m water; MBL 7.20 MN per line
control:
  mode: pid                # fixed setpoint + PID; the study's variants change this
  feedback: true-state     # the laws see the true eta, nu: this study has no sensors/observer
  sample_time: 1.0         # [s] controller and reference model
  thruster_depth: null     # [m] null: the vessel's own azimuths (CyberRig I: 23 m down)
  pid:                     # closed-loop periods below the moored ones (151, 148, 104 s)
    surge: {period: 100.0, damping_ratio: 0.8, integral_factor: 0.1}  # [s, -, -] as thesis-study
    sway: {period: 100.0, damping_ratio: 0.8, integral_factor: 0.1}   # [s, -, -]
    yaw: {period: 90.0, damping_ratio: 0.8, integral_factor: 0.1}     # [s, -, -]
setpoint_chasing: null     # fixed setpoint; the chasing variant sets {} (block defaults below)
# With setpoint_chasing: {} the block defaults apply: sample_time 1 s, update_interval 60 s,
# window 1200 s (86 wave periods of 14 s, >= 20 required), threshold 3.0 [-], mbl_cov 0.1 [-],
# route weibull, safety_radius 20 m, max_step 2 m (src/posmoor/guidance/setpoint_chasing.py).
backstepping:              # used by control.mode backstepping only
  sample_time: 1.0         # [s] as the PID
  threshold: 3.0           # [-] the same delta_s as the chasing block
  mbl_cov: 0.1             # [-] coefficient of variation of the breaking strength, as chasing
  barrier_margin: 1.0      # [-] barrier acts below delta - delta_s = 1 (block default)
  ramp_full: 1.0           # [-] law fully on below margin 1 (block default)
  ramp_off: 3.0            # [-] law off above margin 3, i.e. delta > 6: passive mooring
  periods: [120.0, 120.0, 100.0]  # [s] closed-loop surge, sway, yaw periods (block default)
  damping_ratio: 0.8       # [-] (block default)
  bias_gain: 0.0           # [-] no bias adaptation (b_hat = 0), as in the published study;
                           #     since the fix of finding 3 (adaptation only with the law fully
                           #     on, estimate bounded) the default 0.1 stays bounded too
                           #     (docs/reliability-study.md, "After the fix")
# initial: none given, so the run starts at rest at the static equilibrium under the mean
# loads (initial.mode, scenario reference); ramp: the dynamic loads come in over one period
# of the slowest moored mode
output:
  interval: 0.2            # [s] every step: 5 samples per 1 s sample of the guidance blocks
  checkpoint_interval: 1800.0  # [s]
