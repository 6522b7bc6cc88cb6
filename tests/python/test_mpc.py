"""lookahead.mpc.PendulumMpc: the pendulum MPC of ``lookahead mpc`` from Python.

Checked: the homework's setting gives mpc.pytorch's -373.56 exactly as the
C++ program does; act() in a Gymnasium loop gives the same episode; threads
give the same numbers as a serial run; bad input raises lookahead.Error
naming the argument; the example script prints the homework's number.
"""

import os
import pathlib
import subprocess
import sys
import threading

import numpy as np
import pytest

import lookahead

ROOT = pathlib.Path(__file__).resolve().parents[2]


def homework():
    return lookahead.mpc.PendulumMpc(solver="ilqr", horizon=10, iterations=5, eps=1e-2)


def test_the_homework_setting_gives_mpc_pytorchs_reward():
    episode = homework().run([np.pi, 1.0], 500)
    # lookahead mpc --init 3.141592653589793,1 --steps 500 --lqr-iter 5 --horizon 10 --eps 0.01
    assert round(episode["total_reward"], 2) == -373.56
    assert episode["states"].shape == (501, 2)
    for key in ("actions", "rewards", "solve_seconds", "iterations"):
        assert episode[key].shape == (500,)
    assert episode["iterations"].dtype == np.int64
    assert np.all(np.abs(episode["actions"]) <= 2.0)
    assert episode["rewards"].sum() == pytest.approx(episode["total_reward"], abs=1e-9)
    angle = (episode["states"][-50:, 0] + np.pi) % (2 * np.pi) - np.pi
    assert np.all(np.abs(angle) < 0.1)  # held upright at the end


def test_act_in_a_gymnasium_loop_gives_the_same_episode():
    c = homework()
    episode = c.run([np.pi, 1.0], 200)
    env = lookahead.make("Pendulum-v1")
    env.reset(seed=0)
    env.unwrapped.state = np.array([np.pi, 1.0])
    c.reset()
    total = 0.0
    for k in range(200):
        torque = c.act(env.unwrapped.state)
        assert torque == pytest.approx(episode["actions"][k], abs=1e-4)
        _, reward, _, _, _ = env.step(np.array([torque], dtype=np.float32))
        total += reward
    # Gymnasium's step takes float32 actions; the difference stays tiny.
    assert total == pytest.approx(episode["total_reward"], abs=1e-3)


def test_threads_give_the_serial_numbers():
    serial = [homework().run([np.pi, 0.5 * i], 300)["total_reward"] for i in range(4)]
    out = [None] * 4

    def work(i):
        out[i] = homework().run([np.pi, 0.5 * i], 300)["total_reward"]

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == serial


def test_other_solvers_and_models_run():
    cem = lookahead.mpc.PendulumMpc(solver="cem", horizon=20, seed=1)
    assert cem.solver_name == "cem"
    assert np.isfinite(cem.act([np.pi, 0.0]))
    learned = lookahead.mpc.PendulumMpc(model="learned-params")
    assert learned.learned_model["g"] == pytest.approx(10.0, abs=1e-6)
    assert lookahead.mpc.PendulumMpc().learned_model == {}


@pytest.mark.parametrize(
    "kwargs, words",
    [
        ({"solver": "nope"}, ["unknown solver 'nope'", "ilqr"]),
        ({"model": "exact"}, ["model", "'exact'"]),
        ({"plant": "real"}, ["plant", "'real'"]),
        ({"horizon": 0}, ["horizon"]),
    ],
)
def test_bad_settings_name_what_is_wrong(kwargs, words):
    with pytest.raises(lookahead.Error) as e:
        lookahead.mpc.PendulumMpc(**kwargs)
    for w in words:
        assert w in str(e.value)


def test_bad_states_and_steps_are_errors():
    c = homework()
    for state in ([1.0, 2.0, 3.0], [[1.0, 2.0]], "up"):
        with pytest.raises(lookahead.Error, match="state must be 2 numbers"):
            c.act(state)
    with pytest.raises(lookahead.Error, match=r"state\[1\] = nan is not finite"):
        c.act([0.0, float("nan")])
    with pytest.raises(lookahead.Error, match="steps = 0"):
        c.run([np.pi, 0.0], 0)


def test_the_example_prints_the_homeworks_reward():
    env = dict(os.environ)
    out = subprocess.run([sys.executable, str(ROOT / "examples" / "python" / "pendulum_mpc.py")],
                         env=env, capture_output=True, text=True, check=True).stdout
    assert "total reward -373.56 over 500 steps" in out
    assert "the same by act() and env.step(): total reward -373.56" in out
