"""The Gymnasium partner envs: Gymnasium's env checker, and the games checked against the harness's game loop."""

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

from lh_bench.harness.envs.gym_env import ENV_ID, HanabiPartnerEnv, HanabiPartnerVectorEnv, register_envs  # noqa: E402
from lh_bench.harness.play import play_games  # noqa: E402
from lh_bench.harness.pool import load_agent  # noqa: E402
from lh_bench.suite import GameConfig, HanabiEngine  # noqa: E402
from lh_bench.suite.engine import EngineInputError  # noqa: E402

NOOP = GameConfig().noop

pytestmark = pytest.mark.filterwarnings("ignore:.*render fps.*", "ignore:.*not having a spec.*")


def test_gymnasium_env_checker():
    # the checker steps with unmasked random actions, so illegal ones are replaced by random legal moves
    check_env(HanabiPartnerEnv("iggi", illegal_action="random", render_mode="ansi"))
    register_envs()
    register_envs()  # idempotent
    env = gymnasium.make(ENV_ID, partner="piers", illegal_action="random", render_mode="ansi")
    check_env(env.unwrapped)
    vec = gymnasium.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", partner="iggi")
    obs, info = vec.reset(seed=0)
    assert obs.shape == (3, 658) and obs.dtype == np.uint8 and info["action_mask"].shape == (3, 20)


def _full_legal(mask20):
    """uint8[B, 21] protocol mask from the env's int8[B, 20] action mask."""
    legal = np.zeros((mask20.shape[0], NOOP + 1), dtype=np.uint8)
    legal[:, :NOOP] = mask20
    legal[~mask20.any(axis=1), NOOP] = 1
    return legal


def _drive(env, learner, seed, learner_seed):
    """Play the learner through ``env`` until every row finished its first game: (seats, deal seeds, scores,
    returns) of those first games."""
    B = env.num_envs
    obs, info = env.reset(seed=seed)
    seats, deals = info["seat"].copy(), env.deal_seeds.copy()
    learner.reset(B, learner_seed)
    # as in the harness, a learner in seat 1 first sees the opening state with only the no-op legal (first=True
    # everywhere); a learner in seat 0 makes its first move in that same call
    legal = _full_legal(info["action_mask"])
    legal[seats == 1] = 0
    legal[seats == 1, NOOP] = 1
    a0 = np.asarray(learner.act(obs, legal, np.ones(B, dtype=bool)))
    first = np.zeros(B, dtype=bool)
    score = np.full(B, -1, dtype=np.int64)
    ret = np.zeros(B)
    finished = np.zeros(B, dtype=bool)
    for _ in range(200):
        legal = _full_legal(info["action_mask"])
        if a0 is not None:  # the seat-0 rows have chosen already: hide their moves from this call
            legal[seats == 0] = 0
            legal[seats == 0, NOOP] = 1
        a = np.asarray(learner.act(obs, legal, first))
        if a0 is not None:
            a, a0 = np.where(seats == 0, a0, a), None
        obs, r, term, trunc, info = env.step(np.where(a == NOOP, 0, a))
        ret[~finished] += r[~finished]
        ended = (term | trunc) & ~finished
        if ended.any():
            score[ended] = info["episode_score"][ended]
        finished |= ended
        running = env.engine.status == 0
        # invariant: the learner is on turn in every running game when step returns
        assert (env.engine.cur_player[running] == info["seat"][running]).all()
        if finished.all():
            return seats, deals, score, ret
    raise AssertionError("games did not end")


@pytest.mark.parametrize("seat", [0, 1, "random"])
def test_vector_env_plays_the_same_games_as_the_harness(seat):
    """The env's first game in each row is move for move the harness's game with the same deal and seeds."""
    B = 24
    env = HanabiPartnerVectorEnv(B, partner="piers", seat=seat)
    seats, deals, score, ret = _drive(env, load_agent("iggi"), seed=3, learner_seed=77)
    if seat != "random":
        assert (seats == seat).all()
    else:
        assert 0 < seats.sum() < B
    # independent reference: the harness's loop on a fresh engine, the learner as role 0
    ref = play_games(
        HanabiEngine(GameConfig(), batch=B), (load_agent("iggi"), load_agent("piers")), ("iggi", "piers"),
        deals, seats, (77, env.partner_seed),
    )  # fmt: skip
    np.testing.assert_array_equal(score, ref)
    np.testing.assert_allclose(ret, score)  # a game's rewards sum to its final score (0 after a bomb)


class OpeningPlayer:
    """Test partner: plays slot 0 on its first turn of a game (scoring when that card is a 1), then never plays."""

    encoding = "hle"

    def reset(self, batch_size, seed):
        self.rng = np.random.default_rng(seed)
        self.opening = np.zeros(batch_size, dtype=bool)

    def act(self, obs, legal, first):
        self.opening |= first
        out = np.full(len(legal), NOOP)
        for b in np.flatnonzero(legal[:, :NOOP].any(axis=1)):
            if self.opening[b]:
                out[b] = 5  # play slot 0
            else:  # a hint if one is legal, else a discard
                hints = 10 + np.flatnonzero(legal[b, 10:NOOP])
                out[b] = self.rng.choice(hints if hints.size else np.flatnonzero(legal[b, :NOOP]))
            self.opening[b] = False
        return out


def _non_play(mask, rng):
    """A random legal discard or hint per row (0 in rows with no legal move)."""
    out = np.zeros(len(mask), dtype=np.int64)
    for b, m in enumerate(mask):
        ok = np.flatnonzero(m * (np.arange(NOOP) // 5 != 1))
        if ok.size:
            out[b] = rng.choice(ok)
    return out


def test_autoreset_next_step_and_seeding():
    env = HanabiPartnerVectorEnv(8, partner=OpeningPlayer(), seat="random")
    obs, info = env.reset(seed=1)
    obs2, _ = HanabiPartnerVectorEnv(8, partner=OpeningPlayer(), seat="random").reset(seed=1)
    np.testing.assert_array_equal(obs, obs2)
    rng = np.random.default_rng(0)
    scored = 0
    done_seen = False
    ret = np.zeros(8)
    games = 0
    for _ in range(400):
        a = _non_play(info["action_mask"], rng)
        was_done = env._needs_reset.copy()
        old_seeds = env.deal_seeds.copy()
        obs, r, term, trunc, info = env.step(a)
        # the step after a game ended starts a new one: reward 0, not done, a fresh deal
        assert (r[was_done] == 0).all() and not (term | trunc)[was_done].any()
        assert (env.engine.state.moves[was_done] <= 1).all()
        assert (env.deal_seeds[was_done] != old_seeds[was_done]).all()
        done_seen |= bool(was_done.any())
        ret += r
        ended = term | trunc
        if ended.any():  # every game's rewards, the partner's opening move included, sum to its final score
            np.testing.assert_allclose(ret[ended], info["episode_score"][ended])
            scored += int(info["episode_score"][ended].sum())
            ret[ended] = 0.0
            games += int(ended.sum())
    assert done_seen and games > 8 and scored > 0  # some partner openings scored


def test_sad_encoding_illegal_actions_and_render():
    env = HanabiPartnerVectorEnv(2, partner="iggi", seat=0, encoding="sad", render_mode="ansi")
    obs, info = env.reset(seed=0)
    assert obs.shape == (2, 783) and obs.dtype == np.float32 and env.observation_space.contains(obs)
    illegal = np.flatnonzero(info["action_mask"][0] == 0)[0]  # a discard with 8 info tokens
    with pytest.raises(EngineInputError):
        env.step(np.array([illegal, illegal]))
    assert (env.engine.state.moves == 0).all()
    assert len(env.render()) == 2 and "seat 0 on turn" in env.render()[0]
    single = HanabiPartnerEnv("iggi", seat=1)
    single.reset(seed=4)
    assert int(single.engine.state.moves[0]) == 1  # the partner opened
    with pytest.raises(ValueError):
        HanabiPartnerVectorEnv(2, seat=2)


def test_check_env_passes_on_the_default_env_and_samples_are_legal():
    """The defaults raise on an illegal move; ``action_space.sample()`` draws legal moves, so the checker's random
    steps never make one (without that, about one seed in three failed here)."""
    for seed in range(10):
        env = HanabiPartnerEnv()
        env.action_space.seed(seed)
        check_env(env)
    env = HanabiPartnerEnv()
    _, info = env.reset(seed=3)
    legal = set(np.flatnonzero(info["action_mask"]).tolist())
    assert {int(env.action_space.sample()) for _ in range(300)} <= legal
    assert int(env.action_space.sample(mask=np.eye(20, dtype=np.int8)[19])) == 19  # an explicit mask still rules
