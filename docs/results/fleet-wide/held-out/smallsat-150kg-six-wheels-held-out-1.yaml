# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around smallsat-150kg-six-wheels
name: smallsat-150kg-six-wheels-held-out-1
spacecraft:
  inertia_kgm2:
  - - 7.110468029623368
    - 0.43912202413284196
    - -0.21222597664084156
  - - 0.43912202413284196
    - 20.33918350471137
    - 0.5897909254570454
  - - -0.21222597664084153
    - 0.5897909254570455
    - 15.20232928921661
  mass_kg: 150.0
wheels:
  preset: null
  spin_axes:
  - - 0.9681389692478843
    - 0.05725477398470942
    - 0.24378028443580874
  - - 0.518381641270262
    - 0.7935293216819576
    - 0.3187345127608899
  - - -0.31443150233151385
    - 0.7700586701550218
    - 0.5551058231190037
  - - -0.6974873179561418
    - 0.010313470930824726
    - 0.716522905152171
  - - -0.24772998997859652
    - -0.7259610767664427
    - 0.6415686768268163
  - - 0.5850831536231793
    - -0.702490425239507
    - 0.40519736646870247
  js_kgm2:
  - 0.003327218483855093
  - 0.003327218483855093
  - 0.003327218483855093
  - 0.003327218483855093
  - 0.003327218483855093
  - 0.003327218483855093
  max_speed_rpm: 6000.0
  max_torque_nm:
  - 0.049621235085345
  - 0.049621235085345
  - 0.049621235085345
  - 0.049621235085345
  - 0.049621235085345
  - 0.049621235085345
  min_torque_nm: 0.0
  initial_speed_rpm:
  - 0.0
  - 0.0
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
  - 3.0e-05
  - -2.0e-05
  - 2.0e-05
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
  - 0.001
  - -0.001
  - 0.0015
target:
  sigma_RN:
  - 0.0
  - 0.0
  - 0.0
  schedule: []
faults:
- wheel: 4
  kind: friction
  start_s: 1500.0
  end_s: null
  factor: null
  torque_nm: null
  coulomb_nm: 0.01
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
