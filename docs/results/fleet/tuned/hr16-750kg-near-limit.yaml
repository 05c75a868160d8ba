# A 750 kg spacecraft (Basilisk's scenarioAttitudeFeedbackRW inertia with products added) with four Honeywell HR16
# wheels (Basilisk's rwFactory preset: 0.2 N m, 50 N m s at 6000 rpm, Coulomb friction 5e-4 N m) in the standard
# pyramid, started near their speed limit (75-85 % of 6000 rpm, momentum left from a long slew campaign). RW0
# unresponsive: the three left must hold the pointing with the momentum margin they have.
# controller.pid: tuned by `attitude-rl tune --scenario src/attitude_rl/data/scenarios/fleet/hr16-750kg-near-limit.yaml --controller pid-fdir --seeds 100,101,102 --cases 24` (attitude_rl.experiments.tune).
name: hr16-750kg-rw0-fault-near-limit
spacecraft:
  inertia_kgm2:
  - [900.0, 5.0, -3.0]
  - [5.0, 800.0, 4.0]
  - [-3.0, 4.0, 600.0]
  mass_kg: 750.0
wheels:
  preset: honeywell-hr16-50
  spin_axes: pyramid
  initial_speed_rpm: [4800, -4600, 5000, -4500]
disturbances:
  gravity_gradient: true
  constant_torque_nm: [0.001, 0.001, 0.0005]
initial:
  sigma_BN: [0.1, 0.2, -0.3]
  omega_BN_B_rads: [0.001, 0.002, -0.002]
faults:
- {wheel: 0, kind: unresponsive, start_s: 1500}
simulation: {duration_s: 4000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller:
  pid: {K_nm: 3.0529632120873065, P_nms: 71.3254674323959, Ki: 3.0005600484727966e-05, integral_limit: 3.5662733716197947}
