# configs/direct/td3hd.yaml with the paper's own reward (eq. 8-11, units as docs/envs.md, plus the alive bonus r_alive
# that prices the end of an episode) instead of fine_pointing; everything else the same, including the observation
# scale of the direct task (sigma_resolution 1e-3, omega_resolution_rads 1e-3: docs/envs.md, "Observation scale of the
# direct task") and 500,000 env steps.
algo: td3hd
source: the paper's direct-torque MDP with the paper's reward (eq. 8-11 + the alive bonus); configs/direct/td3hd.yaml otherwise
scenario: scenarios/paper.yaml
n_envs: 64
env:
  redistribution: true
  reward: {kind: paper}
  action_map: cubic
  action_mode: direct
  null_space_gain_nms: 2.0e-5
  observation: {features: [wheel_availability], sigma_resolution: 1.0e-3, omega_resolution_rads: 1.0e-3}
  episode: {steps: 200, fault_probability: 0.5, fault_kinds: [unresponsive], max_initial_angle_deg: 60.0,
            initial_angle_distribution: log_uniform}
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
training: {steps: 500000, checkpoint_every: 100000, eval_every: 100000, action_noise_std: 0.1}
