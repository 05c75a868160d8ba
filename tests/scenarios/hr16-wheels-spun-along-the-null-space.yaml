# A 750 kg vehicle with HR16-class wheels drawn around scenarios/fleet/hr16-750kg-near-limit.yaml (factors up to 3,
# axes turned up to 30 deg): weaker wheels (0.075 N m, J_s 0.222 kg m^2) started near +-5000 rpm, mostly along the
# pyramid's null space. pid-fdir's null-space damping (derived J_s / K = 47 s) then asks each wheel for about
# 30 times its torque limit; the attitude loop must keep its torque all the same (tests/test_pid.py).
name: hr16-wheels-spun-along-the-null-space
spacecraft:
  inertia_kgm2:
  - - 1218.4745385124065
    - 6.723439149676201
    - -6.011983521290807
  - - 6.723439149676201
    - 1068.4617675902505
    - 7.961667628824542
  - - -6.011983521290806
    - 7.961667628824542
    - 1779.796526781713
  mass_kg: 750.0
wheels:
  preset: null
  spin_axes:
  - - 0.5991758926918348
    - 0.5988760809278351
    - 0.5313526976589656
  - - -0.5537354830605922
    - 0.5837584764214362
    - 0.5938038868227257
  - - -0.537109292995284
    - -0.5704942085161953
    - 0.6213291924797886
  - - 0.615802082757143
    - -0.5553766040097964
    - 0.5588780033160285
  js_kgm2:
  - 0.2217902625088471
  - 0.2217902625088471
  - 0.2217902625088471
  - 0.2217902625088471
  max_speed_rpm: 6000.0
  max_torque_nm:
  - 0.07517068781469324
  - 0.07517068781469324
  - 0.07517068781469324
  - 0.07517068781469324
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
    max_action_rate: 0.15
    time_s: 10.0
    rearm_deg: null
  momentum_management:
    gain_per_s: null
    wheel_speed_bias_rpm: 0.0
env:
  observation:
    features: []
    sigma_resolution: 4.363e-05
    omega_resolution_rads: null
    omega_full_scale_rads: null
  reward:
    kind: paper
    rate_limit_deg_s: null
    rate_penalty: -10.0
    accuracy_deg: 0.25
    accuracy_bonus: 0.01
    effort_weight: 0.01
    action_rate_weight: 0.0
    rate_term: linear
    rate_resolution_deg_s: null
    alive_bonus: null
  episode:
    mode: train
    steps: null
    max_initial_angle_deg: 30.0
    initial_angle_distribution: uniform
    min_initial_angle_deg: 0.01
    max_initial_rate_deg_s: null
    max_initial_wheel_speed_rpm: null
    fault_probability: 0.5
    fault_kinds:
    - unresponsive
    fault_time_fraction:
    - 0.0
    - 1.0
    random_orbit_phase: true
    max_star_tracker_noise_arcsec: 0.0
    max_gyro_noise_rad_s: 0.0
    max_gyro_bias_rad_s: 0.0
    inertia_variation: 0.0
    inertia_axis_deg: 0.0
    torque_limit_variation: 0.0
    disturbance_scale:
    - 1.0
    - 1.0
  termination:
    max_rate_deg_s: null
    wheel_speed_fraction: null
  redistribution: false
  backup_handover: failed_torque
  null_space_gain_nms: null
  in_reference_units: false
  action_map: linear
  action_map_exponent: null
  torque_authority: null
  action_hold_steps: null
  disturbance_rejection_s: null
  action_mode: direct
  residual_base: pd
  residual_scale: 0.25
  residual_gate_deg: null
