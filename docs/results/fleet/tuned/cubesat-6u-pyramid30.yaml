# A 6U CubeSat (12 kg, 10 x 22 x 34 cm, products of inertia from an off-centre payload) with four wheels in a
# pyramid whose spin axes are 30 deg above the xy plane (more torque about x and y than about z): the class of 6U
# wheels (6 mN m, 50 mN m s at 6000 rpm; e.g. Blue Canyon RWp050-class data sheets, rounded). RW2 unresponsive.
# controller.pid: tuned by `attitude-rl tune --scenario src/attitude_rl/data/scenarios/fleet/cubesat-6u-pyramid30.yaml --controller pid-fdir --seeds 100,101,102 --cases 24` (attitude_rl.experiments.tune).
name: cubesat-6u-rw2-fault
spacecraft:
  inertia_kgm2:
  - [0.14, 0.003, -0.002]
  - [0.003, 0.11, 0.001]
  - [-0.002, 0.001, 0.055]
  mass_kg: 12.0
wheels:
  spin_axes:
  - [0.612372435696, 0.612372435696, 0.5]
  - [-0.612372435696, 0.612372435696, 0.5]
  - [-0.612372435696, -0.612372435696, 0.5]
  - [0.612372435696, -0.612372435696, 0.5]
  js_kgm2: 8.0e-05
  max_speed_rpm: 6000
  max_torque_nm: 0.006
  initial_speed_rpm: [0, 0, 0, 0]
disturbances:
  gravity_gradient: true
  constant_torque_nm: [5.0e-07, 5.0e-07, -3.0e-07]
initial:
  sigma_BN: [0.1, 0.05, -0.12]
  omega_BN_B_rads: [0.002, -0.003, 0.0015]
faults:
- {wheel: 2, kind: unresponsive, start_s: 1500}
simulation: {duration_s: 4000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller:
  pid: {K_nm: 0.02441427879105854, P_nms: 0.06103569697764635, Ki: 0.32767709701627196, integral_limit: 0.010195875394089804}
