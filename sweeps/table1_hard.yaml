# Table 1 of docs/results.md: every continual method of the paper, Adam and SGD, on the hard task at the lite
# tier, 5 seeds (about 60 runs; resumable: a finished cell is skipped, an unfinished one resumed).
#   lh-bench sweep sweeps/table1_hard.yaml --out runs/table1 --workers 2
# sweeps/table1_hard_seed10.yaml is its first seed alone (the same cells, so the same --out shares them).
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
seeds: [10, 11, 12, 13, 14]
budgets: [lite]
