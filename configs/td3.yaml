# Plain TD3 baseline (paper section 5: SB3 TD3 with an MLP policy, no redistribution). Source: the paper's
# Table 1 values where they apply to TD3 (lr 3e-4, buffer 1e6, batch 128, policy delay 2, 256 hidden units),
# SB3 / rl-zoo TD3 defaults otherwise (gamma 0.99, tau 0.005, train_freq 1, gradient_steps 1).
algo: td3
source: paper Table 1 + SB3 TD3 defaults
scenario: scenarios/paper.yaml
env:
  redistribution: false
  episode: {fault_probability: 0.5, fault_kinds: [unresponsive]}
hyperparameters:
  learning_rate: 3.0e-4
  buffer_size: 1000000
  batch_size: 128
  policy_delay: 2
  learning_starts: 1000
  train_freq: 1
  gradient_steps: 1
  gamma: 0.99
  tau: 0.005
policy: {actor: [256, 256], critic: [256, 256]}
training: {steps: 200000, checkpoint_every: 10000, eval_every: 10000, eval_duration_s: 8000, action_noise_std: 0.1}
