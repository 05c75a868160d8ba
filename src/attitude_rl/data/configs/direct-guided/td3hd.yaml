# configs/direct/td3hd.yaml (the paper's direct-torque MDP, plain) with one change: a guided start (training.guide,
# docs/td3hd.md "Guided start"): the 13,440 warm-up steps flown by the rate-limited PD plus noise instead of uniform
# random actions, the actor cloned from it, then held for 5000 gradient steps while the critic learns. An option
# beside the plain result, never in its place.
# Its task is the direct task at the default, finer observation scale with fine_pointing's linear rate term and
# 200,000 steps, the task its shipped policies were trained on (configs/direct/ observes at 1e-3 MRP and 1e-3 rad/s
# with a log rate term: docs/envs.md, "Observation scale of the direct task").
base: ../direct/td3hd.yaml
source: the paper's direct-torque MDP (configs/direct/td3hd.yaml) with a guided start (docs/td3hd.md, "Guided start")
env:
  in_reference_units: false  # the paper vehicle's own numbers (training.guide's rate is not scaled)
  disturbance_rejection_s: null  # the task its shipped policies were trained on: the policy alone against the torques
  reward: {kind: fine_pointing}
  observation: {features: [wheel_availability]}
training:
  steps: 200000
  guide: {controller: pd-rate-limited, max_rate_deg_s: 0.8, noise_std: 0.1, bc_steps: 2000, critic_warmup_steps: 5000}
# flies without the pointing trim of configs/direct/td3hd.yaml (policy/trim.py): the variant docs/ reports
flight: {pointing_trim: null}
