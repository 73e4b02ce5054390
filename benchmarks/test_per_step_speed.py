"""One game at a time: the public per-step API and the PettingZoo AEC env next to HLE's Python API.

    python -m pytest -n 0 benchmarks/test_per_step_speed.py --benchmark-columns=mean,ops,rounds

A round is ``STEPS`` moves of uniformly random legal play, one game at a time, each step reading the observation
of the seat on turn (see :func:`lh_bench.suite.bench.api_steps_per_second` and
:mod:`lh_bench.harness.envs.bench` for the loops). ``lh-bench bench engine`` prints the same as steps/s.
"""

from __future__ import annotations

import pytest

from lh_bench.harness.envs.bench import aec_moves_per_second, hle_env_moves_per_second
from lh_bench.suite.bench import api_steps_per_second, hle_api_steps_per_second

SECONDS = 0.5


@pytest.mark.parametrize(
    "name, fn",
    [
        ("lh-bench per-step API", api_steps_per_second),
        ("pyhanabi per-step", hle_api_steps_per_second),
        ("lh-bench PettingZoo AEC", aec_moves_per_second),
        ("HLE rl_env", hle_env_moves_per_second),
    ],
)
def test_one_game_at_a_time(benchmark, name, fn):
    if "hle" in fn.__name__:
        pytest.importorskip("hanabi_learning_environment.pyhanabi")
    benchmark.group = "one game at a time (moves per second in extra_info)"
    res = benchmark.pedantic(fn, args=(SECONDS,), rounds=3, iterations=1)
    benchmark.extra_info["per_s"] = res.get("steps_per_s", res.get("moves_per_s"))
