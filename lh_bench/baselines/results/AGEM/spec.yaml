id: baseline-smoke
version: 1
description: smoke baseline suite task (rule-based partners piers then iggi, held-out
  outer)
players: 2
scoring:
  bomb_score: zero
  max_moves: 0
encoding: hle
learner: van-den-bergh
partners:
- piers
- iggi
held_out:
- outer
held_out_seen: []
evaluation:
  eval_every: 1
  games: 16
  zero_shot:
    enabled: true
  few_shot:
    enabled: true
    updates: 2
protocol:
  partner_experience: true
  partner_exploration: true
seeds:
  train:
  - 1
  - 2
  - 3
  - 4
  - 5
  eval: 2021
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
  small:
    epochs_per_task: 15
    updates_per_epoch: 50
    batch_size: 32
    replay_buffer_size: 8192
    burn_in: 1000
    episodic_memory_size: 2048
    num_envs: 128
    runs: 1
    eval_every: 5
    eval_games: 200
    few_shot_updates: 10
    few_shot_buffer_size: 2000
    few_shot_burn_in: 100
  lite:
    epochs_per_task: 20
    updates_per_epoch: 30
    batch_size: 32
    replay_buffer_size: 8192
    burn_in: 1000
    episodic_memory_size: 2048
    num_envs: 128
    runs: 5
    eval_every: 20
    eval_games: 1000
    few_shot_updates: 50
    few_shot_buffer_size: 1000
    few_shot_burn_in: 500
  paper:
    epochs_per_task: 500
    updates_per_epoch: 200
    batch_size: 32
    replay_buffer_size: 32768
    burn_in: 10000
    episodic_memory_size: 32768
    num_envs: 800
    runs: 5
    eval_every: 1
    eval_games: 16
    few_shot_updates: 2
    few_shot_buffer_size: 10000
    few_shot_burn_in: 1000
