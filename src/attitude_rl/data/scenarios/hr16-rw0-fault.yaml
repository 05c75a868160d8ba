# The paper's fault on a spacecraft sized for Honeywell HR16 wheels (Basilisk's rwFactory preset, 50 N m s):
# Basilisk's own example inertia and gains (scenarioAttitudeFeedbackRW: K = 3.5, P = 30).
name: hr16-rw0-fault
spacecraft: {inertia_kgm2: [[900, 0, 0], [0, 800, 0], [0, 0, 600]], mass_kg: 750.0}
wheels:
  preset: honeywell-hr16-50
  spin_axes: pyramid
  initial_speed_rpm: [100, 200, 300, 0]
  backup: []
orbit: {altitude_km: 500, eccentricity: 0.0, inclination_deg: 97.4, raan_deg: 0, arg_periapsis_deg: 0, true_anomaly_deg: 0}
disturbances: {gravity_gradient: true, constant_torque_nm: [1.0e-3, 1.0e-3, 5.0e-4]}
initial: {sigma_BN: [0.1, 0.2, -0.3], omega_BN_B_rads: [0.001, 0.01, -0.01]}
target: {sigma_RN: [0, 0, 0]}
faults: [{wheel: 0, kind: unresponsive, start_s: 3000}]
simulation: {duration_s: 8000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
# pid-fdir on this vehicle: a hand-picked block (without it the vehicle-derived defaults apply, docs/controllers.md):
# the PD gains above plus the gated integral, Ki picked by hand on this scenario among 3e-5, 1e-4, 3e-4, 1e-3, 3e-3
# (post-fault RMS 0.118, 0.044, 0.015, 0.29, 1.9 deg; pd-fdir 0.16).
controller: {kind: pd, K_nm: 3.5, P_nms: 30.0, Ki: null,
             pid: {K_nm: 3.5, P_nms: 30.0, Ki: 3.0e-4, integral_limit: 0.5}}
