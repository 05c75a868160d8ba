# One direct TD3-HD policy for every vehicle of the fleet (docs/policies.md, "One policy for the fleet"): the
# recipe of configs/direct/td3hd.yaml, trained on the seven vehicles of the project (the paper's and the six of
# scenarios/fleet/) and on three vehicles drawn around each (inertia per axis, wheel torque and spin inertia within
# a factor 1.5, the wheel axes turned by up to 10 deg), every task in its own vehicle's units. Its actor is one
# network applied to every wheel, reading what that wheel does on its vehicle (`wheel_geometry`): a wheel is a
# wheel. A switched-in backup is driven by its own action (it is a wheel like the others). The pointing trim of
# configs/direct/td3hd.yaml is kept, resolved on the vehicle flown (40 settling times of its own attitude loop).
base: ../direct/td3hd.yaml
source: the direct-torque recipe (configs/direct/td3hd.yaml) over a distribution of vehicles
n_envs: 56
env:
  backup_handover: own_action
  observation: {features: [wheel_geometry], sigma_resolution: 1.0e-3, omega_resolution_rads: 1.0e-3}
fleet:
  vehicles: [scenarios/paper.yaml, scenarios/fleet/cubesat-1u-three-wheels.yaml,
             scenarios/fleet/cubesat-3u-orthogonal-backup.yaml, scenarios/fleet/cubesat-6u-pyramid30.yaml,
             scenarios/fleet/hr16-750kg-near-limit.yaml, scenarios/fleet/microsat-50kg-five-wheels-mtb.yaml,
             scenarios/fleet/smallsat-150kg-six-wheels.yaml]
  drawn_per_vehicle: 3
  spread: 1.5
  rotation_deg: 10.0
  wheel_slots: 6
training: {steps: 1000000}
