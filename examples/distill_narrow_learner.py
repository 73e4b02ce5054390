"""A narrower learner (LSTM 128) made from the default learner (LSTM 256): distillation, then value-recipe RL.

A prototype, measured once (docs/pool.md, "A narrower learner"): the student is the teacher's architecture at
``--hidden`` units (Type-1 shape: one feed-forward layer, one LSTM layer), whose updates are several times
cheaper on a CPU. Three phases, each optional, run in this order:

1. **Distillation** (``--distill N``) on the teacher's epsilon-greedy self-play games (its own exploration
   list, ``--distill-act-steps`` engine steps of 128 games before each update, a 4,096-sequence prioritised
   replay): per valid step ``q_weight x`` the Huber loss between the student's and the teacher's Q over the
   legal moves (their mean), plus, on the steps where the seat is on turn, the cross-entropy of the student's
   softmax over legal moves towards the teacher's greedy move. Learning rate ``--distill-lr``, falling linearly
   by the fraction ``--distill-decay`` over the N updates; ``--distill-stop M`` ends the phase after M of them
   (the schedule stays that of N).
2. **Anchored self-play RL** (``--anchored``): the value recipe's phase 2 (``AnchoredUpdater``): the student's
   own epsilon-greedy self-play, TD plus the large-margin loss (margin 0.8, weight 1) towards the *teacher's*
   greedy move on the same sequences.
3. **Plain self-play RL** (``--plain``): TD only. Phases 2-3 share one learning rate falling linearly from
   ``--lr`` to ``--lr-final``; a fresh replay of the student's games.

Every ``--eval-every`` updates: greedy self-play on 200 validation deals and the own TD loss per step on 200
games (``value_recipe.own_td``), one JSON line in ``OUT.jsonl``, the weights in ``OUT.d<U>.pt`` (phase 1) or
``OUT.u<U>.pt`` (phases 2-3), files that ``lh-bench pool noop`` and ``examples/cp_row_of_weights.py`` read.
One torch thread. The measured student was made by three runs, one after the other::

    python examples/distill_narrow_learner.py --distill 5000 --distill-decay 0 --eval-every 1000 --out d/e1
    python examples/distill_narrow_learner.py --init d/e1.d5000.pt --distill 20000 --distill-stop 14000 \\
        --eval-every 2000 --out d/e2
    python examples/distill_narrow_learner.py --init d/e2.d14000.pt --anchored 4000 --plain 3000 \\
        --lr 2.5e-4 --lr-final 5e-5 --eval-every 1000 --out d/f2
"""

from __future__ import annotations

import argparse
import json
import os
import time

import torch
import torch.nn.functional as F


def parse_args(argv=None) -> argparse.Namespace:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--teacher", default="r2d2-iql-value-t1-s1", help="a learned pool agent")
    ap.add_argument("--hidden", type=int, default=128)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--init", default=None, help="start from a weights file this script wrote")
    ap.add_argument("--distill", type=int, default=0)
    ap.add_argument("--distill-stop", type=int, default=0)
    ap.add_argument("--distill-lr", type=float, default=1e-3)
    ap.add_argument("--distill-decay", type=float, default=0.9)
    ap.add_argument("--distill-act-steps", type=int, default=2)
    ap.add_argument("--q-weight", type=float, default=0.25)
    ap.add_argument("--anchored", type=int, default=0)
    ap.add_argument("--plain", type=int, default=0)
    ap.add_argument("--lr", type=float, default=2.5e-4)
    ap.add_argument("--lr-final", type=float, default=5e-5)
    ap.add_argument("--eval-every", type=int, default=1000)
    ap.add_argument("--out", required=True, help="prefix of the output files")
    return ap.parse_args(argv)


def distill_loss(student_q, teacher_q, legal, lens, noop: int, q_weight: float):
    """Per-item loss float32[K] and agreement: Q over ``student_q``/``teacher_q`` float32[T, N, A] (N = K x S
    rows), ``legal`` float32[T, N, A], ``lens`` int[K]; see the module docstring."""
    from lh_bench.agents.r2d2.net import greedy_from_q

    T, N = student_q.shape[:2]
    K = lens.shape[0]
    S = N // K
    t = torch.arange(T).unsqueeze(1)
    mask = (t < lens.unsqueeze(0)).float().repeat_interleave(S, dim=1)
    huber = (F.smooth_l1_loss(student_q, teacher_q, reduction="none") * legal).sum(-1) / legal.sum(-1).clamp(min=1)
    on_turn = (legal[..., :noop].sum(-1) > 0).float() * mask
    target = greedy_from_q(teacher_q, legal)
    logp = F.log_softmax(student_q - (1.0 - legal) * 1e9, dim=-1)
    ce = -logp.gather(2, target.unsqueeze(2)).squeeze(2)
    per_item = (q_weight * huber * mask + ce * on_turn).sum(0).view(K, S).sum(-1)
    with torch.no_grad():
        same = greedy_from_q(student_q.detach(), legal) == target
        agree = (same.float() * on_turn).sum() / on_turn.sum()
    return per_item, float(agree)


def main(argv=None) -> None:
    a = parse_args(argv)
    torch.set_num_threads(1)
    from lh_bench.agents.r2d2.agent import R2D2Agent
    from lh_bench.agents.r2d2.selfplay import EVAL_SEED0, SelfPlayActor, evaluate_selfplay, train_seed_base
    from lh_bench.agents.r2d2.value_recipe import AnchoredUpdater, own_td
    from lh_bench.harness.pool.manifest import load_pool

    teacher = load_pool().make_policy(a.teacher)
    rl_updates = a.anchored + a.plain
    cfg = teacher.config.replace(
        hidden=a.hidden, bc_updates=0, total_updates=rl_updates, rl_anchor_updates=a.anchored, rl_anchor_weight=1.0,
        rl_anchor_final=1.0, lr=a.lr, rl_lr_final=a.lr_final, torch_threads=1,
    )  # fmt: skip
    agent = R2D2Agent(cfg, device="cpu", seed=a.seed, game=teacher.game)
    if a.init:
        agent.load_weights(torch.load(a.init, map_location="cpu", weights_only=True))
    for p in teacher.online.parameters():
        p.requires_grad_(False)
    updater = AnchoredUpdater(agent, teacher.online, cfg.bc_margin)

    def start_actor(actor_agent, seed_offset: int) -> SelfPlayActor:
        actor = SelfPlayActor(actor_agent, cfg.num_games, train_seed_base(a.seed) + seed_offset)
        actor_agent.ensure_replay(seats=actor.seats_per_item, rows=actor.B * (1 if actor.vdn else actor.P))
        agent.replay = actor_agent.replay  # the student learns from whichever agent plays
        while not agent.ready():
            actor.run(cfg.act_steps_per_round)
        return actor

    agent.set_lr(cfg.lr)
    if a.distill:
        teacher.config = teacher.config.replace(replay_capacity=cfg.replay_capacity, burn_in=cfg.burn_in)
        actor = start_actor(teacher, 1 << 37)
    else:
        actor = start_actor(agent, 0)
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    log = open(a.out + ".jsonl", "a")
    acc: dict[str, float] = {}
    n_acc, t0 = 0, time.perf_counter()

    def checkpoint(row: dict, tag: str) -> None:
        nonlocal acc, n_acc
        sp = evaluate_selfplay(agent, 200, seed0=EVAL_SEED0 + 100_000)
        td = own_td(agent, 200)
        row = {**{k: v / n_acc for k, v in acc.items()}, **row}
        row.update(sp_val=sp["mean"], own_td=td["td_per_step"], s=time.perf_counter() - t0)
        print(json.dumps({k: (round(v, 4) if isinstance(v, float) else v) for k, v in row.items()}), flush=True)
        log.write(json.dumps(row) + "\n")
        log.flush()
        torch.save(agent.weights_dict(), f"{a.out}.{tag}.pt")
        acc, n_acc = {}, 0

    if a.distill:
        agent.set_lr(a.distill_lr)
        for u in range(a.distill_stop or a.distill):
            agent.set_lr(a.distill_lr * (1 - a.distill_decay * u / max(1, a.distill - 1)), fresh=False)
            actor.run(a.distill_act_steps)
            agent._pin_threads()  # the engine's Numba kernels reset torch's thread count
            slots, w = agent.replay.sample(cfg.batch_size)
            batch = agent.replay.decode(slots, agent.device)
            q, _, _ = agent.online(batch["x"], batch["legal"])
            with torch.no_grad():
                qt, _, _ = teacher.online(batch["x"], batch["legal"])
            per_item, agree = distill_loss(q, qt, batch["legal"], batch["seq_len"], agent.noop, a.q_weight)
            loss = (per_item * torch.from_numpy(w)).mean()
            agent.optim.zero_grad(set_to_none=True)
            loss.backward()
            gn = torch.nn.utils.clip_grad_norm_(agent.online.parameters(), cfg.grad_clip)
            agent.optim.step()
            lens = batch["seq_len"].clamp(min=1).float()
            agent.replay.update_priority(slots, (per_item.detach() / lens).numpy() + 1e-3)
            agent.num_updates += 1
            stats = {"distill_loss": float(per_item.detach().mean() / batch["seq_len"].float().mean()),
                     "agree": agree, "grad_norm": float(gn)}  # fmt: skip
            for k, v in stats.items():
                acc[k] = acc.get(k, 0.0) + v
            n_acc += 1
            if (u + 1) % a.eval_every == 0:
                checkpoint({"phase": "distill", "updates": u + 1}, f"d{u + 1}")
        agent.set_lr(cfg.lr)
    for u in range(rl_updates):
        agent.set_lr(cfg.lr + (cfg.rl_lr_final - cfg.lr) * (u / max(1, rl_updates - 1)), fresh=False)
        if u == 0 and actor.agent is teacher:
            agent.replay = None
            actor = start_actor(agent, 0)
        actor.run(cfg.act_steps_per_round)
        weight = 1.0 if u < a.anchored else 0.0
        for k, v in updater.update(weight).items():
            acc[k] = acc.get(k, 0.0) + v
        n_acc += 1
        if (u + 1) % a.eval_every == 0 or u + 1 == rl_updates:
            row = {"updates": u + 1, "w": weight, "lr": agent.lr, "train_score": actor.stats.mean_recent()}
            checkpoint(row, f"u{u + 1}")
    updater.close()


if __name__ == "__main__":
    main()
