# configs/direct/ppo.yaml with the paper's own reward (eq. 8-11, units as docs/envs.md, plus the alive bonus r_alive
# that prices the end of an episode) instead of fine_pointing; everything else the same, including the observation
# scale of the direct task (sigma_resolution 1e-3, omega_resolution_rads 1e-3: docs/envs.md, "Observation scale of the
# direct task") and 500,000 env steps.
algo: ppo
source: the paper's direct-torque MDP with the paper's reward (eq. 8-11 + the alive bonus); configs/direct/ppo.yaml otherwise
scenario: scenarios/paper.yaml
n_envs: 16
env:
  redistribution: false
  reward: {kind: paper}
  action_map: cubic
  action_mode: direct
  observation: {sigma_resolution: 1.0e-3, omega_resolution_rads: 1.0e-3}
  null_space_gain_nms: 2.0e-5
  episode: {steps: 200, fault_probability: 0.5, fault_kinds: [unresponsive], max_initial_angle_deg: 60.0,
            initial_angle_distribution: log_uniform}
hyperparameters:
  learning_rate: 3.0e-4
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  clip_range: 0.2
  ent_coef: 0.0
policy: {net_arch: [256, 256]}
training: {steps: 500000, checkpoint_every: 100000, eval_every: 250000}
