# Ablation of configs/direct/ppo.yaml: the same PPO task with TD3-HD's disturbance rejection under the policy
# (`disturbance_rejection_s: 10`, as configs/direct/td3hd.yaml), so that the comparison of learners can be read
# apart from the action layer: what PPO gives with it against TD3-HD on the same vehicle is in docs/policies.md,
# "Disturbance rejection". Everything else as configs/direct/ppo.yaml (no redistribution).
base: ../direct/ppo.yaml
source: the paper's direct-torque MDP; rl-zoo3 PPO continuous-control defaults, with disturbance rejection
env:
  disturbance_rejection_s: 10.0
