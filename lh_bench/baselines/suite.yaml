# The smoke baseline suite. `lh-bench baseline update` runs every agent on every seed (budget below, task file
# beside this one) and stores results/<CLASS>/{results,manifest}.json + spec.yaml and fingerprint.json;
# `lh-bench baseline check` re-runs it and compares (docs/reports.md). Change this file, then run update.
task: smoke_task.yaml
budget: smoke
seeds: [1, 2]
agents:
  - lh_bench.agents.linear_q:LinearQLearner
  - lh_bench.agents.baselines:Naive
  - lh_bench.agents.baselines:ER
  - lh_bench.agents.baselines:AGEM
  - lh_bench.agents.baselines:EWC
  - lh_bench.agents.baselines:MTL
compare:
  abs_tol: 0.02     # /25 units: half a point
  k: 2.0            # standard errors over seeds
  exact_tol: 1.0e-9 # per-seed scores, on the machine the baseline was made on
