# configs/flight/td3hd.yaml with the torque bars in the loop: the training spacecraft is
# scenarios/mtb/paper-24h.yaml's (the paper's with three 0.2 A m^2 bars); the pid-fdir base dumps the wheel
# momentum through them (docs/controllers.md), so the residual learns over the base it will fly with.
# Everything else as configs/flight/td3hd.yaml.
# Flight mode: TD3-HD as a residual over pid-fdir, the strongest classical controller (gated
# integral, FDIR, fault accommodation; control/classical.py). A zero residual is pid-fdir to the last bit, so the
# policy only has to learn where it can do better. Trained for the faults it will meet (point 2): all four fault
# kinds, any wheel, random times in the first half of 200-step episodes (faults mid-slew: initial errors up to 60 deg,
# log-uniform), noisy sensors drawn per episode up to the sensor-noise scenario's levels (star tracker 10 arcsec, gyro
# 1e-5 rad/s white noise, bias up to 2e-5 rad/s per axis), and a randomised truth (inertia +-20 % with principal axes
# turned up to 10 deg, torque limits +-10 %, disturbance x U(0, 3)) that the flight software does not know.
# The residual: +-0.25 of the torque limit (linear map: a cubic map has no gradient at zero, where a residual over
# pid-fdir starts), on the wheels pid-fdir uses, scheduled on the measured pointing error: none below 0.02 deg (7x
# the star tracker's noise: fine pointing stays pid-fdir's, which is at the sensors' limit there; an ungated residual
# measured 0.003-0.004 deg post-fault RMS on the paper case against pid-fdir's 7e-05, docs/controllers.md), all of it
# above 0.2 deg. The reward charges the applied residual itself (effort 0.1 mean(a^2), action rate 1.0 mean(da^2):
# CAPS-style smoothness), not the base's torques. No action-layer null-space damping and no eq. 7: pid-fdir
# allocates over the wheels its FDIR keeps, and its own momentum management (controller.pid.null_space_gain_nms,
# 1e-5 N m s on the paper vehicle) damps whatever null-space wheel speed the residual leaves.
# Learner settings as configs/td3hd.yaml (64 parallel episodes, batch 128, UTD 1/16); learning_starts 13,440 (HER
# needs a finished 200-step episode of every env).
algo: td3hd
source: paper Table 1 + docs/td3hd.md choices; flight mode docs/controllers.md
scenario: scenarios/mtb/paper-24h.yaml
n_envs: 64
env:
  redistribution: false
  reward: {kind: fine_pointing, effort_weight: 0.1, action_rate_weight: 1.0}
  action_map: linear
  action_mode: residual
  residual_base: pid-fdir
  residual_scale: 0.25
  residual_gate_deg: [0.02, 0.2]
  observation: {features: [wheel_availability, wheel_speeds]}
  episode: {steps: 200, fault_probability: 0.75, fault_kinds: [unresponsive, degraded, stuck_torque, friction],
            fault_time_fraction: [0.0, 0.5], max_initial_angle_deg: 60.0, initial_angle_distribution: log_uniform,
            max_star_tracker_noise_arcsec: 10.0, max_gyro_noise_rad_s: 1.0e-5, max_gyro_bias_rad_s: 2.0e-5,
            inertia_variation: 0.2, inertia_axis_deg: 10.0, torque_limit_variation: 0.1, disturbance_scale: [0.0, 3.0]}
hyperparameters:
  learning_rate: 3.0e-4
  buffer_size: 1000000
  batch_size: 128
  policy_delay: 2
  learning_starts: 13440
  train_freq: 1
  gradient_steps: 4
  gamma: 0.99
  tau: 0.005
policy: {actor: [256], critic: [256, 256]}
her: {enabled: true, n_sampled_goal: 4, goal_selection_strategy: future}
dwc: {enabled: true, eps: 0.2, alpha_is: 1.0, penalty_target: 0.1, reference: snapshot, reference_refresh: 100}
training: {steps: 500000, checkpoint_every: 100000, eval_every: 250000, eval_duration_s: 8000, action_noise_std: 0.1}
