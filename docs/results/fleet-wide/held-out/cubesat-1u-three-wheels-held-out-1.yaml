# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around cubesat-1u-three-wheels
name: cubesat-1u-three-wheels-held-out-1
spacecraft:
  inertia_kgm2:
  - - 0.004355227543256584
    - 3.721738700320813e-05
    - 0.0
  - - 3.721738700320813e-05
    - 0.0036733549125403994
    - 1.0317140845458141e-05
  - - 0.0
    - 1.0317140845458141e-05
    - 0.0011561887077611958
  mass_kg: 1.3
wheels:
  preset: null
  spin_axes:
  - - 0.9899891362727745
    - 0.06991898372513136
    - 0.12260850613530319
  - - -0.09032181654623866
    - 0.9813540934199189
    - 0.1696647069480175
  - - -0.1084595755001534
    - -0.17904043968560251
    - 0.977845100943658
  js_kgm2:
  - 3.039562106849026e-06
  - 3.039562106849026e-06
  - 3.039562106849026e-06
  max_speed_rpm: 8000.0
  max_torque_nm:
  - 0.001161089035282271
  - 0.001161089035282271
  - 0.001161089035282271
  min_torque_nm: 0.0
  initial_speed_rpm:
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
  - 2.0e-08
  - -1.5e-08
  - 1.0e-08
magnetorquers: null
magnetic_field:
  model: centered_dipole
  g10_nT: -30926.0
  g11_nT: -2318.0
  h11_nT: 5817.0
  radius_km: 6371.2
initial:
  sigma_BN:
  - 0.08
  - -0.05
  - 0.1
  omega_BN_B_rads:
  - 0.003
  - -0.002
  - 0.002
target:
  sigma_RN:
  - 0.0
  - 0.0
  - 0.0
  schedule: []
faults:
- wheel: 1
  kind: degraded
  start_s: 1500.0
  end_s: null
  factor: 0.4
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
