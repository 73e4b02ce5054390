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
- id: r2d2-sad-aux-t1-s1
  kind: learned
  family: sad_aux
  method: SAD+AUX
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad_greedy
  description: R2D2 SAD+AUX Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init r2d2:r2d2-sad-t1-s1, budget cpu_pool
  weights: pool_weights/r2d2-sad-aux-t1-s1.pt
  sha256: 4ed92ec83e4bb9b894c4bf30f6643993ab67a6faaf1d11f4d00ec788188b4134
  self_play_greedy: 15.257
  self_play_sem: 0.2575
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-sad-t1-s1
  budget: cpu_pool
  config:
    method: vdn
    sad: true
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
    recipe: selfplay
    rl_anchor_weight: 0.0
    rl_anchor_final: 0.0
    rl_anchor_updates: 0
    rl_lr_final: 0.0
    torch_threads: 1
  git_commit: 30ed2d69755c29c007d8b359f41783b50acfac19+dirty
  env_steps: 428032
  teacher_steps: 0
  updates: 400
  bc_updates: 0
  wall_time_s: 159.6
  torch_threads: 1
  own_td_per_step: 0.4075
  own_td_games: 1000
  command: lh-bench pool train --method sad+aux --type 1 --seed 1 --budget cpu_pool --init r2d2:r2d2-sad-t1-s1 --out harness/pool/pool_weights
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
- id: r2d2-vdn-op-t1-s1
  kind: learned
  family: vdn_op
  method: VDN+OP
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: R2D2 VDN+OP Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init r2d2:r2d2-vdn-t1-s2, budget cpu_pool
  weights: pool_weights/r2d2-vdn-op-t1-s1.pt
  sha256: 790977ece387e4c61923c551b5648c327a49c8571bfe795f89d63e6baf244543
  self_play_greedy: 16.889
  self_play_sem: 0.2533
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-vdn-t1-s2
  budget: cpu_pool
  config:
    method: vdn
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
    recipe: selfplay
    rl_anchor_weight: 0.0
    rl_anchor_final: 0.0
    rl_anchor_updates: 0
    rl_lr_final: 0.0
    torch_threads: 1
  git_commit: 30ed2d69755c29c007d8b359f41783b50acfac19+dirty
  env_steps: 428032
  teacher_steps: 0
  updates: 400
  bc_updates: 0
  wall_time_s: 181.7
  torch_threads: 1
  own_td_per_step: 0.3897
  own_td_games: 1000
  command: lh-bench pool train --method vdn+op --type 1 --seed 1 --budget cpu_pool --init r2d2:r2d2-vdn-t1-s2 --out harness/pool/pool_weights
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
- id: r2d2-iql-rankold-t1-s2
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256) taught by rank-old-03: behaviour clone + 2000 anchored and 1500 plain
    self-play RL updates (value recipe; value_weights/r2d2-iql-rankold-value-t1-s1), 3000 plain updates (value_weights/r2d2-iql-rankold-t1-s1),
    then these 3000 plain updates, seed 2'
  weights: pool_weights/r2d2-iql-rankold-t1-s2.pt
  sha256: c979a9a1b5790f6568057d51e844aae93e3c6d6cc6234cbcf5ebc0c121e194d4
  self_play_greedy: 15.077
  self_play_sem: 0.2391
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 2
  init: r2d2:r2d2-iql-rankold-t1-s1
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
    total_updates: 3000
    eval_every: 500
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
    recipe: value
    rl_anchor_weight: 1.0
    rl_anchor_final: 1.0
    rl_anchor_updates: 0
    rl_lr_final: 6.25e-05
    torch_threads: 1
  git_commit: 69ffe5103f88af73f3781247a3b151583ca9f2ac
  env_steps: 3090432
  teacher_steps: 0
  updates: 3000
  bc_updates: 0
  wall_time_s: 620.7
  torch_threads: 1
  own_td_per_step: 0.3316
  own_td_games: 1000
  command: lh-bench pool train --method iql --type 1 --seed 2 --budget cpu_value --init r2d2:r2d2-iql-rankold-t1-s1 --out
    runs/third --id r2d2-iql-rankold-t1-s2 --set rl_anchor_updates=0 --set total_updates=3000 --save-evals
- id: r2d2-iql-gr-t1-s1
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256) taught by gr-oonnn-nnooo-co-s1 (a colour-asymmetric graded agent):
    behaviour clone + 2000 anchored and 1500 plain RL updates (value_weights/r2d2-iql-gr-value-t1-s1), then these 3000 plain
    self-play updates; the IQL arm of the other-play experiment (docs/pool.md)'
  weights: pool_weights/r2d2-iql-gr-t1-s1.pt
  sha256: 83449c3437f8298c97d64a7ffdf06d3cee8ee933561279ecb8048113b23261ad
  self_play_greedy: 17.215
  self_play_sem: 0.2307
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-gr-value-t1-s1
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
    total_updates: 3000
    eval_every: 500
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
    recipe: value
    rl_anchor_weight: 1.0
    rl_anchor_final: 1.0
    rl_anchor_updates: 0
    rl_lr_final: 6.25e-05
    torch_threads: 1
  git_commit: fc8fda7931e9a32453a4837eefb5a8204eff2a47
  env_steps: 3090432
  teacher_steps: 0
  updates: 3000
  bc_updates: 0
  wall_time_s: 587.5
  torch_threads: 1
  own_td_per_step: 0.2537
  own_td_games: 1000
  command: lh-bench pool train --method iql --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-gr-value-t1-s1 --out
    runs/fourth --id r2d2-iql-gr-t1-s1 --set rl_anchor_updates=0 --set total_updates=3000 --save-evals
- id: r2d2-iql-op-gr-t1-s1
  kind: learned
  family: iql_op
  method: IQL+OP
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL+OP Type-1 (LSTM, 1 FF, 1 RNN, 256) taught by gr-oonnn-nnooo-co-s1: the same start as r2d2-iql-gr-t1-s1
    (value_weights/r2d2-iql-gr-value-t1-s1), then 3000 self-play updates with other-play colour permutations; the OP arm of
    the other-play experiment (docs/pool.md)'
  weights: pool_weights/r2d2-iql-op-gr-t1-s1.pt
  sha256: 1291ba352eaef70fd20e1ad3f522992e349e251900cfe7bd425f92869b9326d0
  self_play_greedy: 16.667
  self_play_sem: 0.247
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-gr-value-t1-s1
  budget: cpu_value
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
    total_updates: 3000
    eval_every: 500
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
    recipe: value
    rl_anchor_weight: 1.0
    rl_anchor_final: 1.0
    rl_anchor_updates: 0
    rl_lr_final: 6.25e-05
    torch_threads: 1
  git_commit: fc8fda7931e9a32453a4837eefb5a8204eff2a47
  env_steps: 3088384
  teacher_steps: 0
  updates: 3000
  bc_updates: 0
  wall_time_s: 583.7
  torch_threads: 1
  own_td_per_step: 0.2689
  own_td_games: 1000
  command: lh-bench pool train --method iql+op --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-gr-value-t1-s1 --out
    runs/fourth-op --id r2d2-iql-op-gr-t1-s1 --set rl_anchor_updates=0 --set total_updates=3000 --save-evals
- id: r2d2-iql-value-h128-s1
  kind: learned
  family: iql
  method: IQL
  architecture: custom (LSTM, 1 FF, 1 RNN, 128)
  encoding: sad
  description: 'R2D2 IQL, LSTM 128: r2d2-iql-value-t1-s1 distilled (19,000 updates on its self-play games), then 4,000
    anchored (towards the teacher''s greedy move) and 3,000 plain self-play RL updates'
  weights: pool_weights/r2d2-iql-value-h128-s1.pt
  sha256: b60af978843ffe856da8f5d772dc3bdd15e14bf7e51f3901d8b8bc0eca39fc54
  self_play_greedy: 16.605
  self_play_sem: 0.1583
  self_play_deals: seeds 1..2000, bomb 0, greedy (lh-bench pool noop, before)
  seed: 1
  init: distill:r2d2-iql-value-t1-s1
  updates: 26000
  wall_time_s: 2076
  torch_threads: 1
  own_td_per_step: 0.2378
  own_td_games: 1000
  command: python examples/distill_narrow_learner.py --distill 5000 --distill-decay 0 --eval-every 1000 --out d/e1;
    python examples/distill_narrow_learner.py --init d/e1.d5000.pt --distill 20000 --distill-stop 14000 --eval-every
    2000 --out d/e2; python examples/distill_narrow_learner.py --init d/e2.d14000.pt --anchored 4000 --plain 3000 --lr
    2.5e-4 --lr-final 5e-5 --eval-every 1000 --out d/f2 (the file is d/f2.u7000.pt)
  notes: made on 2026-12-25 by the script's prototype, outside the repository, with the same operations in the same
    order (a short run of both, 30 distillation and 20 RL updates, gave identical weights and statistics); not yet
    re-made with the committed script. Wall time is the three runs' own clocks, one core beside one or two other runs.
