# Variant of configs/direct/td3hd.yaml: disturbance rejection under the policy (`disturbance_rejection_s: 10.0`,
# docs/envs.md "Disturbance rejection"): the torque the body feels beyond the command, observed from the measured
# rates and wheel speeds and low-passed over 10 s, is cancelled by the wheels in use, so that a memoryless policy
# need not hold an error against a constant torque. Everything else the same. Measured results: docs/policies.md,
# "The fleet". Not the default.
base: ../direct/td3hd.yaml
source: the paper's direct-torque MDP; paper Table 1 + docs/td3hd.md choices
env:
  disturbance_rejection_s: 10.0
