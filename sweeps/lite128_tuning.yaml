# A lite tier on the LSTM-128 value learner (r2d2-iql-value-h128-s1), tuned on the validation task only:
#   lh-bench sweep sweeps/lite128_tuning.yaml --out runs/lite128-tuning --allow-code
#   lh-bench report runs/lite128-tuning/cells/* --format md        (the table in docs/budgets.md)
# Stage B (40 epochs per task): sweeps/lite128_tuning_epochs.yaml.
# The rate is the largest at which the learner passes the 2,000-update no-op task (2.5e-4: two seeds pass, 5e-4
# fails one; docs/pool.md); what is tuned is the replay ratio, the updates per epoch (the tier's 30 first).
tasks: [tasks/lite128_validation.yaml]
agents:
  - lite_tuning.py:NaiveLr2p5e4
set:
  budget.updates_per_epoch: [30, 90, 150]
seeds: [10]
budgets: [lite]
