# Ablation of configs/direct/ppo.yaml: the same PPO task with TD3-HD's action layer and observation (eq. 7
# redistribution with the backup's hand-over, disturbance rejection, the FDIR's wheel availability observed; as
# configs/direct/td3hd.yaml), so that the comparison of learners can be read apart from the layer: what PPO gives
# with it against TD3-HD on the same vehicle is in docs/policies.md, "The fleet". Everything else as
# configs/direct/ppo.yaml.
base: ../direct/ppo.yaml
source: the paper's direct-torque MDP; rl-zoo3 PPO continuous-control defaults, with TD3-HD's action layer
env:
  redistribution: true
  disturbance_rejection_s: 10.0
  observation: {features: [wheel_availability], sigma_resolution: 1.0e-3, omega_resolution_rads: 1.0e-3}
