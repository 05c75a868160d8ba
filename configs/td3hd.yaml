# TD3-HD. Source: the paper's Table 1 (learning rate 3e-4, buffer 1e6, batch 128, target update interval 2,
# DWC threshold 0.2, 256 hidden units, alpha_IS 1, trajectory size 100, 4 actor sub-networks). Choices the
# paper leaves open (docs/td3hd.md): one hidden layer of 256 per wheel sub-network, critics 256-256, rounds of
# 100 environment steps followed by 100 gradient steps (Algorithm 1), gamma 0.99, tau 0.005, exploration noise 0.1.
algo: td3hd
source: paper Table 1 + docs/td3hd.md choices
scenario: scenarios/paper.yaml
env:
  redistribution: true
  observation: {features: [wheel_availability]}
  episode: {fault_probability: 0.5, fault_kinds: [unresponsive]}
hyperparameters:
  learning_rate: 3.0e-4
  buffer_size: 1000000
  batch_size: 128
  policy_delay: 2
  learning_starts: 1000
  train_freq: [100, step]
  gradient_steps: 100
  gamma: 0.99
  tau: 0.005
policy: {actor: [256], critic: [256, 256]}
her: {enabled: true, n_sampled_goal: 4, goal_selection_strategy: future}
dwc: {enabled: true, eps: 0.2, alpha_is: 1.0, penalty_target: 0.1, reference: snapshot}
training: {steps: 200000, checkpoint_every: 10000, eval_every: 10000, eval_duration_s: 8000, action_noise_std: 0.1}
