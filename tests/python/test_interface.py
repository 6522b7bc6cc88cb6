"""Gymnasium-interface conformance, written from Gymnasium's documented API
(gymnasium itself is not needed): signatures, dtypes, spaces, seeding,
truncation at the registered limit, contains(obs) after every step."""

import inspect

import numpy as np
import pytest

import lookahead
from lookahead.spaces import Box, Discrete

IDS = ["Pendulum-v1", "CartPole-v1", "CartPole-v0", "FrozenLake-v1", "FrozenLake8x8-v1"]
LIMITS = {"Pendulum-v1": 200, "CartPole-v1": 500, "CartPole-v0": 200, "FrozenLake-v1": 100, "FrozenLake8x8-v1": 200}


def test_registry_lists_the_ids():
    assert list(lookahead.registry) == IDS


@pytest.mark.parametrize("id", IDS)
def test_signatures_and_attributes(id):
    env = lookahead.make(id)
    params = inspect.signature(env.reset).parameters
    assert list(params) == ["seed", "options"]
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY and p.default is None for p in params.values())
    assert list(inspect.signature(env.step).parameters) == ["action"]
    assert env.unwrapped is env.unwrapped.unwrapped
    assert env.spec.id == id and env.spec.max_episode_steps == LIMITS[id]
    assert lookahead.spec(id).max_episode_steps == LIMITS[id]
    assert env.render_mode is None and "render_fps" in env.metadata
    with env as same:
        assert same is env


@pytest.mark.parametrize("id", IDS)
def test_reset_and_step_types(id):
    env = lookahead.make(id)
    obs, info = env.reset(seed=3)
    assert isinstance(info, dict)
    assert env.observation_space.contains(obs)
    out = env.step(env.action_space.sample())
    assert isinstance(out, tuple) and len(out) == 5
    obs, reward, terminated, truncated, info = out
    assert type(reward) is float and type(terminated) is bool and type(truncated) is bool
    assert isinstance(info, dict)
    if isinstance(env.observation_space, Box):
        assert isinstance(obs, np.ndarray) and obs.dtype == np.float32 and obs.shape == env.observation_space.shape
    else:
        assert type(obs) is int
    if id.startswith("FrozenLake"):
        assert set(info) == {"prob"}


def test_spaces_match_gymnasium():
    p = lookahead.make("Pendulum-v1")
    assert p.action_space == Box(-2.0, 2.0, (1,), np.float32)
    assert p.action_space.dtype == np.float32 and p.action_space.shape == (1,)
    assert p.observation_space.low.tolist() == [-1, -1, -8] and p.observation_space.high.tolist() == [1, 1, 8]
    assert p.observation_space.dtype == np.float32
    c = lookahead.make("CartPole-v1")
    assert c.action_space == Discrete(2) and c.action_space.n == 2 and c.action_space.dtype == np.int64
    high = c.observation_space.high
    assert high.dtype == np.float32 and high[0] == np.float32(4.8) and high[1] == np.finfo(np.float32).max
    assert high[2] == np.float32(2 * 12 * 2 * np.pi / 360)
    lake = lookahead.make("FrozenLake8x8-v1")
    assert lake.observation_space == Discrete(64) and lake.action_space == Discrete(4)
    assert repr(lake.action_space) == "Discrete(4)"


def test_space_sample_contains_and_seed():
    d = Discrete(4, seed=7)
    draws = [d.sample() for _ in range(20)]
    assert all(type(x) is np.int64 and d.contains(x) for x in draws)
    assert d.seed(7) == [7] and [d.sample() for _ in range(20)] == draws
    assert not d.contains(4) and not d.contains(1.0) and not d.contains(-1) and 2 in d
    assert d.contains(np.array(3)) and not d.contains(np.array([3]))
    b = Box(-2.0, 2.0, (1,), np.float32, seed=1)
    x = b.sample()
    assert x.dtype == np.float32 and x.shape == (1,) and b.contains(x)
    b.seed(1)
    assert np.array_equal(b.sample(), x)
    assert not b.contains(np.array([2.5], dtype=np.float32))
    assert not b.contains(np.array([0.0, 0.0], dtype=np.float32))
    assert not b.contains(np.array([0.0]))  # float64 does not cast safely to float32, as in Gymnasium
    assert b.contains([1.0])


@pytest.mark.parametrize("id", IDS)
def test_reset_seed_is_deterministic(id):
    a, b = lookahead.make(id), lookahead.make(id)
    a.action_space.seed(5)
    b.action_space.seed(5)
    for seed in (0, 1, 12345):
        oa, _ = a.reset(seed=seed)
        ob, _ = b.reset(seed=seed)
        assert np.array_equal(oa, ob)
        for _ in range(30):
            ra = a.step(a.action_space.sample())
            rb = b.step(b.action_space.sample())
            assert np.array_equal(ra[0], rb[0]) and ra[1:4] == rb[1:4]
            if ra[2] or ra[3]:
                break
    # seed=None continues from the last seed's generator, reproducibly.
    a.reset(seed=9)
    b.reset(seed=9)
    assert np.array_equal(a.reset()[0], b.reset()[0])


def test_different_seeds_give_different_starts():
    env = lookahead.make("Pendulum-v1")
    assert not np.array_equal(env.reset(seed=0)[0], env.reset(seed=1)[0])


@pytest.mark.parametrize("id", IDS)
def test_truncated_at_the_registered_limit_and_contains_after_every_step(id):
    kwargs = {"is_slippery": False} if id.startswith("FrozenLake") else {}
    env = lookahead.make(id, **kwargs)
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs)
    steps = 0
    while True:
        if id.startswith("CartPole"):  # a balancing policy, so the pole lasts to the limit
            s = env.unwrapped.state
            action = int(s[2] + 0.5 * s[3] > 0)
        elif id.startswith("FrozenLake"):
            action = 0  # LEFT from the start: stays in place
        else:
            action = env.action_space.sample()
        obs, reward, terminated, truncated, info = env.step(action)
        steps += 1
        assert env.observation_space.contains(obs), f"{id} step {steps}: {obs}"
        assert env.elapsed_steps == steps
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == LIMITS[id]


def test_max_episode_steps_overrides_the_limit():
    env = lookahead.make("Pendulum-v1", max_episode_steps=3)
    assert env.spec.max_episode_steps == 3
    env.reset(seed=0)
    flags = [env.step(np.zeros(1, np.float32))[3] for _ in range(3)]
    assert flags == [False, False, True]


def test_homework_state_setter_and_kwargs():
    env = lookahead.make("Pendulum-v1", g=9.81, render_mode="rgb_array")
    assert env.unwrapped.g == 9.81 and env.spec.kwargs["g"] == 9.81
    env.reset(seed=0)
    env.unwrapped.state = [np.pi, 1]
    assert env.unwrapped.state.tolist() == [np.pi, 1.0]
    obs, reward, *_ = env.step(np.array([0.0]))
    assert reward == -(np.pi**2 + 0.1)  # angle_normalize(pi) = -pi, thetadot 1
    env.reset(seed=123, options={"x_init": np.pi / 2, "y_init": 0.5})
    theta, thetadot = env.unwrapped.state
    assert abs(theta) <= np.pi / 2 and abs(thetadot) <= 0.5


def test_frozen_lake_kwargs_like_gymnasium():
    env = lookahead.make("FrozenLake-v1", desc=["SFF", "FHF", "FFG"], is_slippery=False)
    assert env.observation_space.n == 9 and env.unwrapped.desc.shape == (3, 3)
    env.reset(seed=0)
    total = 0.0
    for a in (2, 2, 1, 1):  # right, right, down, down
        _, r, terminated, _, info = env.step(a)
        total += r
        assert info["prob"] == 1.0
    assert total == 1.0 and terminated and env.unwrapped.s == 8
    big = lookahead.make("FrozenLake-v1", map_name="8x8")
    assert big.spec.max_episode_steps == 100 and big.observation_space.n == 64  # Gymnasium's limit for v1
    assert lookahead.make("FrozenLake-v1", map_name=None, desc=None).observation_space.n == 64  # random 8x8
    slippery = lookahead.make("FrozenLake-v1")
    slippery.reset(seed=0)
    assert slippery.step(0)[4]["prob"] == pytest.approx(1 / 3)
    schedule = lookahead.make("FrozenLake-v1", is_slippery=False, reward_schedule=(2, -1, 0))
    schedule.reset(seed=0)
    assert schedule.step(2)[1] == 0.0 and schedule.step(1)[1] == -1.0  # 0 -> 1 -> 5 (a hole)


def test_cartpole_sutton_barto_and_v0():
    env = lookahead.make("CartPole-v0", sutton_barto_reward=True)
    env.reset(seed=0)
    assert env.step(1)[1] == 0.0
    assert env.spec.reward_threshold == 195.0


def test_frozen_lake_ansi_render():
    env = lookahead.make("FrozenLake-v1", render_mode="ansi")
    env.reset(seed=0)
    assert env.render().splitlines()[0] == "[S] F  F  F "


def test_gymnasium_registration():
    gymnasium = pytest.importorskip("gymnasium")
    lookahead.gym.register()
    env = gymnasium.make("lookahead/Pendulum-v1")
    obs, _ = env.reset(seed=0)
    assert env.observation_space.contains(obs) and env.spec.max_episode_steps == 200
    env.unwrapped.state = [np.pi, 1]
    assert env.step(np.array([0.0], dtype=np.float32))[1] == -(np.pi**2 + 0.1)
