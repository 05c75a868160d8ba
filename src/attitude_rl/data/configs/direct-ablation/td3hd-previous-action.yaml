# Ablation of configs/direct/td3hd.yaml (towards the stretch goal of the direct task, below pd-fdir's 0.0695 deg after
# the fault): the previous action appended to the observation (`features: [wheel_availability, previous_action]`),
# everything else the same. The hypothesis: with its previous action as input a memoryless policy can act
# incrementally (a_t = a_(t-1) + k e), i.e. integrate, and so hold the attitude against the constant disturbance as
# pid-fdir does. Measured (seed 0, 500,000 steps, 302 s, deterministic path on the paper case): 0.0376 deg before the
# fault (without it: 0.079; the PD 0.0697), 0.458 deg after it (without it: 0.132): finer pointing, worse fault
# handling. Not adopted; docs/policies.md.
# Without disturbance rejection (`disturbance_rejection_s: null`): measured against the direct TD3-HD without
# it, configs/direct-ablation/td3hd-no-disturbance-rejection.yaml.
base: ../direct/td3hd.yaml
source: the paper's direct-torque MDP; paper Table 1 + docs/td3hd.md choices
env:
  observation: {features: [wheel_availability, previous_action], sigma_resolution: 1.0e-3, omega_resolution_rads: 1.0e-3}
  disturbance_rejection_s: null
# flies without the pointing trim of configs/direct/td3hd.yaml (policy/trim.py): the variant docs/ reports
flight: {pointing_trim: null}
