# TD3-HD on 64 parallel episodes of the batched simulator (the training-at-scale path; configs/td3hd-paper.yaml is the
# paper-faithful single-env setting). Changes from td3hd-paper.yaml: n_envs 64, the paper's batch of 128 with 4
# gradient steps per batched env step (update-to-data ratio 1/16; a first setting, UTD 1/64 at batch 512, gave 0.14
# and 1.2 deg post-fault RMS on the paper case after 500,000 steps for TD3-HD seeds 1 and 0: training here is update-
# bound, so more, cheaper updates), learning_starts 7040 (HER needs finished 100-step episodes of every env), the DWC
# snapshot refreshed every 100 gradient steps (a per-call refresh would make DWC a no-op with one gradient step per
# call). Everything else as td3hd-paper.yaml:
# TD3-HD. Source: the paper's Table 1 (learning rate 3e-4, buffer 1e6, batch 128, target update interval 2,
# DWC threshold 0.2, 256 hidden units, alpha_IS 1, trajectory size 100, 4 actor sub-networks). Choices the
# paper leaves open (docs/td3hd.md): one hidden layer of 256 per wheel sub-network, critics 256-256, rounds of
# 100 environment steps followed by 100 gradient steps (Algorithm 1), gamma 0.99, tau 0.005, exploration noise 0.1.
# Task settings shared by the four shipped policies (docs/envs.md, "Training settings of the shipped
# policies"): residual actions over the fault-unaware PD (+- 0.25 of the torque limit), fine_pointing reward (the paper's reward has no gradient below 0.25 deg), cubic action map (torque
# resolution near zero), Basilisk rwNullSpace damping on the action layer (a per-wheel policy leaves a null-space
# torque that saturates the wheels over 8000 s), initial errors log-uniform in [0.01, 60] deg (the paper
# scenario starts 37 deg off; fine pointing is trained as much as slewing).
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
  gradient_steps: 4
  gamma: 0.99
  tau: 0.005
policy: {actor: [256], critic: [256, 256]}
her: {enabled: true, n_sampled_goal: 4, goal_selection_strategy: future}
dwc: {enabled: true, eps: 0.2, alpha_is: 1.0, penalty_target: 0.1, reference: snapshot, reference_refresh: 100}
training: {steps: 500000, checkpoint_every: 100000, eval_every: 250000, action_noise_std: 0.1}
