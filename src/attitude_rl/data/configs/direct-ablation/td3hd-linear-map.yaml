# Ablation of configs/direct/td3hd.yaml (towards the stretch goal of the direct task, below pd-fdir's 0.0695 deg after
# the fault): the linear action map instead of the cubic one, everything else the same. The hypothesis: the cubic
# map's local gain 3 a^2 tau_max vanishes near zero torque, and the plain TD3-HD's attitude gain near the target was
# 0.005 N m per MRP (half the PD's 0.01; central differences as in docs/envs.md), which sets its steady error under the
# constant disturbance. Measured (seed 0, 500,000 steps, 300 s, deterministic path on the paper case): 0.0365 deg before the
# fault (the cubic map: 0.079; the PD 0.0697), 0.401 deg after it (the cubic map: 0.132): finer pointing, worse
# fault handling. Not adopted; docs/policies.md.
algo: td3hd
source: the paper's direct-torque MDP; paper Table 1 + docs/td3hd.md choices
scenario: scenarios/paper.yaml
n_envs: 64
env:
  redistribution: true
  reward: {kind: fine_pointing, rate_term: log}
  action_map: linear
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
