# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around cubesat-6u-pyramid30
name: cubesat-6u-pyramid30-held-out-0
spacecraft:
  inertia_kgm2:
  - - 0.0667382045755511
    - 0.0015672368421122144
    - -0.0019648713035338994
  - - 0.0015672368421122147
    - 0.06297569328690485
    - 0.0010766412339801173
  - - -0.0019648713035338994
    - 0.0010766412339801173
    - 0.11135877243341041
  mass_kg: 12.0
wheels:
  preset: null
  spin_axes:
  - - 0.7148692389990624
    - 0.46724295425051054
    - 0.520236477802313
  - - -0.4941441483247056
    - 0.49641294357780064
    - 0.7137196579364159
  - - -0.5663965145865791
    - -0.6956110271022449
    - 0.4419505484077771
  - - 0.6426168727371889
    - -0.724781016429535
    - 0.24846736827367413
  js_kgm2:
  - 4.749396196017172e-05
  - 4.749396196017172e-05
  - 4.749396196017172e-05
  - 4.749396196017172e-05
  max_speed_rpm: 6000.0
  max_torque_nm:
  - 0.011856611092007922
  - 0.011856611092007922
  - 0.011856611092007922
  - 0.011856611092007922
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
