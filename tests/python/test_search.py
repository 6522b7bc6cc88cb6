"""lookahead.search: tree search over the true simulator from Python.

Checked: a Python loop of search / step / advance on a lookahead.make env
plays the episodes of ``lookahead search --json`` number for number (every
algorithm on CartPole-v1, pUCT with a kept tree, the slippery lake, the
pendulum with a value file); one search leaves the env as it was and
repeats itself for a seed; its statistics are consistent; bad names,
values and types raise lookahead.Error / TypeError naming them.
"""

import json
import os
import signal
import subprocess
import threading
import time

import numpy as np
import pytest

import lookahead

if not hasattr(lookahead._lookahead, "Searcher"):
    pytest.skip("this build has no rl/search (LOOKAHEAD_BUILD_RL=OFF)", allow_module_level=True)


def cli_or_skip():
    cli = os.environ.get("LOOKAHEAD_CLI")
    if not cli:
        pytest.skip("LOOKAHEAD_CLI is not set (ctest sets it)")
    return cli


def run_cli_search(tmp_path, args):
    out = tmp_path / "search.json"
    subprocess.run([cli_or_skip(), "search", *args, "--quiet", "--json", str(out)], check=True)
    return json.loads(out.read_text())


def python_episodes(env, episodes, seed, max_steps, init=None, **settings):
    # One Searcher for all episodes, as the program keeps one searcher and model.
    searcher = lookahead.search.Searcher(seed=seed, **settings)
    return [lookahead.search.episode(env, seed=seed + e, max_steps=max_steps, init=init,
                                     searcher=searcher) for e in range(episodes)]


def assert_same_episodes(want, got):
    assert len(want["episodes"]) == len(got)
    for w, g in zip(want["episodes"], got):
        assert g["steps"] == w["steps"]
        assert g["return"] == w["return"]
        assert g["terminated"] == w["terminated"]
        assert g["truncated"] == w["truncated"]
        assert g["mean_root_value"] == w["mean_root_value"]  # bit for bit
        assert g["max_depth"] == w["max_depth"]


@pytest.mark.parametrize("algorithm, extra, settings", [
    ("uct", ["--exploration", "20"], {"exploration": 20.0}),
    ("puct", [], {}),
    ("puct", ["--reuse-tree", "--c1", "2.5"], {"reuse_tree": True, "c1": 2.5}),
    ("gumbel", ["--discount", "0.99"], {"discount": 0.99}),
    ("depth", ["--depth", "2"], {"depth": 2}),
    ("naive", ["--depth", "3", "--rollouts-per-leaf", "2"], {"depth": 3, "rollouts_per_leaf": 2}),
    ("prior", [], {}),
])
def test_cartpole_episodes_equal_the_programs(tmp_path, algorithm, extra, settings):
    want = run_cli_search(tmp_path, ["--env", "cartpole", "--algorithm", algorithm,
                                     "--simulations", "24", "--rollout-depth", "15",
                                     "--episodes", "2", "--max-steps", "40", "--seed", "3", *extra])
    env = lookahead.make("CartPole-v1")
    got = python_episodes(env, 2, 3, 40, algorithm=algorithm, simulations=24, rollout_depth=15,
                          **settings)
    assert_same_episodes(want, got)


def test_slippery_lake_episodes_equal_the_programs(tmp_path):
    want = run_cli_search(tmp_path, ["--env", "frozenlake", "--map", "4x4", "--slippery",
                                     "--algorithm", "uct", "--simulations", "50",
                                     "--episodes", "3", "--seed", "11", "--max-steps", "100"])
    env = lookahead.make("FrozenLake-v1", is_slippery=True)
    got = python_episodes(env, 3, 11, 100, algorithm="uct", simulations=50)
    assert_same_episodes(want, got)


def test_pendulum_with_a_value_file_equals_the_program(tmp_path):
    cli = cli_or_skip()
    value = tmp_path / "value.txt"
    subprocess.run([cli, "value-fit", "--grid", "4x3", "--horizon", "40", "--fourier", "2",
                    "--degree", "2", "--out", str(value)], check=True, capture_output=True)
    want = run_cli_search(tmp_path, ["--env", "pendulum", "--value", str(value), "--torques", "7",
                                     "--simulations", "20", "--episodes", "1", "--max-steps", "30",
                                     "--init", "3.141592653589793,0"])
    env = lookahead.make("Pendulum-v1", max_episode_steps=30)
    got = python_episodes(env, 1, 0, 30, init=[np.pi, 0.0], value=value, torques=7, simulations=20)
    assert_same_episodes(want, got)
    # One search: the torque is one of the set's.
    env.reset(seed=0)
    r = lookahead.search.search(env, simulations=20, value=value, torques=7)
    assert np.isclose(np.linspace(-2, 2, 7), r["torque"]).any()
    assert len(r["visit_counts"]) == 7


def test_one_search_leaves_the_env_and_repeats_for_a_seed():
    env = lookahead.make("CartPole-v1")
    env.reset(seed=5)
    state = env.unwrapped.state
    a = lookahead.search.search(env, algorithm="uct", simulations=200, seed=9, exploration=20)
    b = lookahead.search.search(env, algorithm="uct", simulations=200, seed=9, exploration=20)
    assert np.array_equal(env.unwrapped.state, state) and env.elapsed_steps == 0
    for key in ("visit_counts", "values", "policy", "prior"):
        assert np.array_equal(a[key], b[key]), key
    assert a["action"] == b["action"] and a["root_value"] == b["root_value"]
    assert a["visit_counts"].dtype == np.int64 and a["values"].dtype == np.float64
    # UCT: every simulation passes through one root child.
    assert a["visit_counts"].sum() == 200 == a["simulations"]
    assert a["action"] == int(np.argmax(a["visit_counts"]))
    assert np.isclose(a["policy"].sum(), 1.0)
    c = lookahead.search.search(env, algorithm="puct", simulations=64, seed=9)
    assert c["visit_counts"].sum() == 64 == c["simulations"]
    assert c["nodes"] >= 2 and c["max_depth"] >= 1


def test_lake_search_finds_the_way_out_of_a_corner():
    env = lookahead.make("FrozenLake-v1", is_slippery=False)
    env.reset(seed=0)
    env.unwrapped.state = 14  # next to the goal at 15
    # Discounted, the goal now beats the rollouts' later successes (undiscounted,
    # every move that can still reach the goal ties at 1).
    r = lookahead.search.search(env, algorithm="depth", depth=1, seed=0, discount=0.99)
    assert r["action"] == 2  # right
    assert r["values"][2] == 1.0
    assert max(r["values"][a] for a in (0, 1, 3)) < 1.0


def test_two_threads_search_in_parallel():
    def work(out, i):
        env = lookahead.make("CartPole-v1")
        out[i] = lookahead.search.episode(env, seed=1, max_steps=30, algorithm="uct",
                                          simulations=40, exploration=20)
    out = [None, None]
    threads = [threading.Thread(target=work, args=(out, i)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    alone = lookahead.search.episode(lookahead.make("CartPole-v1"), seed=1, max_steps=30,
                                     algorithm="uct", simulations=40, exploration=20)
    for r in out:
        assert np.array_equal(r["actions"], alone["actions"]) and r["return"] == alone["return"]


def test_bad_names_values_and_types():
    env = lookahead.make("CartPole-v1")
    env.reset(seed=0)
    with pytest.raises(lookahead.Error, match=r"search algorithm 'mcts' is not one of uct, puct, gumbel"):
        lookahead.search.search(env, algorithm="mcts")
    with pytest.raises(lookahead.Error, match=r"simulations = 0 is out of range \[1, 1000000\]"):
        lookahead.search.search(env, simulations=0)
    with pytest.raises(lookahead.Error, match=r"discount = 1.5 is out of range"):
        lookahead.search.Searcher(discount=1.5)
    with pytest.raises(lookahead.Error, match=r"rollout_depth = -1 is out of range"):
        lookahead.search.Searcher(rollout_depth=-1)
    with pytest.raises(TypeError, match=r"simulations must be an integer, got float"):
        lookahead.search.search(env, simulations=10.0)
    with pytest.raises(TypeError, match=r"env must be a lookahead env"):
        lookahead.search.search("CartPole-v1")
    with pytest.raises(lookahead.Error, match=r"Pendulum-v1: tree search needs a discrete action set"):
        lookahead.search.search(lookahead.make("Pendulum-v1"))
    with pytest.raises(lookahead.Error, match=r"cannot|no such|value"):
        lookahead.search.Searcher(value="/nonexistent/value.txt")
    searcher = lookahead.search.Searcher()
    searcher.search(env)
    lake = lookahead.make("FrozenLake-v1")
    lake.reset(seed=0)
    with pytest.raises(lookahead.Error, match=r"searches CartPole-v1, not FrozenLake-v1"):
        searcher.search(lake)
    assert lookahead.search.algorithm_names() == ["uct", "puct", "gumbel", "depth", "prior"]
    assert lookahead.search.Searcher("naive").algorithm == "depth"


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signals reach only the main thread")
def test_ctrl_c_stops_a_long_search():
    env = lookahead.make("CartPole-v1")
    env.reset(seed=0)
    # About a minute uninterrupted: a million simulations with 100-step rollouts.
    timer = threading.Timer(0.3, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        lookahead.search.search(env, algorithm="uct", simulations=1000000, rollout_depth=100)
    timer.join()
    assert time.monotonic() - start < 3.0
    # Nothing is left tripped.
    assert lookahead.search.search(env, simulations=10)["simulations"] == 10


def test_one_searcher_is_one_threads():
    # A second thread's call while a search runs is refused, not raced.
    env = lookahead.make("CartPole-v1")
    env.reset(seed=0)
    searcher = lookahead.search.Searcher("uct", simulations=100000, rollout_depth=100)
    errors = []

    def other():
        time.sleep(0.05)
        try:
            searcher.search(lookahead.make("CartPole-v1"))
        except lookahead.Error as e:
            errors.append(str(e))

    t = threading.Thread(target=other)
    t.start()
    searcher.search(env)
    t.join()
    assert errors == ["search: this Searcher is searching in another thread (make one per thread)"]


def test_out_of_range_integers_name_the_argument():
    with pytest.raises(lookahead.Error, match=r"search: seed = -1 is out of range \[0, 4294967295\]"):
        lookahead.search.Searcher(seed=-1)
    with pytest.raises(lookahead.Error, match=r"search: seed = 4294967296 is out of range"):
        lookahead.search.Searcher(seed=2**32)
    with pytest.raises(lookahead.Error, match=r"search: simulations = 1180591620717411303424 is out of range"):
        lookahead.search.Searcher(simulations=2**70)
    with pytest.raises(lookahead.Error, match=r"search: torques = 1 is out of range \[2, 1000\]"):
        lookahead.search.Searcher(torques=1)
