# Ablation of configs/direct/td3hd.yaml: eq. 7 read literally for a switched-in backup (`backup_handover:
# own_action`): the backup is driven by the policy's own action for it, which had no effect before the switch,
# instead of carrying the flagged wheel's torque. The same task as the recipe on a vehicle without backups; what
# it gives on the 3U (three orthogonal wheels and a skewed backup): docs/policies.md, "The fleet".
base: ../direct/td3hd.yaml
source: the paper's direct-torque MDP; paper Table 1 + docs/td3hd.md choices, eq. 7's backup driven by its own action
env:
  backup_handover: own_action
# flies without the pointing trim of configs/direct/td3hd.yaml (policy/trim.py): the variant docs/ reports
flight: {pointing_trim: null}
