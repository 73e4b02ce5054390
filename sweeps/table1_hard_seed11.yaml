# Seed 11 of sweeps/table1_hard.yaml (the same cells): one run of every method on the hard task at lite.
#   lh-bench sweep sweeps/table1_hard_seed11.yaml --out runs/table1 --workers 2
# Table 1's cells run on the code of commit e412175 from a git worktree of that commit, as
# sweeps/table1_hard_seed10.yaml says; this file is newer than that commit, so copy it into the worktree first:
#   cp sweeps/table1_hard_seed11.yaml ../table1-code/sweeps/
#   out="$PWD/runs/table1"; (cd ../table1-code && ../table1-venv/bin/lh-bench sweep sweeps/table1_hard_seed11.yaml --out "$out" --workers 1) &
#   (a second such process beside it takes the next free cell)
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
seeds: [11]
budgets: [lite]
