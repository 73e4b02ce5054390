# Table 1 of docs/results.md: every continual method of the paper, Adam and SGD, on the hard task at the lite
# tier, 5 seeds (about 60 runs; resumable: a finished cell is skipped, an unfinished one resumed).
#   lh-bench sweep sweeps/table1_hard.yaml --out runs/table1 --workers 2
# sweeps/table1_hard_seed10.yaml is its first seed alone (the same cells, so the same --out shares them).
# Table 1's cells run on the code of commit e412175 (a cell's key hashes the code that makes its numbers), from a
# git worktree of that commit, so that later commits to suite/, agents/, harness/ and lh_bench/ neither restart
# nor mix them (from the repository root; runs/ is shared):
#   git worktree add --detach ../table1-code e412175 && python3 -m venv ../table1-venv
#   ../table1-venv/bin/pip install torch==2.13.0 && ../table1-venv/bin/pip install -e ../table1-code
#   out="$PWD/runs/table1"; (cd ../table1-code && ../table1-venv/bin/lh-bench sweep sweeps/table1_hard.yaml --out "$out" --workers 1) &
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
seeds: [10, 11, 12, 13, 14]
budgets: [lite]
