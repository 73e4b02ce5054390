# The easy task at the lite tier for Naive, ER and MTL (Adam), 5 seeds: the paper's easy-vs-hard comparison
# (docs/results.md). Resumable like every sweep; its cells share --out with Table 1's without clashing.
#   lh-bench sweep sweeps/table1_easy.yaml --out runs/table1 --workers 2
tasks: [../tasks/easy.yaml]
agents:
  - lh_bench.agents.baselines:Naive
  - lh_bench.agents.baselines:ER
  - lh_bench.agents.baselines:MTL
seeds: [10, 11, 12, 13, 14]
budgets: [lite]
