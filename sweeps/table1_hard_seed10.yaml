# The first seed of sweeps/table1_hard.yaml (the same cells): one run of every method on the hard task at lite.
#   lh-bench sweep sweeps/table1_hard_seed10.yaml --out runs/table1 --workers 2
tasks: [../tasks/hard.yaml]
agents:
  - lh_bench.agents.baselines:Naive
  - lh_bench.agents.baselines:ER
  - lh_bench.agents.baselines:EWC
  - lh_bench.agents.baselines:AGEM
  - lh_bench.agents.baselines:EWCOnline
  - lh_bench.agents.baselines:NaiveSGD
  - lh_bench.agents.baselines:ERSGD
  - lh_bench.agents.baselines:EWCSGD
  - lh_bench.agents.baselines:AGEMSGD
  - lh_bench.agents.baselines:EWCOnlineSGD
  - lh_bench.agents.baselines:MTL
  - lh_bench.agents.baselines:MTLSGD
# MTL last: its 4x batch makes its runs the longest
seeds: [10]
budgets: [lite]
