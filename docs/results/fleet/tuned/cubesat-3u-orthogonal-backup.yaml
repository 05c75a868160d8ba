# A 3U CubeSat (4 kg, 10 x 10 x 34 cm: 5:1 inertia about its long axis z) with three orthogonal wheels and a
# skewed fourth one along (1, 1, 1)/sqrt(3) kept idle as the backup: the class of 3U ADCS units (2 mN m, 15 mN m s
# at 6000 rpm; e.g. Blue Canyon RWp015 / CubeSpace CW0057-class data sheets, rounded). RW0 unresponsive: the FDIR
# must find it and switch the backup in (without it the body has no torque about x).
# controller.pid: tuned by `attitude-rl tune --scenario src/attitude_rl/data/scenarios/fleet/cubesat-3u-orthogonal-backup.yaml --controller pid-fdir --seeds 100,101,102 --cases 24` (attitude_rl.experiments.tune).
name: cubesat-3u-rw0-fault
spacecraft:
  inertia_kgm2:
  - [0.035, 0.0, 0.0]
  - [0.0, 0.034, 0.0]
  - [0.0, 0.0, 0.007]
  mass_kg: 4.0
wheels:
  spin_axes:
  - [1, 0, 0]
  - [0, 1, 0]
  - [0, 0, 1]
  - [0.5773502691896258, 0.5773502691896258, 0.5773502691896258]
  js_kgm2: 2.4e-05
  max_speed_rpm: 6000
  max_torque_nm: 0.002
  initial_speed_rpm: [0, 0, 0, 0]
  backup: [3]
disturbances:
  gravity_gradient: true
  constant_torque_nm: [1.0e-07, -1.0e-07, 5.0e-08]
initial:
  sigma_BN: [0.1, 0.05, -0.12]
  omega_BN_B_rads: [0.002, -0.002, 0.003]
faults:
- {wheel: 0, kind: unresponsive, start_s: 1500}
simulation: {duration_s: 4000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller:
  pid: {K_nm: 0.0031111111111111114, P_nms: 0.007777777777777778, Ki: 2.571428571428572, integral_limit: 0.002000000000000001}
