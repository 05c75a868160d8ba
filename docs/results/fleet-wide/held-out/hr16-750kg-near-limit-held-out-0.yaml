# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around hr16-750kg-near-limit
name: hr16-750kg-near-limit-held-out-0
spacecraft:
  inertia_kgm2:
  - - 1943.866973294279
    - 10.681204158753394
    - -6.533158941544504
  - - 10.681204158753395
    - 1690.3100710248739
    - 8.615651842219911
  - - -6.533158941544504
    - 8.615651842219911
    - 1317.4409465833742
  mass_kg: 750.0
wheels:
  preset: null
  spin_axes:
  - - 0.5696179590730769
    - 0.7277344454240401
    - 0.3820182687317291
  - - -0.5815608004903948
    - 0.6745288244606793
    - 0.4547503714178423
  - - -0.5121485367361059
    - -0.4433349523890117
    - 0.7356344175671082
  - - 0.6390302228273658
    - -0.3901293314256509
    - 0.662902314880995
  js_kgm2:
  - 0.16611638589392697
  - 0.16611638589392697
  - 0.16611638589392697
  - 0.16611638589392697
  max_speed_rpm: 6000.0
  max_torque_nm:
  - 0.3604577136607112
  - 0.3604577136607112
  - 0.3604577136607112
  - 0.3604577136607112
  min_torque_nm: 1.0e-05
  initial_speed_rpm:
  - 4800.0
  - -4600.0
  - 5000.0
  - -4500.0
  friction:
    coulomb_nm: 0.0005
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
  - 0.001
  - 0.001
  - 0.0005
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
  - 0.2
  - -0.3
  omega_BN_B_rads:
  - 0.001
  - 0.002
  - -0.002
target:
  sigma_RN:
  - 0.0
  - 0.0
  - 0.0
  schedule: []
faults:
- wheel: 0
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
