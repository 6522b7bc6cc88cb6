"""The reference trajectories of tests/data/reference, replayed from Python.

Like tests/dynamics in C++: the start state is assigned (lookahead's reset
draws from its own generator, not NumPy's), the recorded actions are
replayed, and every state, reward, flag and observation must be equal bit
for bit (``==`` on doubles, observations as float32).
"""

import numpy as np
import pytest

import lookahead
from conftest import REFERENCE_DIR, read_csv

PENDULUM_FILES = sorted(p.name for p in REFERENCE_DIR.glob("pendulum_*.csv"))
CARTPOLE_FILES = sorted(p.name for p in REFERENCE_DIR.glob("cartpole_*.csv"))
LAKE_TRAJECTORIES = sorted(p.name for p in REFERENCE_DIR.glob("frozenlake_traj_*.csv"))


def test_reference_files_are_found():
    assert len(PENDULUM_FILES) == 7 and len(CARTPOLE_FILES) == 5 and len(LAKE_TRAJECTORIES) == 5


@pytest.mark.parametrize("name", PENDULUM_FILES)
def test_pendulum_replays_bit_for_bit(name):
    rows = read_csv(name)
    action_dtype = np.float32 if "float32action" in name else np.float64
    env = lookahead.make("Pendulum-v1")
    env.reset(seed=0)
    env.unwrapped.state = np.array([rows[0]["theta"], rows[0]["thetadot"]], dtype=np.float64)
    obs = env.unwrapped._get_obs()
    assert obs.tolist() == [np.float32(rows[0][k]) for k in ("obs_cos", "obs_sin", "obs_thdot")]
    for t, row in enumerate(rows[1:], start=1):
        obs, reward, terminated, truncated, info = env.step(np.array([row["action"]], dtype=action_dtype))
        state = env.unwrapped.state
        assert state.dtype == np.float64
        assert state[0] == row["theta"] and state[1] == row["thetadot"], f"{name} step {t}"
        assert reward == row["reward"], f"{name} step {t}"
        assert obs.dtype == np.float32
        assert obs.tolist() == [np.float32(row[k]) for k in ("obs_cos", "obs_sin", "obs_thdot")]
        assert terminated is False and info == {}
        assert truncated is (t == 200)


@pytest.mark.parametrize("name", CARTPOLE_FILES)
def test_cartpole_replays_bit_for_bit(name):
    rows = read_csv(name)
    keys = ("x", "x_dot", "theta", "theta_dot")
    env = lookahead.make("CartPole-v1")
    env.reset(seed=0)
    env.unwrapped.state = [rows[0][k] for k in keys]
    for t, row in enumerate(rows[1:], start=1):
        obs, reward, terminated, truncated, info = env.step(int(row["action"]))
        state = env.unwrapped.state
        assert state.tolist() == [row[k] for k in keys], f"{name} step {t}"
        assert obs.dtype == np.float32 and np.array_equal(obs, state.astype(np.float32))
        assert reward == row["reward"] and isinstance(reward, float)
        assert terminated is bool(row["terminated"]) and truncated is bool(row["truncated"])
        assert info == {}


def _lake_for(name):
    return lookahead.make("FrozenLake-v1", map_name="4x4", is_slippery="_slippery_" in name)


@pytest.mark.parametrize("name", LAKE_TRAJECTORIES)
def test_frozen_lake_replays_with_recorded_draws(name):
    rows = read_csv(name)
    seed = int(name.split("seed")[1].split("_")[0]) if "seed" in name else 0
    env = _lake_for(name)
    obs, info = env.reset(seed=seed)
    assert obs == int(rows[0]["state"]) and info == {"prob": 1}
    env.unwrapped.queue_uniforms([row["uniform"] for row in rows[1:]])
    for t, row in enumerate(rows[1:], start=1):
        obs, reward, terminated, truncated, info = env.step(int(row["action"]))
        assert type(obs) is int and obs == int(row["state"]), f"{name} step {t}"
        assert reward == row["reward"] and info["prob"] == row["prob"]
        assert terminated is bool(row["terminated"]) and truncated is bool(row["truncated"])
        assert env.unwrapped.last_uniform == row["uniform"]


@pytest.mark.parametrize("map_tag", ["4x4", "8x8", "random8_seed42"])
@pytest.mark.parametrize("slippery", [True, False])
def test_frozen_lake_transition_table_matches(map_tag, slippery):
    if map_tag == "random8_seed42":
        desc = (REFERENCE_DIR / "frozenlake_map_random8_p0.8_seed42.txt").read_text().splitlines()
        env = lookahead.make("FrozenLake-v1", desc=desc, is_slippery=slippery)
    else:
        env = lookahead.make("FrozenLake-v1", map_name=map_tag, is_slippery=slippery)
        lines = (REFERENCE_DIR / f"frozenlake_map_{map_tag}.txt").read_text().splitlines()
        assert ["".join(c.decode() for c in row) for row in env.unwrapped.desc] == lines
    rows = read_csv(f"frozenlake_P_{map_tag}_{'slippery' if slippery else 'nonslippery'}.csv")
    flat = [
        (s, a, p, ns, r, t)
        for s, by_action in env.unwrapped.P.items()
        for a, entries in by_action.items()
        for (p, ns, r, t) in entries
    ]
    assert len(flat) == len(rows)
    for got, row in zip(flat, rows):
        s, a, p, ns, r, t = got
        assert (s, a, ns, t) == (int(row["state"]), int(row["action"]), int(row["next_state"]), bool(row["terminated"]))
        assert p == row["prob"] and r == row["reward"]
