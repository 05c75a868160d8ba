# Ablation of configs/direct/td3hd.yaml: the same recipe without disturbance rejection under the policy
# (`disturbance_rejection_s: null`), so the policy itself must hold the body against a friction fault's drag or a
# constant torque. Everything else the same. What each gives on the paper vehicle and the fleet: docs/policies.md,
# "The fleet" and "Disturbance rejection".
base: ../direct/td3hd.yaml
source: the paper's direct-torque MDP; paper Table 1 + docs/td3hd.md choices, without disturbance rejection
env:
  disturbance_rejection_s: null
# flies without the pointing trim of configs/direct/td3hd.yaml (policy/trim.py): the variant docs/ reports
flight: {pointing_trim: null}
