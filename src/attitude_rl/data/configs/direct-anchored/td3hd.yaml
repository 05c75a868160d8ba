# configs/direct-guided/td3hd.yaml (the paper's direct-torque MDP, guided start) with one change: training.guide.anchor,
# the DWC reference held at the behaviour-cloned actor for the whole run (a per-wheel trust region around the clone)
# instead of a snapshot refreshed every 100 gradient steps (docs/td3hd.md, "Guided start").
# Its task is the direct task at the default, finer observation scale with fine_pointing's linear rate term and
# 200,000 steps, the task its shipped policies were trained on (configs/direct/ observes at 1e-3 MRP and 1e-3 rad/s
# with a log rate term: docs/envs.md, "Observation scale of the direct task").
base: ../direct-guided/td3hd.yaml
source: configs/direct-guided/td3hd.yaml with the DWC reference anchored at the clone (docs/td3hd.md, "Guided start")
training:
  guide: {controller: pd-rate-limited, max_rate_deg_s: 0.8, noise_std: 0.1, bc_steps: 2000, critic_warmup_steps: 5000,
          anchor: true}
