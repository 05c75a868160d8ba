# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around cubesat-3u-orthogonal-backup
name: cubesat-3u-orthogonal-backup-held-out-0
spacecraft:
  inertia_kgm2:
  - - 0.017710385436807932
    - 0.0
    - 0.0
  - - 0.0
    - 0.018278522424535062
    - 0.0
  - - 0.0
    - 0.0
    - 0.003224168061041251
  mass_kg: 4.0
wheels:
  preset: null
  spin_axes:
  - - 0.9616934284565096
    - -0.1146811878273756
    - 0.24898589281737712
  - - 0.14553870898391638
    - 0.9833040890471888
    - -0.10923164674384925
  - - -0.2323020315254671
    - 0.14128444224889156
    - 0.9623276326322343
  - - 0.5051411321721093
    - 0.5830702766082366
    - 0.6362872693397804
  js_kgm2:
  - 1.400383032738174e-05
  - 1.400383032738174e-05
  - 1.400383032738174e-05
  - 1.400383032738174e-05
  max_speed_rpm: 6000.0
  max_torque_nm:
  - 0.000985983569657006
  - 0.000985983569657006
  - 0.000985983569657006
  - 0.000985983569657006
  min_torque_nm: 0.0
  initial_speed_rpm:
  - 0.0
  - 0.0
  - 0.0
  - 0.0
  friction:
    coulomb_nm: 0.0
    viscous_nms: 0.0
  backup:
  - 3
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
  - 1.0e-07
  - -1.0e-07
  - 5.0e-08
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
  - -0.002
  - 0.003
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
