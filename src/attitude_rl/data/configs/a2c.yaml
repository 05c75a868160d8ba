# A2C baseline on the vectorised env. Source: SB3 / rl-zoo3 A2C defaults (n_steps 5 per env, lr 7e-4,
# gamma 0.99, RMSprop), 16 envs.
# Task settings shared by the four shipped policies (docs/envs.md, "Training settings of the shipped
# policies"): residual actions over the fault-unaware PD (+- 0.25 of the torque limit), fine_pointing reward (the paper's reward has no gradient below 0.25 deg), cubic action map (torque
# resolution near zero), Basilisk rwNullSpace damping on the action layer (a per-wheel policy leaves a null-space
# torque that saturates the wheels over 8000 s), initial errors log-uniform in [0.01, 60] deg (the paper
# scenario starts 37 deg off; fine pointing is trained as much as slewing).
algo: a2c
source: SB3 / rl-zoo3 A2C defaults
scenario: scenarios/paper.yaml
n_envs: 16
env:
  redistribution: false
  reward: {kind: fine_pointing}
  action_map: cubic
  action_mode: residual
  residual_scale: 0.25
  null_space_gain_nms: 2.0e-5
  episode: {fault_probability: 0.5, fault_kinds: [unresponsive], max_initial_angle_deg: 60.0,
            initial_angle_distribution: log_uniform}
hyperparameters:
  learning_rate: 7.0e-4
  n_steps: 5
  gamma: 0.99
  gae_lambda: 1.0
  ent_coef: 0.0
policy: {net_arch: [256, 256]}
training: {steps: 500000, checkpoint_every: 50000, eval_every: 250000}
