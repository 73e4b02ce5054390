# Stage 1b of the lite tier's tuning, on the validation task: the learning rates below stage 1's, added after
# stage 1's first cells (lr 1e-4 and 2.5e-4) lost most of the learner's play within the first task.
#   lh-bench sweep sweeps/lite_tuning_low_lr.yaml --out runs/lite-tuning-value --allow-code
tasks: [../tasks/validation.yaml]
agents:
  - lite_tuning.py:NaiveLr5e5
  - lite_tuning.py:NaiveLr2p5e5
seeds: [10]
budgets: [lite]
