# PPO baseline on the vectorised env. Source: rl-zoo3 PPO defaults for continuous control (Pendulum/
# BipedalWalker family): n_steps 2048 over envs, batch 64, 10 epochs, gamma 0.99, gae 0.95, clip 0.2, lr 3e-4.
algo: ppo
source: rl-zoo3 PPO continuous-control defaults
scenario: scenarios/paper.yaml
n_envs: 16
env:
  redistribution: false
  episode: {fault_probability: 0.5, fault_kinds: [unresponsive]}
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
training: {steps: 1000000, checkpoint_every: 20000, eval_every: 20000, eval_duration_s: 8000}
