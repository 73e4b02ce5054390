# Seed 13 of sweeps/table1_easy.yaml (the same cells): Naive, ER and MTL on the easy task at lite.
# Its cells run on the code of commit e412175 from a git worktree of that commit, as Table 1's do
# (sweeps/table1_hard_seed10.yaml); this file is newer than that commit, so copy it into the worktree first:
#   cp sweeps/table1_easy_seed13.yaml ../table1-code/sweeps/
#   out="$PWD/runs/table1"; (cd ../table1-code && ../table1-venv/bin/lh-bench sweep sweeps/table1_easy_seed13.yaml --out "$out" --workers 1) &
tasks: [../tasks/easy.yaml]
agents:
  - lh_bench.agents.baselines:Naive
  - lh_bench.agents.baselines:ER
  - lh_bench.agents.baselines:MTL
seeds: [13]
budgets: [lite]
