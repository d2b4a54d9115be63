# A user's own rig for the tests of issue 10: the CyberRig I hull and hydrodynamics, but four
# 300 kN azimuths at (+-40, +-30, 15) m instead of the eight CyberRig I units at 23 m.
name: four-azimuth-rig
description: 'Test rig: the CyberRig I hull with four 300 kN azimuths 15 m down (not
  CyberRig I thrusters)'
scale: 1.0
rho: 1025.0
mass: 74927500.0
r_g:
- 0.0
- 0.0
- 0.0
draught: 23.0
hydro: cyberrig1
matrices:
  M_RB:
    diag:
    - 74927500.0
    - 74927500.0
    - 74927500.0
    - 572368017960.0
    - 563613989712.0
    - 140767350000.0
  M_A:
    diag:
    - 22155477.5
    - 22155477.5
    - 54234463.3842
    - 52170450000.0
    - 52170450000.0
    - 30468125000.0
    offdiag:
      1,5: 260975250.0
      2,4: -260975250.0
      4,2: -263865750.0
      5,1: 263865750.0
  D_L:
    diag:
    - 475774.131718
    - 502351.413946
    - 1121718.46584
    - 12156076083.4
    - 13324581110.3
    - 190080893.886
  D_Q:
    diag:
    - 765715.154326
    - 765728.007069
    - 0.0
    - 0.0
    - 0.0
    - 422467241017.0
  G:
    diag:
    - 0.0
    - 0.0
    - 10541100.0
    - 16625500000.0
    - 16625500000.0
    - 0.0
wind:
  frontal_area: 1890.8
  lateral_area: 2168.0
  frontal_height: 24.39
  lateral_height: 24.3
  length_overall: 118.5
  coefficients: semisub-default
extras:
  thrusters:
    scale: 1.0
    rho: 1025.0
    unit:
      diameter: 4.0
      kt_forward: 0.445
      kq_forward: 0.0666
      kt_reverse: 0.3115
      kq_reverse: 0.05328
      shaft_inertia: 25000.0
      motor_time_constant: 0.1
      friction_coefficient: 500.0
      max_shaft_speed: 2.2
      max_power: 4000000.0
      max_torque: 350000.0
      azimuth_rate: 0.209439510239
      max_thrust: 300000.0
    units:
    - position:
      - 40.0
      - 30.0
      - 15.0
      alpha0_deg: 0.0
    - position:
      - -40.0
      - 30.0
      - 15.0
      alpha0_deg: 90.0
    - position:
      - -40.0
      - -30.0
      - 15.0
      alpha0_deg: 180.0
    - position:
      - 40.0
      - -30.0
      - 15.0
      alpha0_deg: -90.0
    source:
      layout: 'thesis Appendix D: x = [57, 52, -52, -57, -57, -52, 52, 57] m, y =
        [40, 45, 45, 40, -40, -45, -45, -40] m, installed angles [0, pi/2, pi/2, pi,
        pi, -pi/2, -pi/2, 0]; z = +23 m (Appendix D writes -23 in its own convention;
        errata 23)'
      unit: '4 MW azimuth of Smogeli (2006) / NTNU MarPowSim (references.md): D =
        4 m, KT0 = 0.445, KQ0 = 0.0666, I_s = 25e3 kg m^2, P_max = 4 MW; reverse coefficients,
        motor lag, friction, speed and torque limits and the 2 rpm slewing rate are
        assumptions (posmoor.thrusters.azimuth.ThrusterData)'
      max_thrust: 'null: the bollard thrust the power and speed limits allow (509
        kN)'
source:
  note: a user-defined rig for the wiring tests of issue 10
