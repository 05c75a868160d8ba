# A 1U CubeSat (1.3 kg, 10 cm cube: I = m (a^2 + a^2) / 12 about each axis, rounded, small products from the
# layout) with three orthogonal wheels and no redundancy: the class of 1U wheel packs (2 mN m, about 5 mN m s at
# 8000 rpm; e.g. Sinclair RW-0.003/CubeSpace CW0017-class data sheets, rounded up to the fleet's 2 mN m floor).
# Three wheels cannot lose one: the fault is a wheel degraded to 40 % of its torque (bearing wear, a motor
# driver brown-out), which the flight software must fly through with the wheel it has.
# controller.pid: tuned by `attitude-rl tune --scenario src/attitude_rl/data/scenarios/fleet/cubesat-1u-three-wheels.yaml --controller pid-fdir --seeds 100,101,102 --cases 24` (attitude_rl.experiments.tune).
name: cubesat-1u-rw1-degraded
spacecraft:
  inertia_kgm2:
  - [0.0022, 2.0e-05, 0.0]
  - [2.0e-05, 0.0021, 1.0e-05]
  - [0.0, 1.0e-05, 0.0019]
  mass_kg: 1.3
wheels:
  spin_axes:
  - [1, 0, 0]
  - [0, 1, 0]
  - [0, 0, 1]
  js_kgm2: 6.0e-06
  max_speed_rpm: 8000
  max_torque_nm: 0.002
  initial_speed_rpm: [0, 0, 0]
disturbances:
  gravity_gradient: true
  constant_torque_nm: [2.0e-08, -1.5e-08, 1.0e-08]
initial:
  sigma_BN: [0.08, -0.05, 0.1]
  omega_BN_B_rads: [0.003, -0.002, 0.002]
faults:
- {wheel: 1, kind: degraded, factor: 0.4, start_s: 1500}
simulation: {duration_s: 4000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller:
  pid: {K_nm: 0.0008442212972498747, P_nms: 0.002110553243124687, Ki: 9.476188324152336, integral_limit: 0.003468484432574981}
