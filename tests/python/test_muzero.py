"""lookahead.muzero: MuZero's training and trained agents from Python.

Checked: train with a dict, or with the TOML file it stands for, gives the
log of ``lookahead muzero train`` for the same configuration and seed, bit
for bit, and writes a run directory the program's eval reads (and load
reads the program's); a loaded agent acting in a lookahead.make loop plays
the greedy episodes of the C++ evaluation; two threads train in parallel
to the numbers of one; bad keys, values, observations and checkpoints raise
lookahead.Error / TypeError naming them; the example solves CartPole-v1.
"""

import csv
import json
import math
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import lookahead

ROOT = pathlib.Path(__file__).resolve().parents[2]

if not hasattr(lookahead._lookahead, "muzero_train"):
    pytest.skip("this build has no rl/muzero (LOOKAHEAD_BUILD_RL=OFF)", allow_module_level=True)

# A run of about a second: small networks, few simulations, 400 env steps.
TINY = {
    "network": {"latent_size": 8, "representation_hidden": [16], "dynamics_hidden": [16],
                "prediction_hidden": [16], "value_support": 5, "reward_support": 2},
    "replay": {"unroll_steps": 3, "td_steps": 10},
    "train": {"batch_size": 16, "training_ratio": 0.5, "learning_rate": 3e-3, "shards": 1,
              "threads": 1},
    "agent": {"simulations": 8},
    "budget": {"max_env_steps": 400},
    "eval": {"interval_steps": 200, "episodes": 2},
    "checkpoint": {"interval_episodes": 5},
}

LOG_INTS = ("episode", "env_steps", "training_steps", "length")
LOG_FLOATS = ("return", "temperature", "loss_total", "loss_policy", "loss_value", "loss_reward",
              "eval_mean", "eval_std")


def cli_or_skip():
    cli = os.environ.get("LOOKAHEAD_CLI")
    if not cli:
        pytest.skip("LOOKAHEAD_CLI is not set (ctest sets it)")
    return cli


def read_log_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def same_numbers(a, b):
    """Equal arrays, NaN equal to NaN (no evaluation, no training step)."""
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.array_equal(np.isnan(a), np.isnan(b)) and \
        np.array_equal(a[~np.isnan(a)], b[~np.isnan(b)])


def assert_same_log(want, got):
    for k in LOG_INTS + LOG_FLOATS:
        assert same_numbers(want[k], got[k]), k


def test_the_log_equals_the_programs(tmp_path):
    cli = cli_or_skip()
    config = tmp_path / "tiny.toml"
    config.write_text(lookahead.muzero.to_toml(TINY))
    subprocess.run([cli, "muzero", "train", "--config", str(config), "--seed", "5", "--out",
                    str(tmp_path / "cli"), "--json", str(tmp_path / "cli.json"), "--quiet"],
                   check=True)
    want = read_log_csv(tmp_path / "cli" / "log.csv")
    summary = json.loads((tmp_path / "cli.json").read_text())
    got = lookahead.muzero.train(TINY, seed=5, out=tmp_path / "py")
    assert got["log"]["episode"].dtype == np.int64 and got["log"]["loss_total"].dtype == np.float64
    assert sorted(got["log"]) == sorted(want)  # log.csv's columns
    assert_same_log(want, got["log"])
    for key in ("status", "env_steps", "episodes", "training_steps", "evaluations",
                "solve_threshold", "env_steps_to_solve", "episodes_to_solve"):
        assert got[key] == summary[key], key
    assert got["eval_mean_return"] == summary["eval_mean_return"]
    assert got["env"] == "CartPole-v1" and got["seed"] == 5
    # The run directory is the program's: the same log and run files.
    assert_same_log(want, read_log_csv(tmp_path / "py" / "log.csv"))
    assert (tmp_path / "py" / "run.toml").read_text() == (tmp_path / "cli" / "run.toml").read_text()
    assert (tmp_path / "py" / ".lookahead-run").exists()
    # The file path gives the dict's run.
    from_file = lookahead.muzero.train(config, seed=5)
    assert_same_log(got["log"], from_file["log"])
    # The program evaluates Python's run as it does its own, and load reads both.
    for run in ("cli", "py"):
        subprocess.run([cli, "muzero", "eval", "--checkpoint", str(tmp_path / run), "--episodes", "3",
                        "--json", str(tmp_path / f"eval_{run}.json"), "--quiet"], check=True)
        returns = json.loads((tmp_path / f"eval_{run}.json").read_text())["eval_returns"]
        agent = lookahead.muzero.load(tmp_path / run)
        assert list(agent.evaluate(3)["returns"]) == returns
        assert agent.summary["env_steps"] == summary["env_steps"]
        assert_same_log(want, agent.log)


def test_a_loaded_agent_plays_the_evaluations_episodes_in_a_gym_loop(tmp_path):
    lookahead.muzero.train(TINY, seed=2, out=tmp_path / "run")
    agent = lookahead.muzero.load(tmp_path / "run")
    assert agent.env_id == "CartPole-v1" and agent.search == "mcts" and agent.num_actions == 2
    evaluation = agent.evaluate(3)
    # The evaluation's seeds (trainer.cpp's evaluate): resets and agents from
    # derive_seed(derive_seed(seed, 99), stream, episode).
    base = lookahead._lookahead.muzero_derive_seed(2, 99)
    env = lookahead.make(agent.env_id)
    for j in range(3):
        obs, _ = env.reset(seed=lookahead._lookahead.muzero_derive_seed(base, 0, j))
        agent.reset(lookahead._lookahead.muzero_derive_seed(base, 1, j))
        total, steps, done = 0.0, 0, False
        while not done:
            obs, reward, terminated, truncated, _ = env.step(agent.act(obs))
            total += reward
            steps += 1
            done = terminated or truncated
        assert total == evaluation["returns"][j] and steps == evaluation["lengths"][j]
    d = agent.decide(obs)
    assert d["policy"].shape == (2,) and np.isclose(d["policy"].sum(), 1.0)
    # Another search by name, as muzero eval --search.
    assert lookahead.muzero.load(tmp_path / "run", search="policy").act(obs) in (0, 1)


def test_lake_agent_takes_state_indices(tmp_path):
    config = dict(TINY, budget={"max_env_steps": 150}, eval={"interval_steps": 0})
    lookahead.muzero.train(config, env="frozenlake", seed=1, out=tmp_path / "lake")
    agent = lookahead.muzero.load(tmp_path / "lake")
    assert agent.env_id == "FrozenLake-v1"
    env = lookahead.make("FrozenLake-v1", is_slippery=False)
    obs, _ = env.reset(seed=0)
    assert agent.act(obs) in range(4)
    with pytest.raises(lookahead.Error, match=r"not a state index in \[0, 16\)"):
        agent.act(16)


def test_a_stochastic_model_trains_and_its_agent_searches_chance_nodes(tmp_path):
    # [network] chance_outcomes: Stochastic MuZero on the slippery lake; the
    # agent's search plans through afterstates, and gumbel is refused by name.
    config = dict(TINY, budget={"max_env_steps": 150}, eval={"interval_steps": 0})
    config["network"] = dict(TINY["network"], chance_outcomes=3)
    lookahead.muzero.train(config, env="frozenlake-slippery", seed=1, out=tmp_path / "sto")
    agent = lookahead.muzero.load(tmp_path / "sto", simulations=12)
    decision = agent.decide(0)
    assert decision["action"] in range(4)
    assert math.isfinite(decision["root_value"])
    assert abs(sum(decision["policy"]) - 1.0) < 1e-9
    with pytest.raises(lookahead.Error, match=r"network.chance_outcomes = 3.*agent.search = 'gumbel'"):
        lookahead.muzero.train(dict(config, agent={"search": "gumbel"}), env="frozenlake-slippery")


def test_two_threads_train_in_parallel_to_the_numbers_of_one():
    # Long enough (about 0.3 s each) for the two runs to overlap.
    config = dict(TINY, budget={"max_env_steps": 3000}, eval={"interval_steps": 1000, "episodes": 2})
    alone = lookahead.muzero.train(config, seed=3)
    out = [None, None]

    def work(i):
        out[i] = lookahead.muzero.train(config, seed=3)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in out:
        assert_same_log(alone["log"], r["log"])


def test_bad_configurations_raise_naming_the_key(tmp_path):
    with pytest.raises(lookahead.Error, match=r"unknown key 'train.bach_size'"):
        lookahead.muzero.train({"train": {"bach_size": 16}})
    with pytest.raises(lookahead.Error, match=r"config dict: agent.simulations \(line 2\) = 0 is out of range \[1, 100000\]"):
        lookahead.muzero.train({"agent": {"simulations": 0}})
    with pytest.raises(lookahead.Error, match=r"agent.search .*= 'uct' is not valid \(valid: mcts, gumbel, naive, policy\)"):
        lookahead.muzero.train({"agent": {"search": "uct"}})
    with pytest.raises(lookahead.Error, match=r"train.batch_size .* must be an integer, not a number"):
        lookahead.muzero.train({"train": {"batch_size": 16.5}})
    with pytest.raises(TypeError, match=r"train.batch_size = .* is not a TOML value"):
        lookahead.muzero.train({"train": {"batch_size": object()}})
    with pytest.raises(lookahead.Error, match=r"seed = -1 is out of range \[0, 4294967295\]"):
        lookahead.muzero.train(TINY, seed=-1)
    with pytest.raises(lookahead.Error, match=r"seed = 36893488147419103232 is out of range"):
        lookahead.muzero.train(TINY, seed=2**65)
    with pytest.raises(lookahead.Error, match=r"unknown environment 'pendulum' \(valid: cartpole, cartpole-v0, frozenlake, frozenlake8x8, frozenlake-slippery, frozenlake8x8-slippery\)"):
        lookahead.muzero.train(TINY, env="pendulum")
    with pytest.raises(lookahead.Error, match=r"cannot read"):
        lookahead.muzero.train(tmp_path / "missing.toml")
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("mine")
    with pytest.raises(lookahead.Error, match=r"not a MuZero run directory \(it holds 'notes.txt'"):
        lookahead.muzero.train(TINY, out=mine)
    assert (mine / "notes.txt").read_text() == "mine" and len(list(mine.iterdir())) == 1


def test_bad_observations_and_checkpoints(tmp_path):
    with pytest.raises(lookahead.Error, match=r"no run.toml"):
        lookahead.muzero.load(tmp_path)
    with pytest.raises(lookahead.Error, match=r"no run.toml"):
        lookahead.muzero.load(tmp_path / "missing")
    lookahead.muzero.train(dict(TINY, budget={"max_env_steps": 60}, eval={"interval_steps": 0}),
                           seed=1, out=tmp_path / "run")
    agent = lookahead.muzero.load(tmp_path / "run")
    with pytest.raises(lookahead.Error, match=r"observation has shape \(3,\), expected \(4,\)"):
        agent.act(np.zeros(3))
    with pytest.raises(lookahead.Error, match=r"observation\[1\] = nan is not finite"):
        agent.act(np.array([0.0, np.nan, 0.0, 0.0]))
    with pytest.raises(TypeError, match=r"observation must hold real numbers, got dtype <U4"):
        agent.act("left")
    with pytest.raises(lookahead.Error, match=r"temperature = -1 must be >= 0"):
        agent.act(np.zeros(4), temperature=-1)
    with pytest.raises(lookahead.Error, match=r"search 'uct' is not|'uct'"):
        lookahead.muzero.load(tmp_path / "run", search="uct")
    with pytest.raises(lookahead.Error, match=r"runs no simulations"):
        lookahead.muzero.load(tmp_path / "run", search="policy", simulations=5)
    (tmp_path / "run" / "checkpoint.bin").unlink()
    with pytest.raises(lookahead.Error, match=r"no checkpoint.bin"):
        lookahead.muzero.load(tmp_path / "run")
    # A checkpoint cut short is named, not loaded.
    lookahead.muzero.train(dict(TINY, budget={"max_env_steps": 60}, eval={"interval_steps": 0}),
                           seed=1, out=tmp_path / "cut")
    data = (tmp_path / "cut" / "checkpoint.bin").read_bytes()
    (tmp_path / "cut" / "checkpoint.bin").write_bytes(data[: len(data) // 2])
    with pytest.raises(lookahead.Error, match=r"checkpoint"):
        lookahead.muzero.load(tmp_path / "cut")


def test_the_example_solves_cartpole():
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "cartpole_muzero.py")],
                         check=True, capture_output=True, text=True).stdout
    assert "solved after" in out
    steps = int(out.split("greedy episode: ")[1].split()[0])
    assert steps >= 475


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signals reach only the main thread")
def test_ctrl_c_stops_training(tmp_path):
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    start = time.monotonic()
    with pytest.raises(KeyboardInterrupt):
        # Minutes uninterrupted.
        lookahead.muzero.train(dict(TINY, budget={"max_env_steps": 1000000}), out=tmp_path / "run")
    timer.join()
    assert time.monotonic() - start < 3.0
    # The run directory holds only whole files: its last checkpoint, if any, loads.
    assert not [p for p in (tmp_path / "run").iterdir() if ".tmp." in p.name]
    if (tmp_path / "run" / "checkpoint.bin").exists():
        assert lookahead.muzero.load(tmp_path / "run").summary["episodes"] > 0


def test_resume_continues_the_run_exactly(tmp_path):
    whole = lookahead.muzero.train(TINY, seed=4)
    lookahead.muzero.train(dict(TINY, budget={"max_env_steps": 200}), seed=4, out=tmp_path / "run")
    resumed = lookahead.muzero.train(TINY, seed=4, out=tmp_path / "run", resume=True)
    assert_same_log(whole["log"], resumed["log"])
    with pytest.raises(lookahead.Error, match=r"already holds a checkpoint: pass resume=True"):
        lookahead.muzero.train(TINY, seed=4, out=tmp_path / "run")
    with pytest.raises(lookahead.Error, match=r"resume: no checkpoint in"):
        lookahead.muzero.train(TINY, seed=4, out=tmp_path / "new", resume=True)
    assert not (tmp_path / "new").exists()  # nothing written before the refusal


def test_full_reanalyse_and_the_kept_network_reach_the_summary(tmp_path):
    # Full reanalyse searches floor(rate * env steps) stored positions; with
    # keep_best (the default) the kept network gets a final evaluation, and a
    # loaded run acts with it (the program's muzero eval scores the same
    # episodes); keep_best = false deploys the last one and scores nothing.
    config = {**TINY, "replay": {**TINY["replay"], "reanalyse_search_rate": 0.5,
                                 "reanalyse_simulations": 4}}
    s = lookahead.muzero.train(config, seed=2, out=tmp_path / "run")
    assert s["reanalysed_searches"] == math.floor(0.5 * s["env_steps"])
    assert math.isfinite(s["final_eval_mean_return"])
    assert 0 < s["kept_at_env_steps"] <= s["env_steps"]
    plain = lookahead.muzero.train({**TINY, "eval": {**TINY["eval"], "keep_best": False}}, seed=2)
    assert math.isnan(plain["final_eval_mean_return"]) and plain["kept_at_env_steps"] is None
    with pytest.raises(lookahead.Error, match="reanalyse_search_rate"):
        lookahead.muzero.train({**TINY, "replay": {"reanalyse_search_rate": 100}}, seed=2)
    cli = os.environ.get("LOOKAHEAD_CLI")
    if cli:
        out = subprocess.run([cli, "muzero", "eval", "--checkpoint", str(tmp_path / "run"),
                              "--episodes", "3", "--json", str(tmp_path / "eval.json")],
                             capture_output=True, text=True)
        assert out.returncode == 0, out.stderr
        want = json.loads((tmp_path / "eval.json").read_text())["eval_mean_return"]
        got = lookahead.muzero.load(tmp_path / "run").evaluate(3)
        assert got["mean_return"] == want
