# configs/direct/td3.yaml (plain TD3 on the paper's direct-torque MDP) with the guided start of
# configs/direct-guided/td3hd.yaml, so that the guided TD3-HD has a guided baseline (docs/td3hd.md "Guided start").
# Its task is the direct task at the default, finer observation scale with fine_pointing's linear rate term and
# 200,000 steps, the task its shipped policies were trained on (configs/direct/ observes at 1e-3 MRP and 1e-3 rad/s
# with a log rate term: docs/envs.md, "Observation scale of the direct task").
base: ../direct/td3.yaml
source: the paper's direct-torque MDP (configs/direct/td3.yaml) with a guided start (docs/td3hd.md, "Guided start")
env:
  in_reference_units: false  # the paper vehicle's own numbers (training.guide's rate is not scaled)
  reward: {kind: fine_pointing}
  observation: {}
training:
  steps: 200000
  guide: {controller: pd-rate-limited, max_rate_deg_s: 0.8, noise_std: 0.1, bc_steps: 2000, critic_warmup_steps: 5000}
