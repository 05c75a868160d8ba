# The paper's own MDP: the action is the wheel torques (`action_mode: direct`, no residual base);
# the learner is the batched one (configs/td3hd.yaml). Changes from configs/td3hd.yaml, each a choice the paper leaves
# open, documented in docs/policies.md ("Direct torque"): 200-step episodes (a 37 deg slew takes ~70 s under the PD,
# and a 100-step episode started far away ends before the policy sees what settling is worth), learning_starts 13,440
# (HER needs finished 200-step episodes of all 64 envs). Everything else as configs/td3hd.yaml, including the cubic
# action map (torque resolution near zero against exploration noise of 0.1), the fine_pointing reward (a gradient at
# every error, where the paper's r1 has none below 0.25 deg), the log- uniform initial errors in [0.01, 60] deg (small
# and large errors in every batch: the curriculum is the distribution), rwNullSpace damping and disturbance rejection
# under the policy (`disturbance_rejection_s`: the torque the body feels beyond the command, observed and low-passed
# over 10 control periods, cancelled by the wheels in use, so that a memoryless policy need not hold an error
# against a friction fault's drag or a constant torque; part of TD3-HD's action layer like the redistribution, the
# baselines fly without either; configs/direct-ablation/td3hd-no-disturbance-rejection.yaml is the recipe without it).
# the observation's resolutions 1e-3 (sigma, ~0.46 deg) and 1e-3 rad/s (omega) instead of
# 0.01 deg and 1e-4 deg/s, and fine_pointing's rate charge on the error's log scale (rate_term: log). With the
# finer scales a network's ordinary slope near the target is a feedback gain 100x the PD's and 10x what a 1 s
# control period can keep stable: every plain learner limit-cycled at ~1 deg (docs/envs.md, "Observation scale
# of the direct task"; docs/policies.md). 500,000 env steps for every algorithm.
algo: td3hd
source: the paper's direct-torque MDP; paper Table 1 + docs/td3hd.md choices
scenario: scenarios/paper.yaml
n_envs: 64
env:
  in_reference_units: true  # the numbers below are the paper vehicle's, scaled to the scenario's vehicle (docs/envs.md)
  redistribution: true
  reward: {kind: fine_pointing, rate_term: log}
  action_map: cubic
  action_mode: direct
  null_space_gain_nms: 2.0e-5
  disturbance_rejection_s: 10.0  # 10 control periods: the observed torque residual cancelled (docs/envs.md)
  observation: {features: [wheel_availability], sigma_resolution: 1.0e-3, omega_resolution_rads: 1.0e-3}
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
policy: {actor: [256], critic: [256, 256]}
her: {enabled: true, n_sampled_goal: 4, goal_selection_strategy: future}
dwc: {enabled: true, eps: 0.2, alpha_is: 1.0, penalty_target: 0.1, reference: snapshot, reference_refresh: 100}
training: {steps: 500000, checkpoint_every: 100000, eval_every: 100000, action_noise_std: 0.1}
# integral action around the trained policy in flight software, time constant 40 settling times of the vehicle's
# attitude loop (docs/policies.md, "Pointing trim"); the training episodes do not see it
flight: {pointing_trim: {settling_times: 40.0}}
