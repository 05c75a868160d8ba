# drawn outside the fleet-wide policy's training spread (scripts/fleet_policy.py --seed 2026) around microsat-50kg-five-wheels-mtb
name: microsat-50kg-five-wheels-mtb-held-out-1
spacecraft:
  inertia_kgm2:
  - - 1.6019941182879107
    - 0.025186913420552393
    - -0.009967100141511115
  - - 0.025186913420552397
    - 1.2766857604094035
    - 0.014573565000691343
  - - -0.009967100141511115
    - 0.014573565000691343
    - 0.913128777019806
  mass_kg: 50.0
wheels:
  preset: null
  spin_axes:
  - - 0.8304150211823016
    - 0.18011101009015346
    - 0.5272294724682055
  - - 0.2210720951282301
    - 0.9066338151138483
    - 0.3593636793663529
  - - -0.6760990577495297
    - 0.5726734501473741
    - 0.4636110261916785
  - - -0.6212383979003461
    - -0.3602482113198701
    - 0.695905222868061
  - - 0.30983850740953844
    - -0.6028651419825802
    - 0.7352235849784422
  js_kgm2:
  - 0.0012583203088872476
  - 0.0012583203088872476
  - 0.0012583203088872476
  - 0.0012583203088872476
  - 0.0012583203088872476
  max_speed_rpm: 5000.0
  max_torque_nm:
  - 0.03852663526392767
  - 0.03852663526392767
  - 0.03852663526392767
  - 0.03852663526392767
  - 0.03852663526392767
  min_torque_nm: 0.0
  initial_speed_rpm:
  - 200.0
  - -150.0
  - 100.0
  - -200.0
  - 150.0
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
  - 5.0e-06
  - -4.0e-06
  - 3.0e-06
magnetorquers:
  directions_B:
  - - 1.0
    - 0.0
    - 0.0
  - - 0.0
    - 1.0
    - 0.0
  - - 0.0
    - 0.0
    - 1.0
  max_dipole_Am2: 5.0
magnetic_field:
  model: centered_dipole
  g10_nT: -30926.0
  g11_nT: -2318.0
  h11_nT: 5817.0
  radius_km: 6371.2
initial:
  sigma_BN:
  - 0.1
  - -0.1
  - 0.08
  omega_BN_B_rads:
  - 0.001
  - -0.002
  - 0.001
target:
  sigma_RN:
  - 0.0
  - 0.0
  - 0.0
  schedule: []
faults:
- wheel: 3
  kind: stuck_torque
  start_s: 1500.0
  end_s: null
  factor: null
  torque_nm: 0.006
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
  magnetometer_noise_nT: 50.0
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
