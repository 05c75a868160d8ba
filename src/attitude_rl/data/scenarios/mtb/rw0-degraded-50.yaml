# scenarios/rw0-degraded-50.yaml with three magnetic torque bars (0.2 A m^2 each) dumping the wheel momentum through
# Basilisk's centered-dipole Earth field; everything else as there (the fault campaign of scenarios/mtb/).
# The paper's case with RW0 degraded to 50 % of its torque at t = 3000 s instead of unresponsive.
name: rw0-degraded-50-mtb
spacecraft: {inertia_kgm2: [[0.30, 0, 0], [0, 0.28, 0], [0, 0, 0.18]], mass_kg: 20.0}
wheels:
  spin_axes: pyramid        # or a list of unit vectors in B; pyramid = (1,1,1),(-1,1,1),(-1,-1,1),(1,-1,1) over sqrt(3)
  js_kgm2: 4.67e-4
  max_speed_rpm: 1500
  max_torque_nm: 0.005
  min_torque_nm: 0.0
  initial_speed_rpm: [0, 0, 0, 0]
  friction: {coulomb_nm: 0.0, viscous_nms: 0.0}
  backup: []                # wheel indices kept idle until a fault is detected
magnetorquers: {directions_B: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], max_dipole_Am2: 0.2}
magnetic_field: {model: centered_dipole}
orbit: {altitude_km: 500, eccentricity: 0.0, inclination_deg: 97.4, raan_deg: 0, arg_periapsis_deg: 0, true_anomaly_deg: 0}
disturbances: {gravity_gradient: true, constant_torque_nm: [2.0e-6, 2.0e-6, 1.0e-6]}
initial: {sigma_BN: [0.1, 0.05, -0.12], omega_BN_B_rads: [0.002, -0.003, 0.0015]}
target: {sigma_RN: [0, 0, 0]}   # later: a schedule of re-targets
faults: [{wheel: 0, kind: degraded, factor: 0.5, start_s: 3000}]
simulation: {duration_s: 8000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
controller: {kind: pd, K_nm: 0.01, P_nms: 0.045, Ki: null}
