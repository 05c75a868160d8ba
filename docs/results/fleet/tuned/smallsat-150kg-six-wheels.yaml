# A 150 kg small satellite (1 m class, products of inertia from deployed panels) with six wheels on a cone 30 deg
# above the xy plane, 60 deg apart, all in use: the class of small-satellite wheels (0.1 N m, 4 N m s at 6000 rpm;
# e.g. Rocket Lab RW-4 / Collins RSI-4-class data sheets, rounded). RW4 with extra Coulomb friction (a bearing going
# bad).
# controller.pid: tuned by `attitude-rl tune --scenario src/attitude_rl/data/scenarios/fleet/smallsat-150kg-six-wheels.yaml --controller pid-fdir --seeds 100,101,102 --cases 24` (attitude_rl.experiments.tune).
name: smallsat-150kg-rw4-friction
spacecraft:
  inertia_kgm2:
  - [12.0, 0.4, -0.2]
  - [0.4, 10.0, 0.3]
  - [-0.2, 0.3, 8.0]
  mass_kg: 150.0
wheels:
  spin_axes:
  - [0.866025403784, 0.0, 0.5]
  - [0.433012701892, 0.75, 0.5]
  - [-0.433012701892, 0.75, 0.5]
  - [-0.866025403784, 0.0, 0.5]
  - [-0.433012701892, -0.75, 0.5]
  - [0.433012701892, -0.75, 0.5]
  js_kgm2: 0.0064
  max_speed_rpm: 6000
  max_torque_nm: 0.1
  initial_speed_rpm: [0, 0, 0, 0, 0, 0]
disturbances:
  gravity_gradient: true
  constant_torque_nm: [3.0e-05, -2.0e-05, 2.0e-05]
initial:
  sigma_BN: [0.1, 0.05, -0.12]
  omega_BN_B_rads: [0.001, -0.001, 0.0015]
faults:
- {wheel: 4, kind: friction, coulomb_nm: 0.01, start_s: 1500}
simulation: {duration_s: 4000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller:
  pid: {K_nm: 8.632246198600505, P_nms: 13.797782698965555, Ki: 0.006801371157956563, integral_limit: 0.05749076124568981}
