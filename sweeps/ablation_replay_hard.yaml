# The paper's replay-strategy ablation on the hard task at the lite tier: ER with its TD-prioritised episodic
# memory (the default, the paper's "surprise") against uniform (FIFO, alpha 0) and reward-prioritised memories,
# 5 seeds. ER's own cells are Table 1's (same task, agent, seed and budget: the same keys).
#   lh-bench sweep sweeps/ablation_replay_hard.yaml --out runs/table1 --workers 2
# lh-bench report --findings reads the "prioritised ER beats FIFO and Reward" row from these runs.
tasks: [../tasks/hard.yaml]
agents:
  - lh_bench.agents.baselines:ER
  - lh_bench.agents.baselines:ERFIFO
  - lh_bench.agents.baselines:ERReward
seeds: [10, 11, 12, 13, 14]
budgets: [lite]
