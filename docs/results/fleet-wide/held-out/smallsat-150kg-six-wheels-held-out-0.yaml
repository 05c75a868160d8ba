# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around smallsat-150kg-six-wheels
name: smallsat-150kg-six-wheels-held-out-0
spacecraft:
  inertia_kgm2:
  - - 19.553298689870868
    - 0.686654836005088
    - -0.18848240964011506
  - - 0.686654836005088
    - 18.08498675673921
    - 0.29785286902380603
  - - -0.18848240964011503
    - 0.29785286902380603
    - 4.360465532557616
  mass_kg: 150.0
wheels:
  preset: null
  spin_axes:
  - - 0.6923886227873461
    - -0.08799559303345719
    - 0.7161387928616438
  - - 0.33417250386805736
    - 0.6963072085171554
    - 0.6352046985229249
  - - -0.49582363661841206
    - 0.7710378635831501
    - 0.39957419122313786
  - - -0.9676036581860656
    - 0.06146571709857465
    - 0.24487777826193527
  - - -0.6093875392666985
    - -0.7228370844520303
    - 0.3258118726003804
  - - 0.22060860121977094
    - -0.797567739518025
    - 0.5614423799001675
  js_kgm2:
  - 0.014074499193796445
  - 0.014074499193796445
  - 0.014074499193796445
  - 0.014074499193796445
  - 0.014074499193796445
  - 0.014074499193796445
  max_speed_rpm: 6000.0
  max_torque_nm:
  - 0.1825376224242256
  - 0.1825376224242256
  - 0.1825376224242256
  - 0.1825376224242256
  - 0.1825376224242256
  - 0.1825376224242256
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
