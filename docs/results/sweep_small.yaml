# The runs behind docs/results.md: every shipped R2D2 baseline on the shipped 2-partner hard task
# (tasks/smoke.yaml: its learner, partners and held-out agents), budget `small`, training seeds 1 and 2.
#   lh-bench sweep docs/results/sweep_small.yaml --out runs/results-small --workers 2
#   lh-bench report runs/results-small/cells --digits 3 --figures docs/results --out docs/results/tables.md
tasks: [../../tasks/smoke.yaml]
agents:
  - lh_bench.agents.baselines:Naive
  - lh_bench.agents.baselines:ER
  - lh_bench.agents.baselines:AGEM
  - lh_bench.agents.baselines:EWC
  - lh_bench.agents.baselines:MTL
seeds: [1, 2]
budgets: [small]
