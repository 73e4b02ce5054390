# The task of the smoke baseline suite (reports/baselines/suite.yaml): two rule-based partners, one held-out
# agent, a tiny budget. Small enough that `lh-bench baseline check` runs in about a minute on 2 cores.
id: baseline-smoke
version: 1
description: smoke baseline suite task (rule-based partners piers then iggi, held-out outer)
encoding: hle
learner: van-den-bergh
partners: [piers, iggi]
held_out: [outer]
evaluation:
  eval_every: 1
  games: 16
  few_shot: {enabled: true, updates: 2}
seeds: {train: [1, 2, 3, 4, 5], eval: 2021}
budgets:
  smoke:
    epochs_per_task: 2
    updates_per_epoch: 5
    batch_size: 16
    replay_buffer_size: 64
    burn_in: 8
    episodic_memory_size: 8
    num_envs: 8
    runs: 2
    eval_every: 1
    eval_games: 16
    few_shot_updates: 2
    few_shot_buffer_size: 16
    few_shot_burn_in: 8
