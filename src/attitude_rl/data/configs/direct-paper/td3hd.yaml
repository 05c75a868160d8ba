# configs/direct/td3hd.yaml with the paper's own reward (eq. 8-11, units as docs/envs.md, plus the alive bonus r_alive
# that prices the end of an episode) instead of fine_pointing; everything else the same (the observation scale of the
# direct task, 500,000 env steps). Under this reward control is worth 0.7 % of the return and no learner points:
# docs/policies.md, "Under the paper's reward".
# Without disturbance rejection (`disturbance_rejection_s: null`): measured against the direct TD3-HD without
# it, configs/direct-ablation/td3hd-no-disturbance-rejection.yaml.
base: ../direct/td3hd.yaml
source: the paper's direct-torque MDP with the paper's reward (eq. 8-11 + the alive bonus); configs/direct/td3hd.yaml otherwise
env:
  reward: {kind: paper}
  disturbance_rejection_s: null
# flies without the pointing trim of configs/direct/td3hd.yaml (policy/trim.py): the variant docs/ reports
flight: {pointing_trim: null}
