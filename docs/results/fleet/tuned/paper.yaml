# The source paper's case: small LEO satellite, four pyramid wheels, RW0 unresponsive at t = 3000 s,
# telemetry over 8000 s. Numbers the paper does not give (inertia, torque limit, gains, initial state) are
# our documented choices (docs/truth-model.md).
# controller.pid: tuned by `attitude-rl tune --scenario src/attitude_rl/data/scenarios/paper.yaml --controller pid-fdir --seeds 100,101,102 --cases 24` (attitude_rl.experiments.tune).
name: paper-rw0-fault
spacecraft:
  inertia_kgm2:
  - [0.3, 0, 0]
  - [0, 0.28, 0]
  - [0, 0, 0.18]
  mass_kg: 20.0
wheels:
  spin_axes: pyramid
  js_kgm2: 0.000467
  max_speed_rpm: 1500
  max_torque_nm: 0.005
  min_torque_nm: 0.0
  initial_speed_rpm: [0, 0, 0, 0]
  friction: {coulomb_nm: 0.0, viscous_nms: 0.0}
  backup: []
orbit: {altitude_km: 500, eccentricity: 0.0, inclination_deg: 97.4, raan_deg: 0, arg_periapsis_deg: 0, true_anomaly_deg: 0}
disturbances:
  gravity_gradient: true
  constant_torque_nm: [2.0e-06, 2.0e-06, 1.0e-06]
initial:
  sigma_BN: [0.1, 0.05, -0.12]
  omega_BN_B_rads: [0.002, -0.003, 0.0015]
target:
  sigma_RN: [0, 0, 0]
faults:
- {wheel: 0, kind: unresponsive, start_s: 3000}
simulation: {duration_s: 8000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller:
  kind: pd
  K_nm: 0.01
  P_nms: 0.045
  Ki: null
  pid: {K_nm: 0.08, P_nms: 0.2, Ki: 0.1, integral_limit: 0.01}
