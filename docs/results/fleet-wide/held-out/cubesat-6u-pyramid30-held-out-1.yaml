# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around cubesat-6u-pyramid30
name: cubesat-6u-pyramid30-held-out-1
spacecraft:
  inertia_kgm2:
  - - 0.08448439216135661
    - 0.0016686625750415394
    - -0.0011608174590246618
  - - 0.0016686625750415394
    - 0.05639476339146317
    - 0.0005349741021358675
  - - -0.0011608174590246618
    - 0.0005349741021358675
    - 0.030703091920346214
  mass_kg: 12.0
wheels:
  preset: null
  spin_axes:
  - - 0.5610362906164847
    - 0.7470191642377151
    - 0.3566519996759881
  - - -0.6611074992506927
    - 0.6691221561222758
    - 0.3394295429404638
  - - -0.5891314792889883
    - -0.5215367187383098
    - 0.6171900445717231
  - - 0.6330123105781891
    - -0.44363971062287044
    - 0.6344125013072474
  js_kgm2:
  - 3.651634751153395e-05
  - 3.651634751153395e-05
  - 3.651634751153395e-05
  - 3.651634751153395e-05
  max_speed_rpm: 6000.0
  max_torque_nm:
  - 0.0027481087579497767
  - 0.0027481087579497767
  - 0.0027481087579497767
  - 0.0027481087579497767
  min_torque_nm: 0.0
  initial_speed_rpm:
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  friction:
    coulomb_nm: 0.0
    viscous_nms: 0.0
  backup: []
orbit:
  altitude_km: 500.0
  eccentricity: 0.0
  inclination_deg: 97.4
  raan_deg: 0.0
  arg_periapsis_deg: 0.0
  true_anomaly_deg: 0.0
disturbances:
  gravity_gradient: true
  constant_torque_nm:
  - 5.0e-07
  - 5.0e-07
  - -3.0e-07
magnetorquers: null
magnetic_field:
  model: centered_dipole
  g10_nT: -30926.0
  g11_nT: -2318.0
  h11_nT: 5817.0
  radius_km: 6371.2
initial:
  sigma_BN:
  - 0.1
  - 0.05
  - -0.12
  omega_BN_B_rads:
  - 0.002
  - -0.003
  - 0.0015
target:
  sigma_RN:
  - 0.0
  - 0.0
  - 0.0
  schedule: []
faults:
- wheel: 2
  kind: unresponsive
  start_s: 1500.0
  end_s: null
  factor: null
  torque_nm: null
  coulomb_nm: null
  viscous_nms: null
simulation:
  duration_s: 4000.0
  dt_s: 0.1
  control_period_s: 1.0
  log_period_s: 1.0
sensors:
  star_tracker_noise_arcsec: 0.0
  gyro_noise_rad_s: 0.0
  gyro_bias_rad_s:
  - 0.0
  - 0.0
  - 0.0
  seed: 0
  magnetometer_noise_nT: 0.0
controller:
  kind: pd
  K_nm: null
  P_nms: null
  Ki: null
  integral_limit: 1.0
  fdir:
    threshold_nm: null
    relative: 0.25
    persistence_s: null
  pid:
    K_nm: null
    P_nms: null
    Ki: null
    integral_limit: null
    gate_deg: 1.0
    min_gain: 0.3
    bias_time_s: null
    estimation_window_s: null
    persistence_s: null
    null_space_gain_nms: null
  residual_monitor:
    max_action_rate: 0.1
    time_s: 10.0
    rearm_deg: null
  momentum_management:
    gain_per_s: null
    wheel_speed_bias_rpm: 0.0
