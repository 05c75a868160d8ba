# A 50 kg microsatellite (60 cm class) with five wheels on a cone 35 deg above the xy plane, all in use, and three
# magnetic torque bars that dump the wheels' momentum: the class of microsatellite wheels (20 mN m, 0.4 N m s at
# 5000 rpm; e.g. Rocket Lab RW-0.06 / RW-0.4-class data sheets, rounded) and 5 A m^2 bars. RW3 stuck at a third of
# its torque limit.
# controller.pid: tuned by `attitude-rl tune --scenario src/attitude_rl/data/scenarios/fleet/microsat-50kg-five-wheels-mtb.yaml --controller pid-fdir --seeds 100,101,102 --cases 24` (attitude_rl.experiments.tune).
name: microsat-50kg-rw3-stuck
spacecraft:
  inertia_kgm2:
  - [3.1, 0.05, -0.02]
  - [0.05, 2.6, 0.03]
  - [-0.02, 0.03, 1.9]
  mass_kg: 50.0
wheels:
  spin_axes:
  - [0.819152044289, 0.0, 0.573576436351]
  - [0.253131902662, 0.779059889558, 0.573576436351]
  - [-0.662707924807, 0.481485491018, 0.573576436351]
  - [-0.662707924807, -0.481485491018, 0.573576436351]
  - [0.253131902662, -0.779059889558, 0.573576436351]
  js_kgm2: 0.00076
  max_speed_rpm: 5000
  max_torque_nm: 0.02
  initial_speed_rpm: [200, -150, 100, -200, 150]
magnetorquers:
  directions_B:
  - [1, 0, 0]
  - [0, 1, 0]
  - [0, 0, 1]
  max_dipole_Am2: 5.0
sensors: {magnetometer_noise_nT: 50.0, seed: 0}
disturbances:
  gravity_gradient: true
  constant_torque_nm: [5.0e-06, -4.0e-06, 3.0e-06]
initial:
  sigma_BN: [0.1, -0.1, 0.08]
  omega_BN_B_rads: [0.001, -0.002, 0.001]
faults:
- {wheel: 3, kind: stuck_torque, torque_nm: 0.006, start_s: 1500}
simulation: {duration_s: 4000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller:
  pid: {K_nm: 1.5026043804239033, P_nms: 2.8148447962353877, Ki: 0.028446379645340532, integral_limit: 0.011728519984314118}
