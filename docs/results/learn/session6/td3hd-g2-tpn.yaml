# docs/results/learn/session5/td3hd-g2.yaml (configs/td3hd.yaml with UTD 1/32) with target_policy_noise 0.1, target_noise_clip 0.25: a session-6 probe for time to the bar.
algo: td3hd
source: paper Table 1 + docs/td3hd.md choices
scenario: scenarios/paper.yaml
n_envs: 64
env:
  redistribution: true
  reward: {kind: fine_pointing}
  action_map: cubic
  action_mode: residual
  residual_scale: 0.25
  null_space_gain_nms: 2.0e-5
  observation: {features: [wheel_availability]}
  episode: {fault_probability: 0.5, fault_kinds: [unresponsive], max_initial_angle_deg: 60.0,
            initial_angle_distribution: log_uniform}
hyperparameters:
  learning_rate: 3.0e-4
  buffer_size: 1000000
  batch_size: 128
  policy_delay: 2
  learning_starts: 7040
  train_freq: 1
  gradient_steps: 2
  gamma: 0.99
  tau: 0.005
  target_policy_noise: 0.1
  target_noise_clip: 0.25
policy: {actor: [256], critic: [256, 256]}
her: {enabled: true, n_sampled_goal: 4, goal_selection_strategy: future}
dwc: {enabled: true, eps: 0.2, alpha_is: 1.0, penalty_target: 0.1, reference: snapshot, reference_refresh: 100}
training: {steps: 500000, checkpoint_every: 100000, eval_every: 250000, eval_duration_s: 8000, action_noise_std: 0.1}
