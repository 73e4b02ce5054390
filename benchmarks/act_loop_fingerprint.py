"""Fingerprints of the self-play act loop, to show that a change to it leaves every number as it was.

    python benchmarks/act_loop_fingerprint.py > after.txt     # at the new commit
    git stash / git checkout OLD; python benchmarks/act_loop_fingerprint.py > before.txt
    diff before.txt after.txt                                  # no output: identical

For 13 configurations (IQL, VDN, SAD, IQL+OP, IQL+AUX, VDN+SAD+OP+AUX, SAD+OP, behaviour-cloning teachers with
and without Other-Play and for VDN+SAD+AUX, greedy evaluation, and ``max_games`` with a teacher and with the
network) it runs 150 act steps of 24 games with the ``smoke`` network, 3 learner updates, 60 more steps, and
prints a SHA-256 prefix of the replay contents, the episode builder's buffers, the weights, the recurrent state,
the epsilons, the greedy actions, the SAD greedy section and the RNG streams. Weights and actions depend on
torch's float kernels, so compare fingerprints made on the same machine. Not a test: it only means something as a
before/after pair (docs/performance.md).
"""

from __future__ import annotations

import hashlib

import numpy as np

from lh_bench.agents.r2d2.agent import R2D2Agent
from lh_bench.agents.r2d2.config import make_config, parse_method
from lh_bench.agents.r2d2.selfplay import SelfPlayActor
from lh_bench.agents.rule_pool import get_rule_agent

TEACHER = "rank-new-03"
# name -> (method, rule-agent teacher or None, explore, max_games)
CASES = {
    "iql": ("iql", None, True, None),
    "vdn": ("vdn", None, True, None),
    "sad": ("sad", None, True, None),
    "iql+op": ("iql+op", None, True, None),
    "iql+aux": ("iql+aux", None, True, None),
    "vdn+sad+op+aux": ("vdn+sad+op+aux", None, True, None),
    "sad+op": ("sad+op", None, True, None),
    "bc": ("iql", TEACHER, False, None),
    "bc+op": ("iql+op", TEACHER, False, None),
    "bc-vdn": ("vdn+sad+aux", TEACHER, False, None),
    "eval": ("sad+aux", None, False, None),
    "bc-max": ("iql+aux", TEACHER, False, 40),
    "iql-max": ("iql+aux", None, True, 40),
}


def digest(*arrays) -> str:
    m = hashlib.sha256()
    for a in arrays:
        m.update(np.ascontiguousarray(a).tobytes())
    return m.hexdigest()[:16]


def fingerprint(method: str, teacher: str | None, explore: bool, max_games: int | None) -> tuple[str, int, int]:
    kw = dict(num_games=24, replay_capacity=64, burn_in=8, batch_size=4)
    cfg = make_config("smoke", type=1, **parse_method(method), **kw)
    agent = R2D2Agent(cfg, device="cpu", seed=3)
    spec = get_rule_agent(teacher) if teacher else None
    actor = SelfPlayActor(agent, 24, seed_base=1 << 40, teacher=spec, explore=explore, max_games=max_games)
    agent.ensure_replay(seats=actor.seats_per_item, rows=actor.B * (1 if actor.vdn else actor.P))
    actor.run(150)
    for _ in range(3):
        agent.update()
    actor.run(60)
    r, b = agent.replay, agent.builder
    parts = [r.data[k] for k in sorted(r.data)] + [r.seq_len, r.tree]
    parts += [b.buf[k] for k in sorted(b.buf)] + [b.pos, b.active]
    parts += [p.detach().numpy() for p in agent.online.parameters()]
    parts += [actor.ctx.hid.numpy(), actor.ctx.eps, actor.ctx.greedy] + ([actor._greedy_bits] if cfg.sad else [])
    parts += [np.array([agent.rng.random(), actor.stats.env_steps, actor.stats.episodes, actor.stats.score_sum])]
    return digest(*parts), actor.stats.env_steps, actor.stats.episodes


if __name__ == "__main__":
    for name, case in CASES.items():
        fp, steps, episodes = fingerprint(*case)
        print(name, fp, steps, episodes, flush=True)
