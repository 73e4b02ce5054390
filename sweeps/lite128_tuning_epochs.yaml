# Stage B of the LSTM-128 lite tier's tuning (stage A: sweeps/lite128_tuning.yaml), on the validation task only:
# twice the games per task (40 epochs of 128 games), at 30 and 45 updates per epoch.
#   lh-bench sweep sweeps/lite128_tuning_epochs.yaml --out runs/lite128-tuning --allow-code
tasks: [tasks/lite128_validation.yaml]
agents:
  - lite_tuning.py:NaiveLr2p5e4
set:
  budget.epochs_per_task: 40
  budget.updates_per_epoch: [30, 45]
seeds: [10]
budgets: [lite]
