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


# --- The Q table of a trained agent and the exact oracles on their own.

def test_the_q_table_is_a_view_onto_the_agent_and_outlives_the_run():
    r = lookahead.dyna.train("4x4", agent="dyna", planning=5, episodes=60, seeds=2,
                             explore="optimistic")
    agents = r["agents"]
    assert [a.seed for a in agents] == [0, 1] and agents[0].name == "dyna"
    q = agents[0].q
    assert q.shape == (16, 4) and q.dtype == np.float64
    assert not q.flags.writeable and not q.flags.owndata  # a view, not a copy
    assert q.base is agents[0]  # the view keeps the agent alive
    assert np.shares_memory(q, agents[0].q)  # every access views the same table
    assert not np.array_equal(agents[0].q, agents[1].q)  # one table per seed
    with pytest.raises(ValueError):
        q[0, 0] = 1.0
    kept = q.copy()
    del r, agents
    import gc
    gc.collect()
    np.testing.assert_array_equal(q, kept)  # still valid after the run is gone
    assert np.array_equal(np.argmax(kept, axis=1), np.argmax(q, axis=1))


def test_the_greedy_policy_of_the_q_table_gives_train_s_greedy_success():
    for slippery, map_name, limit in ((True, "4x4", 100), (False, "8x8", 200)):
        r = lookahead.dyna.train(map_name, agent="dyna-stoch-expected", planning=5, episodes=80,
                                 seeds=3, slippery=slippery, explore="optimistic")
        pe = r["per_episode"]
        for agent in r["agents"]:
            policy = np.argmax(agent.q, axis=1)  # numpy's ties: the lowest index, as C++'s
            np.testing.assert_array_equal(policy, agent.greedy_policy)
            want = pe["greedy_success"][(pe["seed"] == agent.seed) & (pe["episode"] == 80)][0]
            got = lookahead.dyna.success_probability(policy, map_name, slippery=slippery,
                                                     horizon=limit)
            assert got == want
            assert agent.horizon == limit


def test_the_time_aware_agent_s_policy_per_steps_left_gives_its_greedy_success():
    r = lookahead.dyna.train("4x4", agent="time-aware", episodes=40, seeds=2, slippery=True)
    pe = r["per_episode"]
    for agent in r["agents"]:
        policy = agent.greedy_policy
        assert policy.shape == (101, 16) and policy.dtype == np.int64
        assert np.all(policy[0] == -1) and np.all((policy[1:] >= 0) & (policy[1:] < 4))
        want = pe["greedy_success"][(pe["seed"] == agent.seed) & (pe["episode"] == 40)][0]
        got = lookahead.dyna.success_probability(policy, "4x4", slippery=True, horizon=100)
        assert got == pytest.approx(want, abs=1e-15)
        # Its Q is the plan's with all 100 steps left: its argmax is the first step's policy.
        np.testing.assert_array_equal(np.argmax(agent.q, axis=1), policy[100])


def test_value_iteration_gives_the_optimum_lookahead_dyna_reports():
    vi = lookahead.dyna.value_iteration("8x8", slippery=True, horizon=200)
    assert round(vi["success_probability"], 6) == 0.913220
    assert vi["success_probability"] == pytest.approx(vi["optimal_success_probability"], abs=1e-12)
    assert vi["values"].shape == (201, 64) and vi["policy"].shape == (201, 64)
    assert vi["values"][200, 0] == pytest.approx(vi["success_probability"], abs=1e-12)
    assert np.all(vi["values"][0] == 0) and np.all(vi["policy"][0] == -1)
    assert np.all(np.diff(vi["values"][:, 0]) >= 0)  # more steps left never hurt
    small = lookahead.dyna.value_iteration("4x4", slippery=True, horizon=100)
    assert round(small["success_probability"], 6) == 0.744190
    # Feeding the policy back to the evaluator gives the same number.
    assert lookahead.dyna.success_probability(small["policy"], "4x4", slippery=True,
                                              horizon=100) == small["success_probability"]
    # With fewer steps left the same table is the optimum within them.
    h50 = lookahead.dyna.value_iteration("4x4", slippery=True, horizon=50)
    assert lookahead.dyna.success_probability(small["policy"], "4x4", slippery=True,
                                              horizon=50) == pytest.approx(
        h50["success_probability"], abs=1e-12)
    # Without a limit: the fixed point; its greedy policy reaches the goal almost surely on 4x4.
    inf = lookahead.dyna.value_iteration("4x4", slippery=True)
    assert inf["converged"] and inf["horizon"] is None
    assert inf["values"].shape == (16,) and inf["q"].shape == (16, 4)
    assert inf["success_probability"] == pytest.approx(inf["values"][0], abs=1e-9)
    assert inf["success_probability"] > small["success_probability"]
    np.testing.assert_array_equal(inf["policy"], np.argmax(inf["q"], axis=1))
    # Discounting prefers sooner successes: the values shrink.
    disc = lookahead.dyna.value_iteration("4x4", slippery=True, gamma=0.9)
    assert np.all(disc["values"] <= inf["values"] + 1e-12) and disc["values"][0] < inf["values"][0]


def test_the_oracles_equal_the_programs_optimum(tmp_path):
    cli = os.environ.get("LOOKAHEAD_CLI")
    if not cli:
        pytest.skip("LOOKAHEAD_CLI is not set (ctest sets it)")
    out = tmp_path / "dyna.json"
    subprocess.run([cli, "dyna", "--map", "8x8", "--slippery", "--agent", "q", "--episodes", "2",
                    "--seeds", "1", "--quiet", "--json", str(out)], check=True)
    want = json.loads(out.read_text())["optimal_success_probability"]
    vi = lookahead.dyna.value_iteration("8x8", slippery=True, horizon=200)
    assert vi["optimal_success_probability"] == want


def test_a_map_by_its_rows_and_the_deterministic_shortest_path():
    rows = lookahead._lookahead.frozen_lake_map("4x4")
    by_rows = lookahead.dyna.value_iteration(rows, slippery=True, horizon=100)
    by_name = lookahead.dyna.value_iteration("4x4", slippery=True, horizon=100)
    assert by_rows["success_probability"] == by_name["success_probability"]
    # Not slippery: success within the shortest path (6 steps on 4x4), none within 5.
    assert lookahead.dyna.value_iteration("4x4", horizon=6)["success_probability"] == 1.0
    assert lookahead.dyna.value_iteration("4x4", horizon=5)["success_probability"] == 0.0
    maze = lookahead.dyna.value_iteration(maze="dyna-maze", gamma=0.95)
    assert maze["converged"] and maze["success_probability"] == 1.0


def test_bad_policies_and_oracle_arguments_raise():
    with pytest.raises(lookahead.Error,
                       match=r"policy has 15 actions, expected one per state \(16\)"):
        lookahead.dyna.success_probability(np.zeros(15, dtype=int), "4x4")
    with pytest.raises(lookahead.Error, match=r"policy\[3\] = 4 is not an action in \[0, 4\)"):
        lookahead.dyna.success_probability(np.array([0, 0, 0, 4] + [0] * 12), "4x4")
    with pytest.raises(lookahead.Error, match=r"policy\[2\] = -1 is not an action"):
        lookahead.dyna.success_probability([0, 0, -1] + [0] * 13, "4x4")
    with pytest.raises(TypeError, match="integer actions"):
        lookahead.dyna.success_probability(np.zeros(16), "4x4")
    with pytest.raises(lookahead.Error, match="needs a horizon"):
        lookahead.dyna.success_probability(np.zeros((5, 16), dtype=int), "4x4")
    with pytest.raises(lookahead.Error, match="rows for at most 4 steps left"):
        lookahead.dyna.success_probability(np.zeros((5, 16), dtype=int), "4x4", horizon=5)
    with pytest.raises(lookahead.Error, match="horizon = -1"):
        lookahead.dyna.value_iteration("4x4", horizon=-1)
    with pytest.raises(lookahead.Error, match="gamma"):
        lookahead.dyna.value_iteration("4x4", gamma=1.5)
    with pytest.raises(lookahead.Error, match="nope.txt"):
        lookahead.dyna.value_iteration("nope.txt")
    with pytest.raises(lookahead.Error, match="unknown maze|valid"):
        lookahead.dyna.value_iteration(maze="no-such-maze")
