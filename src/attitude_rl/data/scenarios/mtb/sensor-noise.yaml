# scenarios/sensor-noise.yaml with three magnetic torque bars (0.2 A m^2 each) dumping the wheel momentum through
# Basilisk's centered-dipole Earth field; everything else as there (the fault campaign of scenarios/mtb/).
# The paper's case with realistic attitude sensors: a star tracker with 10 arcsec (1 sigma per axis) noise and a
# gyro with 1e-5 rad/s (1 sigma per sample) noise and a constant bias of about 2-4 deg/h per axis.
name: sensor-noise-mtb
spacecraft: {inertia_kgm2: [[0.30, 0, 0], [0, 0.28, 0], [0, 0, 0.18]], mass_kg: 20.0}
wheels:
  spin_axes: pyramid
  js_kgm2: 4.67e-4
  max_speed_rpm: 1500
  max_torque_nm: 0.005
  min_torque_nm: 0.0
  initial_speed_rpm: [0, 0, 0, 0]
  friction: {coulomb_nm: 0.0, viscous_nms: 0.0}
  backup: []
magnetorquers: {directions_B: [[1, 0, 0], [0, 1, 0], [0, 0, 1]], max_dipole_Am2: 0.2}
magnetic_field: {model: centered_dipole}
orbit: {altitude_km: 500, eccentricity: 0.0, inclination_deg: 97.4, raan_deg: 0, arg_periapsis_deg: 0, true_anomaly_deg: 0}
disturbances: {gravity_gradient: true, constant_torque_nm: [2.0e-6, 2.0e-6, 1.0e-6]}
initial: {sigma_BN: [0.1, 0.05, -0.12], omega_BN_B_rads: [0.002, -0.003, 0.0015]}
target: {sigma_RN: [0, 0, 0]}
faults: [{wheel: 0, kind: unresponsive, start_s: 3000}]
simulation: {duration_s: 8000, dt_s: 0.1, control_period_s: 1.0, log_period_s: 1.0}
sensors: {star_tracker_noise_arcsec: 10.0, gyro_noise_rad_s: 1.0e-5, gyro_bias_rad_s: [1.0e-5, -2.0e-5, 1.5e-5], seed: 0,
          magnetometer_noise_nT: 100.0}   # a MEMS magnetometer
controller: {kind: pd, K_nm: 0.01, P_nms: 0.045, Ki: null}
