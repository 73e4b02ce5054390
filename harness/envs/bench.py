"""Moves per second of the PettingZoo AEC env next to HLE's own Python env (``lh-bench bench engine``).

Both play uniformly random legal moves (drawn from a precomputed stream of uniforms) one game at a time through
the usual loop of the env's API; a move is one player move, a finished game is reset.

- ours: ``for agent in env.agent_iter(): obs, reward, term, trunc, info = env.last(); env.step(a)`` on
  :func:`lh_bench.harness.envs.pettingzoo_env.env` (the order-enforcing wrapper, as users get it), the move
  drawn from ``obs["action_mask"]``;
- HLE: ``hanabi_learning_environment.rl_env.HanabiEnv`` (``make("Hanabi-Full", num_players=2)``), the move drawn
  from the current player's ``legal_moves_as_int``.
"""

from __future__ import annotations

import time

import numpy as np


def aec_moves_per_second(seconds: float = 1.0, seed: int = 0) -> dict:
    from .pettingzoo_env import env as make_env

    env = make_env()
    u = np.random.default_rng(seed).random(1 << 16)

    def play(n: int) -> int:
        done = 0
        while done < n:
            for _ in env.agent_iter():
                obs, _, term, trunc, _ = env.last()
                if term or trunc:
                    env.step(None)
                    continue
                legal = np.flatnonzero(obs["action_mask"])
                env.step(int(legal[int(u[done & 0xFFFF] * len(legal))]))
                done += 1
            env.reset()
        return done

    env.reset(seed=seed)
    play(200)
    moves = 0
    t0 = time.perf_counter()
    while True:
        moves += play(2000)
        dt = time.perf_counter() - t0
        if dt >= seconds:
            break
    return {"impl": "lh-bench PettingZoo AEC env", "moves": moves, "seconds": dt, "moves_per_s": moves / dt}


def hle_env_moves_per_second(seconds: float = 1.0, seed: int = 0) -> dict:
    from hanabi_learning_environment import rl_env

    env = rl_env.make("Hanabi-Full", num_players=2)
    u = np.random.default_rng(seed).random(1 << 16)
    obs = env.reset()
    moves = 0
    t0 = time.perf_counter()
    while True:
        for _ in range(200):
            legal = obs["player_observations"][obs["current_player"]]["legal_moves_as_int"]
            obs, _, done, _ = env.step(int(legal[int(u[moves & 0xFFFF] * len(legal))]))
            moves += 1
            if done:
                obs = env.reset()
        dt = time.perf_counter() - t0
        if dt >= seconds:
            break
    return {"impl": "hle rl_env.HanabiEnv", "moves": moves, "seconds": dt, "moves_per_s": moves / dt}
