"""lookahead.dyna.train: the agents of ``lookahead dyna`` from Python.

Checked: the numbers equal the C++ program's JSON summary for the same
settings; the per-episode arrays agree with the summary (N1 is the first
successful episode, updates grow); threads give the serial numbers; on the
non-slippery 8x8 lake planning brings the optimal policy sooner; bad names
and values raise lookahead.Error naming them; the example prints N1 and N2.
"""

import json
import os
import pathlib
import subprocess
import sys
import threading

import numpy as np
import pytest

import lookahead

ROOT = pathlib.Path(__file__).resolve().parents[2]

if not hasattr(lookahead._lookahead, "dyna_train"):
    pytest.skip("this build has no rl/tabular (LOOKAHEAD_BUILD_RL=OFF)", allow_module_level=True)


def test_the_summary_equals_the_programs(tmp_path):
    cli = os.environ.get("LOOKAHEAD_CLI")
    if not cli:
        pytest.skip("LOOKAHEAD_CLI is not set (ctest sets it)")
    out = tmp_path / "dyna.json"
    subprocess.run([cli, "dyna", "--map", "4x4", "--agent", "dyna", "--planning", "5",
                    "--episodes", "200", "--seeds", "4", "--seed", "7", "--explore", "optimistic",
                    "--quiet", "--json", str(out)], check=True)
    want = json.loads(out.read_text())
    got = lookahead.dyna.train("4x4", agent="dyna", planning=5, episodes=200, seeds=4, seed=7,
                               explore="optimistic")
    for key in ("n1_median", "n2_median", "first_optimal_episode_median",
                "updates_to_optimal_median", "final_success_probability_median",
                "optimal_success_probability", "shortest_path", "total_updates",
                "n1_reached_seeds", "optimal_seeds"):
        assert got[key] == want[key], key


def test_per_episode_arrays_agree_with_the_summary():
    r = lookahead.dyna.train("8x8", agent="dyna", planning=10, episodes=120, seeds=3,
                             explore="optimistic")
    pe = r["per_episode"]
    assert len(pe["seed"]) == 3 * 120
    assert pe["success"].dtype == np.bool_ and pe["updates"].dtype == np.int64
    for i in range(3):
        mine = pe["seed"] == i
        first_goal = int(pe["episode"][mine][pe["success"][mine]][0])
        assert first_goal == r["n1"][i]
        assert np.all(np.diff(pe["updates"][mine]) > 0)
        assert np.all((pe["greedy_success"][mine] >= 0) & (pe["greedy_success"][mine] <= 1))
    assert r["shortest_path"] == 14


def test_planning_finds_the_optimal_policy_sooner():
    q = lookahead.dyna.train("8x8", agent="q", planning=0, episodes=300, seeds=10,
                             explore="optimistic")
    dyna = lookahead.dyna.train("8x8", agent="dyna", planning=10, episodes=300, seeds=10,
                                explore="optimistic")
    assert dyna["first_optimal_episode_median"] < q["first_optimal_episode_median"]


def test_threads_give_the_serial_numbers():
    def run():
        return lookahead.dyna.train("4x4", agent="ps", planning=5, episodes=150, seeds=3,
                                    slippery=True)["per_episode"]["greedy_success"]
    serial = run()
    out = [None, None]

    def work(i):
        out[i] = run()

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert np.array_equal(out[0], serial) and np.array_equal(out[1], serial)


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"agent": "sarsa"}, ["unknown agent 'sarsa'", "dyna-stoch"]),
        ({"explore": "curious"}, ["curious"]),
        ({"shaping": "gold"}, ["gold"]),
        ({"episodes": 0}, ["episodes"]),
        ({"time_limit": "forever"}, ["time_limit", "forever"]),
        ({"time_limit": 0}, ["time_limit = 0"]),
        ({"alpha": 2.0}, ["alpha"]),
    ],
)
def test_bad_settings_name_what_is_wrong(kwargs, words):
    with pytest.raises(lookahead.Error) as e:
        lookahead.dyna.train("4x4", **kwargs)
    for w in words:
        assert w in str(e.value)


def test_agent_names_are_the_programs():
    assert "dyna" in lookahead.dyna.agent_names()
    assert "time-aware" in lookahead.dyna.agent_names()


def test_the_example_prints_n1_and_n2():
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "frozenlake_dyna.py")],
                         env=dict(os.environ), capture_output=True, text=True, check=True).stdout
    assert "n = 10: N1 median 25.5, N2 median 4" in out
    assert "time-aware: final greedy success" in out
