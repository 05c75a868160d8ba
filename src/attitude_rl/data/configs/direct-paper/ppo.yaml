# configs/direct/ppo.yaml with the paper's own reward (eq. 8-11, units as docs/envs.md, plus the alive bonus r_alive
# that prices the end of an episode) instead of fine_pointing; everything else the same (the observation scale of the
# direct task, 500,000 env steps). Under this reward control is worth 0.7 % of the return and no learner points:
# docs/policies.md, "Under the paper's reward".
base: ../direct/ppo.yaml
source: the paper's direct-torque MDP with the paper's reward (eq. 8-11 + the alive bonus); configs/direct/ppo.yaml otherwise
env:
  reward: {kind: paper}
