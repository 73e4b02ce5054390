# Learned (R2D2) pool agents written by `lh-bench pool train`; each entry's `command` reproduces it.
agents:
- id: r2d2-iql-aux-t1-s1
  kind: learned
  family: iql_aux
  method: IQL+AUX
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: R2D2 IQL+AUX Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init r2d2:r2d2-iql-t1-s1, budget cpu_pool
  weights: pool_weights/r2d2-iql-aux-t1-s1.pt
  sha256: ffe773c9ce45ce5ec1623207ede8474284f574945e2a0dff8112f2db32a2908b
  self_play_greedy: 16.813
  self_play_sem: 0.2355
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-t1-s1
  budget: cpu_pool
  config:
    method: iql
    sad: false
    other_play: false
    aux_weight: 0.25
    type: 1
    rnn: lstm
    num_ff: 1
    num_rnn: 1
    hidden: 256
    gamma: 0.999
    multi_step: 3
    seq_len: 80
    truncation_penalty: true
    replay_capacity: 4096
    burn_in: 512
    priority_exponent: 0.9
    priority_weight: 0.6
    eta: 0.9
    batch_size: 32
    vdn_halves: true
    lr: 6.25e-05
    adam_eps: 1.5e-05
    grad_clip: 5.0
    target_sync: 100
    num_games: 128
    act_base_eps: 0.1
    act_eps_alpha: 7.0
    num_eps: 80
    act_steps_per_round: 8
    updates_per_round: 1
    total_updates: 400
    eval_every: 200
    eval_games: 1000
    bc_updates: 6000
    bc_games: 4096
    bc_num_games: 256
    bc_act_steps: 8
    bc_loss: ce
    bc_margin: 0.8
    bc_margin_weight: 1.0
    bc_td_weight: 0.25
    bc_lr: 0.002
    bc_lr_final: 0.0002
    bc_batch_size: 64
    torch_threads: 1
  git_commit: cf80189fcc7e49d4c72f2ef514c0a08f8990c8b3
  env_steps: 428032
  teacher_steps: 0
  updates: 400
  bc_updates: 0
  wall_time_s: 134.9
  torch_threads: 1
  command: lh-bench pool train --method iql+aux --type 1 --seed 1 --budget cpu_pool --init r2d2:r2d2-iql-t1-s1 --out suite/pool_weights
- id: r2d2-iql-op-t1-s1
  kind: learned
  family: iql_op
  method: IQL+OP
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: R2D2 IQL+OP Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init r2d2:r2d2-iql-t1-s1, budget cpu_pool
  weights: pool_weights/r2d2-iql-op-t1-s1.pt
  sha256: e1bb2399b41e534411c8932cb330b9cff27417b5ef38aeb3098800809b3c39c5
  self_play_greedy: 16.634
  self_play_sem: 0.2434
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-t1-s1
  budget: cpu_pool
  config:
    method: iql
    sad: false
    other_play: true
    aux_weight: 0.0
    type: 1
    rnn: lstm
    num_ff: 1
    num_rnn: 1
    hidden: 256
    gamma: 0.999
    multi_step: 3
    seq_len: 80
    truncation_penalty: true
    replay_capacity: 4096
    burn_in: 512
    priority_exponent: 0.9
    priority_weight: 0.6
    eta: 0.9
    batch_size: 32
    vdn_halves: true
    lr: 6.25e-05
    adam_eps: 1.5e-05
    grad_clip: 5.0
    target_sync: 100
    num_games: 128
    act_base_eps: 0.1
    act_eps_alpha: 7.0
    num_eps: 80
    act_steps_per_round: 8
    updates_per_round: 1
    total_updates: 400
    eval_every: 200
    eval_games: 1000
    bc_updates: 6000
    bc_games: 4096
    bc_num_games: 256
    bc_act_steps: 8
    bc_loss: ce
    bc_margin: 0.8
    bc_margin_weight: 1.0
    bc_td_weight: 0.25
    bc_lr: 0.002
    bc_lr_final: 0.0002
    bc_batch_size: 64
    torch_threads: 1
  git_commit: cf80189fcc7e49d4c72f2ef514c0a08f8990c8b3
  env_steps: 428032
  teacher_steps: 0
  updates: 400
  bc_updates: 0
  wall_time_s: 134.6
  torch_threads: 1
  command: lh-bench pool train --method iql+op --type 1 --seed 1 --budget cpu_pool --init r2d2:r2d2-iql-t1-s1 --out suite/pool_weights
- id: r2d2-iql-t1-s1
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init bc:rank-new-03, budget cpu_pool
  weights: pool_weights/r2d2-iql-t1-s1.pt
  sha256: 0780c04f860bbc01c5838cb060c72a7e8d0e7ff83602c0b8cc2f7a9af42528f5
  self_play_greedy: 17.917
  self_play_sem: 0.1965
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: bc:rank-new-03
  budget: cpu_pool
  config:
    method: iql
    sad: false
    other_play: false
    aux_weight: 0.0
    type: 1
    rnn: lstm
    num_ff: 1
    num_rnn: 1
    hidden: 256
    gamma: 0.999
    multi_step: 3
    seq_len: 80
    truncation_penalty: true
    replay_capacity: 4096
    burn_in: 512
    priority_exponent: 0.9
    priority_weight: 0.6
    eta: 0.9
    batch_size: 32
    vdn_halves: true
    lr: 6.25e-05
    adam_eps: 1.5e-05
    grad_clip: 5.0
    target_sync: 100
    num_games: 128
    act_base_eps: 0.1
    act_eps_alpha: 7.0
    num_eps: 80
    act_steps_per_round: 8
    updates_per_round: 1
    total_updates: 400
    eval_every: 200
    eval_games: 1000
    bc_updates: 6000
    bc_games: 4096
    bc_num_games: 256
    bc_act_steps: 8
    bc_loss: ce
    bc_margin: 0.8
    bc_margin_weight: 1.0
    bc_td_weight: 0.25
    bc_lr: 0.002
    bc_lr_final: 0.0002
    bc_batch_size: 64
    torch_threads: 1
  git_commit: 1608df1f32f4ce2f84e0f18f8c767af121461932
  env_steps: 428032
  teacher_steps: 12583666
  updates: 400
  bc_updates: 6000
  wall_time_s: 2958.7
  torch_threads: 1
  command: lh-bench pool train --method iql --type 1 --seed 1 --budget cpu_pool --init bc:rank-new-03 --out suite/pool_weights
- id: r2d2-sad-t1-s1
  kind: learned
  family: sad
  method: SAD
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad_greedy
  description: R2D2 SAD Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init bc:col-new-03, budget cpu_pool
  weights: pool_weights/r2d2-sad-t1-s1.pt
  sha256: f0ff67501a4e487eb79abbb48268c1bc46ee714efd188d2dc17bc4d93ea9acb1
  self_play_greedy: 16.17
  self_play_sem: 0.2288
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: bc:col-new-03
  budget: cpu_pool
  config:
    method: vdn
    sad: true
    other_play: false
    aux_weight: 0.0
    type: 1
    rnn: lstm
    num_ff: 1
    num_rnn: 1
    hidden: 256
    gamma: 0.999
    multi_step: 3
    seq_len: 80
    truncation_penalty: true
    replay_capacity: 4096
    burn_in: 512
    priority_exponent: 0.9
    priority_weight: 0.6
    eta: 0.9
    batch_size: 32
    vdn_halves: true
    lr: 6.25e-05
    adam_eps: 1.5e-05
    grad_clip: 5.0
    target_sync: 100
    num_games: 128
    act_base_eps: 0.1
    act_eps_alpha: 7.0
    num_eps: 80
    act_steps_per_round: 8
    updates_per_round: 1
    total_updates: 400
    eval_every: 200
    eval_games: 1000
    bc_updates: 6000
    bc_games: 4096
    bc_num_games: 256
    bc_act_steps: 8
    bc_loss: ce
    bc_margin: 0.8
    bc_margin_weight: 1.0
    bc_td_weight: 0.25
    bc_lr: 0.002
    bc_lr_final: 0.0002
    bc_batch_size: 64
    torch_threads: 1
  git_commit: 1608df1f32f4ce2f84e0f18f8c767af121461932
  env_steps: 428032
  teacher_steps: 12587852
  updates: 400
  bc_updates: 6000
  wall_time_s: 3054.6
  torch_threads: 1
  command: lh-bench pool train --method sad --type 1 --seed 1 --budget cpu_pool --init bc:col-new-03 --out suite/pool_weights
- id: r2d2-vdn-t1-s2
  kind: learned
  family: vdn
  method: VDN
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: R2D2 VDN Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 2, init bc:mix-cnro-03, budget cpu_pool
  weights: pool_weights/r2d2-vdn-t1-s2.pt
  sha256: 63bd7f32d787cd038c9add9bacc2b7f6e2184fa890d5563b10aaaa28c74c5cd9
  self_play_greedy: 17.357
  self_play_sem: 0.2379
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 2
  init: bc:mix-cnro-03
  budget: cpu_pool
  config:
    method: vdn
    sad: false
    other_play: false
    aux_weight: 0.0
    type: 1
    rnn: lstm
    num_ff: 1
    num_rnn: 1
    hidden: 256
    gamma: 0.999
    multi_step: 3
    seq_len: 80
    truncation_penalty: true
    replay_capacity: 4096
    burn_in: 512
    priority_exponent: 0.9
    priority_weight: 0.6
    eta: 0.9
    batch_size: 32
    vdn_halves: true
    lr: 6.25e-05
    adam_eps: 1.5e-05
    grad_clip: 5.0
    target_sync: 100
    num_games: 128
    act_base_eps: 0.1
    act_eps_alpha: 7.0
    num_eps: 80
    act_steps_per_round: 8
    updates_per_round: 1
    total_updates: 400
    eval_every: 200
    eval_games: 1000
    bc_updates: 6000
    bc_games: 4096
    bc_num_games: 256
    bc_act_steps: 8
    bc_loss: ce
    bc_margin: 0.8
    bc_margin_weight: 1.0
    bc_td_weight: 0.25
    bc_lr: 0.002
    bc_lr_final: 0.0002
    bc_batch_size: 64
    torch_threads: 1
  git_commit: c6b68c3a8f3933bf6eff2458a92604d39785f054+dirty
  env_steps: 428032
  teacher_steps: 12583474
  updates: 400
  bc_updates: 6000
  wall_time_s: 1761.9
  torch_threads: 1
  command: lh-bench pool train --method vdn --type 1 --seed 2 --budget cpu_pool --init bc:mix-cnro-03 --out suite/pool_weights
- id: r2d2-iql-value-t1-s1
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256), value learner: r2d2-iql-t1-s1 + 2000 anchored (weight 1) and 1500
    plain self-play RL updates (value recipe); the default learner'
  weights: pool_weights/r2d2-iql-value-t1-s1.pt
  sha256: f25a85aacc645865680ab438e566cf948e2f041955ec2976c66e8598791d5cf9
  self_play_greedy: 17.122
  self_play_sem: 0.2224
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-t1-s1
  budget: cpu_value
  config:
    method: iql
    sad: false
    other_play: false
    aux_weight: 0.0
    type: 1
    rnn: lstm
    num_ff: 1
    num_rnn: 1
    hidden: 256
    gamma: 0.999
    multi_step: 3
    seq_len: 80
    truncation_penalty: true
    replay_capacity: 4096
    burn_in: 512
    priority_exponent: 0.9
    priority_weight: 0.6
    eta: 0.9
    batch_size: 32
    vdn_halves: true
    lr: 0.00025
    adam_eps: 1.5e-05
    grad_clip: 5.0
    target_sync: 100
    num_games: 128
    act_base_eps: 0.1
    act_eps_alpha: 7.0
    num_eps: 80
    act_steps_per_round: 8
    updates_per_round: 1
    total_updates: 3500
    eval_every: 500
    eval_games: 1000
    bc_updates: 5000
    bc_games: 4096
    bc_num_games: 256
    bc_act_steps: 8
    bc_loss: ce
    bc_margin: 0.8
    bc_margin_weight: 1.0
    bc_td_weight: 0.25
    bc_lr: 0.002
    bc_lr_final: 0.0002
    bc_batch_size: 64
    recipe: value
    rl_anchor_weight: 1.0
    rl_anchor_final: 1.0
    rl_anchor_updates: 2000
    rl_lr_final: 5.0e-05
    torch_threads: 1
  git_commit: 96078f3f7e758eca642ff25cbe872be9226152ce+dirty
  env_steps: 3602432
  teacher_steps: 0
  updates: 3500
  bc_updates: 0
  wall_time_s: 2019.4
  torch_threads: 1
  command: lh-bench pool train --method iql --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-t1-s1 --out runs/w2
    --id v2-iql-rank-256 --set hidden=256 --set total_updates=3500 --set rl_anchor_weight=1.0 --set rl_anchor_final=1.0 --set
    rl_anchor_updates=2000 --set rl_lr_final=0.00005 --set eval_every=500 --save-evals
  own_td_per_step: 0.2655
  own_td_games: 1000
  notes: 'trained on branch learner-recipe (old layout, code 96078f3 + uncommitted edits) on 1 core of the loaded 2-core machine;
    self-play on deals 1..2000: 16.91; no-op task (docs/pool.md, Value learners): lr 6.25e-5 +0.82 PASS, lr 1e-4 +0.65 PASS
    (seed 1); not reproduced in the new layout; shipped in harness/pool/value_weights/ as v2-iql-rank-256 before it joined
    the pool'
