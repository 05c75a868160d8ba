# A2C baseline on the vectorised env. Source: SB3 / rl-zoo3 A2C defaults (n_steps 5 per env, lr 7e-4,
# gamma 0.99, RMSprop), 16 envs.
algo: a2c
source: SB3 / rl-zoo3 A2C defaults
scenario: scenarios/paper.yaml
n_envs: 16
env:
  redistribution: false
  episode: {fault_probability: 0.5, fault_kinds: [unresponsive]}
hyperparameters:
  learning_rate: 7.0e-4
  n_steps: 5
  gamma: 0.99
  gae_lambda: 1.0
  ent_coef: 0.0
policy: {net_arch: [256, 256]}
training: {steps: 1000000, checkpoint_every: 20000, eval_every: 20000, eval_duration_s: 8000}
