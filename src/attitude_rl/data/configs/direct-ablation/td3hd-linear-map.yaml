# Ablation of configs/direct/td3hd.yaml (towards the stretch goal of the direct task, below pd-fdir's 0.0695 deg after
# the fault): the linear action map instead of the cubic one, everything else the same. The hypothesis: the cubic
# map's local gain 3 a^2 tau_max vanishes near zero torque, and the plain TD3-HD's attitude gain near the target was
# 0.005 N m per MRP (half the PD's 0.01; central differences as in docs/envs.md), which sets its steady error under the
# constant disturbance. Measured (seed 0, 500,000 steps, 300 s, deterministic path on the paper case): 0.0365 deg before the
# fault (the cubic map: 0.079; the PD 0.0697), 0.401 deg after it (the cubic map: 0.132): finer pointing, worse
# fault handling. Not adopted; docs/policies.md.
# Without disturbance rejection (`disturbance_rejection_s: null`): measured against the direct TD3-HD without
# it, configs/direct-ablation/td3hd-no-disturbance-rejection.yaml.
base: ../direct/td3hd.yaml
source: the paper's direct-torque MDP; paper Table 1 + docs/td3hd.md choices
env:
  action_map: linear
  disturbance_rejection_s: null
# flies without the pointing trim of configs/direct/td3hd.yaml (policy/trim.py): the variant docs/ reports
flight: {pointing_trim: null}
