# The lite tier's one tuning sweep, on the validation task (never on a benchmark task):
#   lh-bench sweep sweeps/lite_tuning.yaml --out runs/lite-tuning --allow-code
#   lh-bench report runs/lite-tuning/cells/*   (the table in docs/budgets.md)
# Stage 1 (learning rate) is the first three agents; stage 2 (target sync, at the chosen rate) the last two.
# Stage 1b (lower rates, added after stage 1's first cells): sweeps/lite_tuning_low_lr.yaml.
tasks: [../tasks/validation.yaml]
agents:
  - lite_tuning.py:NaiveLr1e4
  - lite_tuning.py:NaiveLr2p5e4
  - lite_tuning.py:NaiveLr5e4
  - lite_tuning.py:NaiveSync20
  - lite_tuning.py:NaiveSync150
seeds: [10]
budgets: [lite]
