# configs/direct-guided/td3hd.yaml (the paper's direct-torque MDP, guided start) with one change: training.guide.anchor,
# the DWC reference held at the behaviour-cloned actor for the whole run (a per-wheel trust region around the clone)
# instead of a snapshot refreshed every 100 gradient steps (docs/td3hd.md, "Guided start").
# Its task is the direct task at the default, finer observation scale with fine_pointing's linear rate term and
# 200,000 steps, the task its shipped policies were trained on (configs/direct/ observes at 1e-3 MRP and 1e-3 rad/s
# with a log rate term: docs/envs.md, "Observation scale of the direct task").
algo: td3hd
source: configs/direct-guided/td3hd.yaml with the DWC reference anchored at the clone (docs/td3hd.md, "Guided start")
scenario: scenarios/paper.yaml
n_envs: 64
env:
  redistribution: true
  reward: {kind: fine_pointing}
  action_map: cubic
  action_mode: direct
  null_space_gain_nms: 2.0e-5
  observation: {features: [wheel_availability]}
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
training: {steps: 200000, checkpoint_every: 100000, eval_every: 100000, action_noise_std: 0.1,
           guide: {controller: pd-rate-limited, max_rate_deg_s: 0.8, noise_std: 0.1, bc_steps: 2000, critic_warmup_steps: 5000,
                   anchor: true}}
