# Value learners (docs/pool.md, "Value learners"), not in the default pool; `weights` relative to harness/pool/.
agents:
- id: v2-iql-rank-256
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256): r2d2-iql-t1-s1 + 2000 anchored (weight 1) and 1500 plain self-play
    RL updates (value recipe)'
  weights: value_weights/v2-iql-rank-256.pt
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
    self-play on deals 1..2000: 16.91; no-op task (docs/pool.md, Value learners): lr 6.25e-5 +0.82 PASS, lr 1e-4 +0.65 PASS (seed 1); not reproduced
    in the new layout'
- id: v2-iql-rank-256-u2000
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256): r2d2-iql-t1-s1 + 2000 anchored self-play RL updates (value recipe,
    anchor weight 1); the weights at RL update 2000 of the command'
  weights: value_weights/v2-iql-rank-256-u2000.pt
  sha256: 5e8be5b290fcb942e01cbe6ccb3af313928629bd4c46c140ea86a2d95b365a6d
  self_play_greedy: 18.338
  self_play_sem: 0.1766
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
  teacher_steps: 0
  updates: 2000
  bc_updates: 0
  wall_time_s: 1115.0
  torch_threads: 1
  command: lh-bench pool train --method iql --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-t1-s1 --out runs/w2
    --id v2-iql-rank-256 --set hidden=256 --set total_updates=3500 --set rl_anchor_weight=1.0 --set rl_anchor_final=1.0 --set
    rl_anchor_updates=2000 --set rl_lr_final=0.00005 --set eval_every=500 --save-evals
  own_td_per_step: 0.2311
  own_td_games: 1000
  checkpoint_of: v2-iql-rank-256 (RL update 2000 of 3500; file <out>/v2-iql-rank-256.u2000.pt)
  notes: 'trained on branch learner-recipe (old layout, code 96078f3 + uncommitted edits) on 1 core of the loaded 2-core machine;
    wall time to update 2000 from its log; self-play on deals 1..2000: 18.266; no-op task (docs/pool.md, Value learners):
    lr 6.25e-5 -1.49 FAIL (seed 1) and -0.82 PASS (seed 2), lr 1e-4 -0.55 PASS (seed 1); not reproduced in the new layout'
- id: r2d2-iql-rankold-value-t1-s1
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256): behaviour clone of rank-old-03 (6000 updates) + 2000 anchored and
    1500 plain self-play RL updates (value recipe); stage 1 of r2d2-iql-rankold-t1-s2'
  weights: value_weights/r2d2-iql-rankold-value-t1-s1.pt
  sha256: bd4ad62b58891c1bda821deaf34321cb2e9315e1182e5dffca5c7a28c2167cf8
  self_play_greedy: 12.547
  self_play_sem: 0.2808
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: bc:rank-old-03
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
    rl_anchor_updates: 2000
    rl_lr_final: 6.25e-05
    torch_threads: 1
  git_commit: 562e1cd4153660ff90de9bc6e87a0e1e40fb9131
  env_steps: 3602432
  teacher_steps: 12592244
  updates: 3500
  bc_updates: 6000
  wall_time_s: 3870.4
  torch_threads: 1
  own_td_per_step: 0.4613
  own_td_games: 1000
  command: lh-bench pool train --method iql --type 1 --seed 1 --budget cpu_value --init bc:rank-old-03 --out runs/third --id
    r2d2-iql-rankold-value-t1-s1 --set total_updates=3500 --save-evals
- id: r2d2-iql-rankold-t1-s1
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256): r2d2-iql-rankold-value-t1-s1 + 3000 plain self-play RL updates;
    stage 2 of r2d2-iql-rankold-t1-s2'
  weights: value_weights/r2d2-iql-rankold-t1-s1.pt
  sha256: 43565999c09bcf3698d770865e4bc74b3ab012b9fc1a1eb8f054d686a94c3b54
  self_play_greedy: 14.435
  self_play_sem: 0.2552
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-rankold-value-t1-s1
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
  wall_time_s: 614.7
  torch_threads: 1
  own_td_per_step: 0.3442
  own_td_games: 1000
  command: lh-bench pool train --method iql --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-rankold-value-t1-s1
    --out runs/third --id r2d2-iql-rankold-t1-s1 --set rl_anchor_updates=0 --set total_updates=3000 --save-evals
- id: r2d2-iql-gr-value-t1-s1
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256): behaviour clone of gr-oonnn-nnooo-co-s1 (6000 updates) + 2000 anchored
    and 1500 plain self-play RL updates (value recipe); the common start of r2d2-iql-gr-t1-s1 and r2d2-iql-op-gr-t1-s1'
  weights: value_weights/r2d2-iql-gr-value-t1-s1.pt
  sha256: 8b4d14f1b05612a1b3f7be57cb32357a21d97fe7de1b23e07d72fae5b6646a02
  self_play_greedy: 16.498
  self_play_sem: 0.2496
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: bc:gr-oonnn-nnooo-co-s1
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
    rl_anchor_updates: 2000
    rl_lr_final: 6.25e-05
    torch_threads: 1
  git_commit: 0353e2d2fae1a4243db013efc63476967486bc71
  env_steps: 3601408
  teacher_steps: 12579170
  updates: 3500
  bc_updates: 6000
  wall_time_s: 2634.0
  torch_threads: 1
  own_td_per_step: 0.3076
  own_td_games: 1000
  command: lh-bench pool train --method iql --type 1 --seed 1 --budget cpu_value --init bc:gr-oonnn-nnooo-co-s1 --out runs/fourth
    --id r2d2-iql-gr-value-t1-s1 --set total_updates=3500 --save-evals
- id: r2d2-iql-aux-gr-t1-s1
  kind: learned
  family: iql_aux
  method: IQL+AUX
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL+AUX Type-1 (LSTM, 1 FF, 1 RNN, 256): the start of the other-play experiment (value_weights/r2d2-iql-gr-value-t1-s1)
    + 3000 self-play updates with the auxiliary own-hand loss; its third arm, measured but not a pool agent (docs/pool.md)'
  weights: value_weights/r2d2-iql-aux-gr-t1-s1.pt
  sha256: 464ebda3c26ce0feaa6928ebd51c69ea04bb73c26f9bb8010a29a23cc3bdd667
  self_play_greedy: 18.175
  self_play_sem: 0.2057
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-gr-value-t1-s1
  budget: cpu_value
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
  git_commit: 53caa8623b4c0adc3f9591c3d508e0bbeed87be4
  env_steps: 3090432
  teacher_steps: 0
  updates: 3000
  bc_updates: 0
  wall_time_s: 575.7
  torch_threads: 1
  own_td_per_step: 0.2459
  own_td_games: 1000
  command: lh-bench pool train --method iql+aux --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-gr-value-t1-s1 --out
    runs/fourth-aux --id r2d2-iql-aux-gr-t1-s1 --set rl_anchor_updates=0 --set total_updates=3000 --save-evals
- id: r2d2-iql-gr-t1-s2
  kind: learned
  family: iql
  method: IQL
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 2, init r2d2:r2d2-iql-gr-value-t1-s1, budget cpu_value: the
    IQL arm''s second seed in the other-play experiment (start value_weights/r2d2-iql-gr-value-t1-s1, 3000 self-play updates,
    seed 2); measured, not a pool agent (docs/pool.md)'
  weights: value_weights/r2d2-iql-gr-t1-s2.pt
  sha256: d5cdd46ee14391353935549304bcb092083b30ddd9a6fd1b2e1c72e5055bba28
  self_play_greedy: 17.362
  self_play_sem: 0.2318
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 2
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
  git_commit: 3837f850f4393385e59b6ec91fe649d69b82156f
  env_steps: 3089408
  teacher_steps: 0
  updates: 3000
  bc_updates: 0
  wall_time_s: 708.9
  torch_threads: 1
  own_td_per_step: 0.269
  own_td_games: 1000
  command: lh-bench pool train --method iql --type 1 --seed 2 --budget cpu_value --init r2d2:r2d2-iql-gr-value-t1-s1 --out
    runs/op2-iql --id r2d2-iql-gr-t1-s2 --set rl_anchor_updates=0 --set total_updates=3000 --save-evals
- id: r2d2-iql-op-gr-t1-s2
  kind: learned
  family: iql_op
  method: IQL+OP
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL+OP Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 2, init r2d2:r2d2-iql-gr-value-t1-s1, budget cpu_value:
    the IQL+OP arm''s second seed in the other-play experiment (start value_weights/r2d2-iql-gr-value-t1-s1, 3000 self-play
    updates, seed 2); measured, not a pool agent (docs/pool.md)'
  weights: value_weights/r2d2-iql-op-gr-t1-s2.pt
  sha256: 3b0a2098b8fa9850deafe4f34629fb6261778b98de47488456f656607a77b894
  self_play_greedy: 16.615
  self_play_sem: 0.2487
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 2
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
  git_commit: 3837f850f4393385e59b6ec91fe649d69b82156f
  env_steps: 3088384
  teacher_steps: 0
  updates: 3000
  bc_updates: 0
  wall_time_s: 977.4
  torch_threads: 1
  own_td_per_step: 0.2965
  own_td_games: 1000
  command: lh-bench pool train --method iql+op --type 1 --seed 2 --budget cpu_value --init r2d2:r2d2-iql-gr-value-t1-s1 --out
    runs/op2-op --id r2d2-iql-op-gr-t1-s2 --set rl_anchor_updates=0 --set total_updates=3000 --save-evals
- id: r2d2-iql-op-value-t1-s1
  kind: learned
  family: iql_op
  method: IQL+OP
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL+OP Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init r2d2:r2d2-iql-op-t1-s1, budget cpu_value: the shipped
    behaviour clone r2d2-iql-op-t1-s1 + 2000 anchored self-play updates with other-play (value recipe, stage 1 of its conversion
    to a value learner); measured, not a pool agent (docs/pool.md)'
  weights: value_weights/r2d2-iql-op-value-t1-s1.pt
  sha256: cb3ededa1f9b1ec4e2d978fd9f92bfd812ee0cd0416b4d91b74074eb0ace1980
  self_play_greedy: 16.904
  self_play_sem: 0.2334
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-op-t1-s1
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
    total_updates: 2000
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
    rl_anchor_updates: 2000
    rl_lr_final: 6.25e-05
    torch_threads: 1
  git_commit: 3837f850f4393385e59b6ec91fe649d69b82156f
  env_steps: 2066432
  teacher_steps: 0
  updates: 2000
  bc_updates: 0
  wall_time_s: 811.7
  torch_threads: 1
  own_td_per_step: 0.2954
  own_td_games: 1000
  command: lh-bench pool train --method iql+op --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-op-t1-s1 --out runs/opvalue
    --id r2d2-iql-op-value-t1-s1 --save-evals
- id: r2d2-iql-op-value2-t1-s1
  kind: learned
  family: iql_op
  method: IQL+OP
  architecture: Type-1 (LSTM, 1 FF, 1 RNN, 256)
  encoding: sad
  description: 'R2D2 IQL+OP Type-1 (LSTM, 1 FF, 1 RNN, 256), seed 1, init r2d2:r2d2-iql-op-value-t1-s1, budget cpu_value:
    stage 1 (value_weights/r2d2-iql-op-value-t1-s1) + 1500 plain self-play updates with other-play: r2d2-iql-op-t1-s1 converted
    to a value learner; passes the no-op task; measured, not a pool agent (docs/pool.md)'
  weights: value_weights/r2d2-iql-op-value2-t1-s1.pt
  sha256: 60e87e397651612d74469a908b48cfdb30cbb13afc1343644a5307cec94a1910
  self_play_greedy: 17.138
  self_play_sem: 0.2172
  self_play_deals: seeds 1..1000, bomb 0, greedy
  type: 1
  seed: 1
  init: r2d2:r2d2-iql-op-value-t1-s1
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
    total_updates: 1500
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
  git_commit: 3837f850f4393385e59b6ec91fe649d69b82156f+dirty
  env_steps: 1554432
  teacher_steps: 0
  updates: 1500
  bc_updates: 0
  wall_time_s: 546.3
  torch_threads: 1
  own_td_per_step: 0.2393
  own_td_games: 1000
  command: lh-bench pool train --method iql+op --type 1 --seed 1 --budget cpu_value --init r2d2:r2d2-iql-op-value-t1-s1 --out
    runs/opvalue --id r2d2-iql-op-value2-t1-s1 --set rl_anchor_updates=0 --set total_updates=1500 --save-evals
