# The validation task (tasks/validation.yaml: partners in no benchmark task) with the LSTM-128 value learner
# r2d2-iql-value-h128-s1 (docs/pool.md, "A narrower learner") in place of the default learner: the tuning task of
# a lite tier built on that learner (sweeps/lite128_tuning.yaml, docs/budgets.md). Never a benchmark task.
id: validation-h128
version: 1
description: the validation task's partners and held-out agents (tasks/validation.yaml), learner r2d2-iql-value-h128-s1
players: 2
scoring:
  bomb_score: zero
  max_moves: 0
encoding: sad
learner: r2d2-iql-value-h128-s1
partners:
- iggi
- gr-oonnn-nnooo-co-s5
- gr-nnooo-oonnn-cn-s1
held_out:
- gr-nnnnn-ooooo-cn-s6-t2-r
- gr-nnnno-oooon-co-s6-t2-r
- gr-nnnoo-ooonn-cn-s6-t2-r
- gr-noooo-onnnn-cn-s6-t2-r
held_out_seen:
- r2d2-iql-t1-s1
evaluation:
  eval_every: 25
  games: 5000
  zero_shot:
    enabled: true
  few_shot:
    enabled: true
    updates: 50
protocol:
  partner_experience: true
  partner_exploration: true
seeds:
  train:
  - 10
  - 11
  - 12
  - 13
  - 14
  eval: 9917
budgets:
  smoke:
    epochs_per_task: 2
    updates_per_epoch: 5
    batch_size: 8
    replay_buffer_size: 512
    burn_in: 64
    episodic_memory_size: 256
    num_envs: 16
    runs: 1
    eval_every: 1
    eval_games: 32
    few_shot_updates: 2
    few_shot_buffer_size: 128
    few_shot_burn_in: 16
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
    protocol:
      partner_experience: false
  paper:
    epochs_per_task: 500
    updates_per_epoch: 200
    batch_size: 32
    replay_buffer_size: 32768
    burn_in: 10000
    episodic_memory_size: 32768
    num_envs: 800
    runs: 5
    eval_every: 25
    eval_games: 5000
    few_shot_updates: 50
    few_shot_buffer_size: 10000
    few_shot_burn_in: 1000
