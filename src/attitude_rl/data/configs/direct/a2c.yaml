# The paper's own MDP: the action is the wheel torques (`action_mode: direct`, no residual base);
# the learner is the batched one (configs/a2c.yaml). Changes from configs/a2c.yaml, each a choice the paper leaves
# open, documented in docs/policies.md ("Direct torque"): 200-step episodes (a 37 deg slew takes ~70 s under the PD,
# and a 100-step episode started far away ends before the policy sees what settling is worth). Everything else as
# configs/a2c.yaml, including the cubic action map (torque resolution near zero against exploration noise of 0.1), the
# fine_pointing reward (a gradient at every error, where the paper's r1 has none below 0.25 deg), the log-uniform
# initial errors in [0.01, 60] deg (small and large errors in every batch: the curriculum is the distribution) and
# rwNullSpace damping.
# the observation's resolutions 1e-3 (sigma, ~0.46 deg) and 1e-3 rad/s (omega) instead of
# 0.01 deg and 1e-4 deg/s, and fine_pointing's rate charge on the error's log scale (rate_term: log). With the
# finer scales a network's ordinary slope near the target is a feedback gain 100x the PD's and 10x what a 1 s
# control period can keep stable: every plain learner limit-cycled at ~1 deg (docs/envs.md, "Observation scale
# of the direct task"; docs/policies.md). 500,000 env steps for every algorithm.
algo: a2c
source: the paper's direct-torque MDP; SB3 / rl-zoo3 A2C defaults
scenario: scenarios/paper.yaml
n_envs: 16
env:
  in_reference_units: true  # the numbers below are the paper vehicle's, scaled to the scenario's vehicle (docs/envs.md)
  redistribution: false
  reward: {kind: fine_pointing, rate_term: log}
  action_map: cubic
  action_mode: direct
  observation: {sigma_resolution: 1.0e-3, omega_resolution_rads: 1.0e-3}
  null_space_gain_nms: 2.0e-5
  episode: {steps: 200, fault_probability: 0.5, fault_kinds: [unresponsive], max_initial_angle_deg: 60.0,
            initial_angle_distribution: log_uniform}
hyperparameters:
  learning_rate: 7.0e-4
  n_steps: 5
  gamma: 0.99
  gae_lambda: 1.0
  ent_coef: 0.0
policy: {net_arch: [256, 256]}
training: {steps: 500000, checkpoint_every: 100000, eval_every: 250000}
