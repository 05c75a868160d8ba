# configs/direct/td3.yaml (plain TD3 on the paper's direct-torque MDP) with the guided start of
# configs/direct-guided/td3hd.yaml, so that the guided TD3-HD has a guided baseline (docs/td3hd.md "Guided start").
# Its task is the direct task at the default, finer observation scale with fine_pointing's linear rate term and
# 200,000 steps, the task its shipped policies were trained on (configs/direct/ observes at 1e-3 MRP and 1e-3 rad/s
# with a log rate term: docs/envs.md, "Observation scale of the direct task").
algo: td3
source: the paper's direct-torque MDP (configs/direct/td3.yaml) with a guided start (docs/td3hd.md, "Guided start")
scenario: scenarios/paper.yaml
n_envs: 64
env:
  redistribution: false
  reward: {kind: fine_pointing}
  action_map: cubic
  action_mode: direct
  null_space_gain_nms: 2.0e-5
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
policy: {actor: [256, 256], critic: [256, 256]}
training: {steps: 200000, checkpoint_every: 100000, eval_every: 100000, action_noise_std: 0.1,
           guide: {controller: pd-rate-limited, max_rate_deg_s: 0.8, noise_std: 0.1, bc_steps: 2000, critic_warmup_steps: 5000}}
