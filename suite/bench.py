"""Engine throughput measured side by side with HLE's Python API (``lh-bench bench engine``).

Work measured, for both: uniform-random legal play of 2-player games, and after every move the canonical
658-bit encoding of **every** seat. A step is one player move. Our engine runs B games in lock-step on all
cores; HLE's Python API (pyhanabi) plays one game at a time on one core. Figures are steps per second.
"""

from __future__ import annotations

import os
import time

import numpy as np

from .engine import PARALLEL_MIN_BATCH, HanabiEngine
from .random_play import random_play_parallel, random_play_serial
from .rules import GameConfig
from .state import state_bytes
from .thread_choice import ThreadChoice


def _numba_threads() -> int:
    import numba

    return int(numba.get_num_threads())


def jit_compile_seconds() -> float:
    """Seconds to get the random-play kernels ready in this process (from Numba's on-disk cache if warm)."""
    t0 = time.perf_counter()
    eng = HanabiEngine(GameConfig(), batch=2)
    eng.reset(0)
    obs = np.zeros((2, 2, eng.config.hle_dim), dtype=np.uint8)
    rng = np.arange(1, 3, dtype=np.uint64)
    seeds = np.arange(2, dtype=np.uint64)
    random_play_serial(eng.state, eng.cfg, rng, seeds, 1, True, obs)
    random_play_parallel(eng.state, eng.cfg, rng, seeds, 1, True, obs)
    return time.perf_counter() - t0


def engine_steps_per_second(
    batch: int, seconds: float = 1.0, encode: bool = True, seed: int = 0, mode: str = "auto"
) -> dict:
    """Random-legal steps/s of our engine for ``batch`` games, encoding every seat after each step.

    ``mode``: ``"serial"`` or ``"parallel"`` driver, or ``"auto"``: the engine's choice (serial below
    ``PARALLEL_MIN_BATCH`` games, else a :class:`~lh_bench.suite.thread_choice.ThreadChoice` timing both)."""
    eng = HanabiEngine(GameConfig(), batch=batch)
    eng.reset(seed)
    obs = np.zeros((batch, 2, eng.config.hle_dim), dtype=np.uint8)
    rng = np.arange(seed + 1, seed + 1 + batch, dtype=np.uint64) * np.uint64(2654435761)
    next_seed = np.arange(seed + batch, seed + 2 * batch, dtype=np.uint64)
    iters = max(1, int(20000 // batch))
    args = (eng.state, eng.cfg, rng, next_seed, iters, encode, obs)
    if mode == "auto" and batch < PARALLEL_MIN_BATCH:
        mode = "serial"
    choice = ThreadChoice()
    if mode == "auto":

        def call():
            choice.run(random_play_serial, random_play_parallel, *args)
    else:
        kernel = random_play_parallel if mode == "parallel" else random_play_serial

        def call():
            kernel(*args)

    kernel0 = random_play_serial if mode == "serial" else random_play_parallel
    kernel0(eng.state, eng.cfg, rng, next_seed, 1, encode, obs)  # warm-up (compile/cache load)
    steps = 0
    t0 = time.perf_counter()
    while True:
        call()
        steps += iters * batch
        dt = time.perf_counter() - t0
        if dt >= seconds:
            break
    threads = 1 if mode == "serial" else _numba_threads()
    return {
        "impl": "lh-bench",
        "batch": batch,
        "mode": mode,
        "threads": threads,
        "steps": steps,
        "seconds": dt,
        "steps_per_s": steps / dt,
        "state_bytes": state_bytes(eng.state),
        "obs_bytes": int(obs.nbytes),
        **({"parallel_share": choice.seen[1] / max(1, sum(choice.seen))} if mode == "auto" else {}),
    }


def hle_steps_per_second(seconds: float = 1.0, seed: int = 0, fast_parse: bool = False) -> dict:
    """The same work through HLE's Python API: pyhanabi, one game at a time.

    ``fast_parse`` decodes the encoder's C string with NumPy instead of pyhanabi's ``encode`` (which splits the
    string in Python); both give identical bits.
    """
    from hanabi_learning_environment import pyhanabi

    game = pyhanabi.HanabiGame({"players": 2, "seed": seed, "observation_type": 1})
    enc = pyhanabi.ObservationEncoder(game, pyhanabi.ObservationEncoderType.CANONICAL)
    rng = np.random.default_rng(seed)
    lib, ffi = pyhanabi.lib, pyhanabi.ffi

    def encode(obs):
        if not fast_parse:
            return enc.encode(obs)
        c_str = lib.EncodeObservation(enc._encoder, obs.observation())
        raw = ffi.string(c_str)
        lib.DeleteString(c_str)
        return np.frombuffer(raw, dtype=np.uint8)[::2] - 48

    steps = 0
    state = game.new_initial_state()
    t0 = time.perf_counter()
    while True:
        for _ in range(200):
            while state.cur_player() == pyhanabi.CHANCE_PLAYER_ID:
                state.deal_random_card()
            if state.is_terminal():
                state = game.new_initial_state()
                continue
            moves = state.legal_moves()
            state.apply_move(moves[int(rng.integers(len(moves)))])
            while state.cur_player() == pyhanabi.CHANCE_PLAYER_ID and not state.is_terminal():
                state.deal_random_card()
            for p in range(2):
                encode(state.observation(p))
            steps += 1
        dt = time.perf_counter() - t0
        if dt >= seconds:
            break
    name = "hle-pyhanabi+numpy-parse" if fast_parse else "hle-pyhanabi"
    return {"impl": name, "batch": 1, "threads": 1, "steps": steps, "seconds": dt, "steps_per_s": steps / dt}


def api_steps_per_second(seconds: float = 1.0, seed: int = 0) -> dict:
    """One game at a time through the public per-step API: each step reads the observation of the seat on turn
    (:meth:`HanabiEngine.encode_hle_current`, uint8[1, 658]) and the legal mask, picks a uniformly random legal
    move (from a precomputed stream of uniforms) and plays it with :meth:`HanabiEngine.step_current`; a
    finished game is dealt again with :meth:`HanabiEngine.reset`."""
    eng = HanabiEngine(GameConfig(), batch=1)
    u = np.random.default_rng(seed).random(1 << 16)
    move = np.zeros(1, dtype=np.int64)
    obs = np.empty((1, eng.config.hle_dim), dtype=np.uint8)
    state = eng.state

    def play(n: int, deal: int) -> int:
        for i in range(n):
            eng.encode_hle_current(obs)
            legal = np.flatnonzero(eng.legal_mask()[0, state.cur[0]])
            move[0] = legal[int(u[i & 0xFFFF] * len(legal))]
            if eng.step_current(move)[1][0]:
                deal += 1
                eng.reset(deal)
        return deal

    eng.reset(seed)
    deal = play(200, seed)  # warm-up (kernel entry points)
    steps = 0
    t0 = time.perf_counter()
    while True:
        deal = play(2000, deal)
        steps += 2000
        dt = time.perf_counter() - t0
        if dt >= seconds:
            break
    return {"impl": "lh-bench per-step API", "batch": 1, "threads": 1, "steps": steps, "seconds": dt,
            "steps_per_s": steps / dt, "us_per_step": dt / steps * 1e6}  # fmt: skip


def hle_api_steps_per_second(seconds: float = 1.0, seed: int = 0) -> dict:
    """The same work through pyhanabi: the observation of the seat on turn encoded (C string parsed with
    NumPy, the fast way), its legal moves, a random one applied, chance moves dealt."""
    from hanabi_learning_environment import pyhanabi

    game = pyhanabi.HanabiGame({"players": 2, "seed": seed, "observation_type": 1})
    enc = pyhanabi.ObservationEncoder(game, pyhanabi.ObservationEncoderType.CANONICAL)
    lib, ffi = pyhanabi.lib, pyhanabi.ffi
    u = np.random.default_rng(seed).random(1 << 16)
    steps = 0
    state = game.new_initial_state()
    t0 = time.perf_counter()
    while True:
        for i in range(500):
            while state.cur_player() == pyhanabi.CHANCE_PLAYER_ID:
                state.deal_random_card()
            if state.is_terminal():
                state = game.new_initial_state()
                continue
            ob = state.observation(state.cur_player())  # kept alive while its C observation is encoded
            c_str = lib.EncodeObservation(enc._encoder, ob.observation())
            np.frombuffer(ffi.string(c_str), dtype=np.uint8)[::2] - 48
            lib.DeleteString(c_str)
            moves = state.legal_moves()
            state.apply_move(moves[int(u[i] * len(moves))])
            steps += 1
        dt = time.perf_counter() - t0
        if dt >= seconds:
            break
    return {"impl": "hle-pyhanabi per-step", "batch": 1, "threads": 1, "steps": steps, "seconds": dt,
            "steps_per_s": steps / dt, "us_per_step": dt / steps * 1e6}  # fmt: skip


def run_engine_benchmark(
    batches=(1, 256, 4096), seconds: float = 2.0, with_hle: bool = True, per_step: bool = True, modes=("auto",)
) -> dict:
    """All measurements of ``lh-bench bench engine`` in one run, with ratios to HLE's Python API: random play
    for each batch size (and each of ``modes`` from B = 256 on), and with ``per_step`` one game at a time
    through the public API next to pyhanabi's."""
    result = {
        "work": "2-player uniform-random legal play, canonical 658-bit encoding of every seat after every step",
        "cpu_count": os.cpu_count(),
        "numba_threads": _numba_threads(),
        "load_average": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
        "jit_seconds": jit_compile_seconds(),
        "rows": [],
        "per_step": [],
    }
    hle = None
    if with_hle:
        try:
            hle = hle_steps_per_second(seconds)
            result["rows"].append(hle)
            result["rows"].append(hle_steps_per_second(seconds, fast_parse=True))
        except ImportError:
            result["hle_missing"] = True
    for b in batches:
        for mode in modes if b >= PARALLEL_MIN_BATCH else ("serial",):
            row = engine_steps_per_second(b, seconds, mode=mode)
            if hle:
                row["ratio_vs_hle_python"] = row["steps_per_s"] / hle["steps_per_s"]
            result["rows"].append(row)
    if per_step:
        api = api_steps_per_second(seconds)
        result["per_step"].append(api)
        if hle is not None:
            ref = hle_api_steps_per_second(seconds)
            api["ratio_vs_hle_python"] = api["steps_per_s"] / ref["steps_per_s"]
            result["per_step"].append(ref)
    return result
