# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around paper
name: paper-held-out-0
spacecraft:
  inertia_kgm2:
  - - 0.17251536447530963
    - 0.0
    - 0.0
  - - 0.0
    - 0.4817215660731773
    - 0.0
  - - 0.0
    - 0.0
    - 0.3464272033290635
  mass_kg: 20.0
wheels:
  preset: null
  spin_axes:
  - - 0.6114905968182336
    - 0.7088051556551093
    - 0.35167385646308275
  - - -0.4982829410756277
    - 0.5807295014629391
    - 0.6437913922720844
  - - -0.33656585691087815
    - -0.5567244131638914
    - 0.7594612246515072
  - - 0.7732076809829831
    - -0.4286487589717213
    - 0.46734368884250554
  js_kgm2:
  - 0.0009107358679619768
  - 0.0009107358679619768
  - 0.0009107358679619768
  - 0.0009107358679619768
  max_speed_rpm: 1500.0
  max_torque_nm:
  - 0.0024758108714423317
  - 0.0024758108714423317
  - 0.0024758108714423317
  - 0.0024758108714423317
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
  - 2.0e-06
  - 2.0e-06
  - 1.0e-06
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
- wheel: 0
  kind: unresponsive
  start_s: 3000.0
  end_s: null
  factor: null
  torque_nm: null
  coulomb_nm: null
  viscous_nms: null
simulation:
  duration_s: 8000.0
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
  K_nm: 0.01
  P_nms: 0.045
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
