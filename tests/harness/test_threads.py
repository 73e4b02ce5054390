"""torch's threads beside Numba's (lh_bench.harness.threads): the split, the re-pinning, the warning."""

from __future__ import annotations

import pytest
import torch

from lh_bench.errors import LhBenchError
from lh_bench.harness import threads
from lh_bench.harness.play import guarded_call


@pytest.fixture
def restore_torch_threads(monkeypatch):
    before = torch.get_num_threads()
    monkeypatch.setattr(threads, "_torch_threads", None)
    yield
    torch.set_num_threads(before)


def test_oversubscription_names_each_setting_above_the_cores():
    env = {"OMP_NUM_THREADS": "8", "MKL_NUM_THREADS": "2", "NUMBA_NUM_THREADS": "x"}
    assert threads.oversubscription(1, 2, env) == ["OMP_NUM_THREADS=8"]
    assert threads.oversubscription(4, 2, {}) == ["torch threads 4"]
    assert threads.oversubscription(2, 2, {"OMP_NUM_THREADS": "2"}) == []


def test_configure_pins_torch_and_every_policy_call_restores_it(restore_torch_threads, monkeypatch):
    monkeypatch.delenv(threads.ENV, raising=False)
    for name in threads.THREAD_VARIABLES:
        monkeypatch.delenv(name, raising=False)
    lines = []
    split = threads.configure(warn=lines.append)
    assert split["torch"] == 1 == torch.get_num_threads() and split["cores"] >= 1 and lines == []
    torch.set_num_threads(2)  # what a parallel Numba region does to torch's count
    seen = guarded_call("agent", "here", "act", torch.get_num_threads)
    assert seen == 1  # put back before the call into the policy
    cores = threads.available_cores()
    monkeypatch.setenv(threads.ENV, str(cores))
    assert threads.configure(warn=lines.append)["torch"] == cores == torch.get_num_threads() and lines == []
    monkeypatch.setenv("OMP_NUM_THREADS", str(cores + 5))
    threads.configure(1, warn=lines.append)
    assert len(lines) == 1 and f"OMP_NUM_THREADS={cores + 5} but this process may use {cores} core(s)" in lines[0]


def test_bad_thread_counts_are_one_line(restore_torch_threads, monkeypatch):
    with pytest.raises(LhBenchError, match="--threads must be >= 1"):
        threads.configure(0)
    monkeypatch.setenv(threads.ENV, "many")
    with pytest.raises(LhBenchError, match="LH_BENCH_TORCH_THREADS='many': expected a positive integer"):
        threads.configure()


def test_the_gym_env_pins_torch_unless_the_caller_did(restore_torch_threads, monkeypatch):
    pytest.importorskip("gymnasium")
    from lh_bench.harness.envs.gym_env import HanabiPartnerEnv

    monkeypatch.delenv(threads.ENV, raising=False)
    HanabiPartnerEnv("piers")
    assert threads.configured() == 1 == torch.get_num_threads()
    threads.configure(2)
    HanabiPartnerEnv("piers")  # the caller's own choice stays
    assert threads.configured() == 2
