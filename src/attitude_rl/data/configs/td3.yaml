# TD3 on 64 parallel episodes of the batched simulator (the training-at-scale path; configs/td3-paper.yaml is the
# paper-faithful single-env setting). Changes from td3-paper.yaml: n_envs 64, the paper's batch of 128 with 4 gradient
# steps per batched env step (update-to-data ratio 1/16; a first setting, UTD 1/64 at batch 512, gave 0.14 and 1.2 deg
# post-fault RMS on the paper case after 500,000 steps for TD3-HD seeds 1 and 0: training here is update-bound, so
# more, cheaper updates), learning_starts 5000. Everything else as td3-paper.yaml:
# Plain TD3 baseline (paper section 5: SB3 TD3 with an MLP policy, no redistribution). Source: the paper's
# Table 1 values where they apply to TD3 (lr 3e-4, buffer 1e6, batch 128, policy delay 2, 256 hidden units),
# SB3 / rl-zoo TD3 defaults otherwise (gamma 0.99, tau 0.005, train_freq 1, gradient_steps 1).
# Task settings shared by the four shipped policies (docs/envs.md, "Training settings of the shipped
# policies"): residual actions over the fault-unaware PD (+- 0.25 of the torque limit), fine_pointing reward (the paper's reward has no gradient below 0.25 deg), cubic action map (torque
# resolution near zero), Basilisk rwNullSpace damping on the action layer (a per-wheel policy leaves a null-space
# torque that saturates the wheels over 8000 s), initial errors log-uniform in [0.01, 60] deg (the paper
# scenario starts 37 deg off; fine pointing is trained as much as slewing).
algo: td3
source: paper Table 1 + SB3 TD3 defaults
scenario: scenarios/paper.yaml
n_envs: 64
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
  learning_rate: 3.0e-4
  buffer_size: 1000000
  batch_size: 128
  policy_delay: 2
  learning_starts: 5000
  train_freq: 1
  gradient_steps: 4
  gamma: 0.99
  tau: 0.005
policy: {actor: [256, 256], critic: [256, 256]}
training: {steps: 500000, checkpoint_every: 100000, eval_every: 250000, action_noise_std: 0.1}
