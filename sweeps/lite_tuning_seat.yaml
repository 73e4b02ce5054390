# Stage 3 of the lite tier's tuning, on the validation task, with the tier's protocol (the learner's seat only:
# budgets.lite.protocol.partner_experience false, docs/budgets.md): the learning rate again, then target sync at
# the best rate.
#   lh-bench sweep sweeps/lite_tuning_seat.yaml --out runs/lite-tuning-seat --allow-code
# (The cells in docs/results/lite-tuning/pool-v2/seat-*.json were run one by one, each as
#  lh-bench run validation --agent sweeps/lite_tuning.py:CLASS --budget lite --seed 10 --out runs/tune-pe0-CLASS;
#  the same runs as this sweep's cells.)
tasks: [../tasks/validation.yaml]
agents:
  - lite_tuning.py:NaiveLr1e4
  - lite_tuning.py:NaiveLr2p5e4
  - lite_tuning.py:NaiveLr5e4
  - lite_tuning.py:NaiveLr1e3
  - lite_tuning.py:NaiveLr5e4Sync150
seeds: [10]
budgets: [lite]
