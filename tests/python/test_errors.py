"""Bad input gives a clear Python exception, never a crash.

The choice (docs/python.md): every lookahead::Error from C++ and every bad
value checked in Python raises ``lookahead.Error``, a subclass of
``ValueError``, with a one-line message naming the argument and the value; a
value of the wrong type raises ``TypeError``.
"""

import numpy as np
import pytest

import lookahead


def one_line(excinfo):
    message = str(excinfo.value)
    assert "\n" not in message and message
    return message


def test_error_is_a_value_error():
    assert issubclass(lookahead.Error, ValueError)


def test_unknown_names():
    with pytest.raises(lookahead.Error, match=r"unknown environment 'Pendulum-v9' \(valid: Pendulum-v1, CartPole-v1"):
        lookahead.make("Pendulum-v9")
    with pytest.raises(lookahead.Error, match=r"Pendulum-v1: unknown parameter 'gravity' \(valid: g, m, l"):
        lookahead.make("Pendulum-v1", gravity=9.81)
    with pytest.raises(lookahead.Error, match="unknown map_name '5x5'"):
        lookahead.make("FrozenLake-v1", map_name="5x5")
    with pytest.raises(lookahead.Error, match=r"unknown reset options \['x0'\]"):
        lookahead.make("Pendulum-v1").reset(seed=0, options={"x0": 1.0})
    with pytest.raises(TypeError, match="make: id must be a str"):
        lookahead.make(3)


def test_bad_parameter_values_carry_the_cpp_message():
    with pytest.raises(lookahead.Error) as e:
        lookahead.make("Pendulum-v1", g=-1.0)
    assert one_line(e) == "PendulumParams: g = -1 must be >= 0"
    with pytest.raises(lookahead.Error, match="dt = nan"):
        lookahead.make("Pendulum-v1", dt=float("nan"))
    with pytest.raises(lookahead.Error, match="success_rate"):
        lookahead.make("FrozenLake-v1", success_rate=1.5)
    with pytest.raises(TypeError, match="argument g must be a number"):
        lookahead.make("Pendulum-v1", g="ten")


def test_negative_counts_and_bad_seeds():
    for bad in (0, -5):
        with pytest.raises(lookahead.Error, match=f"max_episode_steps = {bad} must be > 0"):
            lookahead.make("CartPole-v1", max_episode_steps=bad)
    with pytest.raises(TypeError):
        lookahead.make("CartPole-v1", max_episode_steps=2.5)
    env = lookahead.make("CartPole-v1")
    with pytest.raises(lookahead.Error, match=r"seed = -1 must be in \[0, 2\*\*64\)"):
        env.reset(seed=-1)
    with pytest.raises(TypeError, match="seed must be an int"):
        env.reset(seed=1.5)
    with pytest.raises(lookahead.Error, match="Discrete: n = -2"):
        lookahead.spaces.Discrete(-2)


def test_malformed_maps():
    with pytest.raises(lookahead.Error, match="S"):
        lookahead.make("FrozenLake-v1", desc=["FFF", "FHF", "FFG"])  # no start
    with pytest.raises(lookahead.Error):
        lookahead.make("FrozenLake-v1", desc=["SFF", "FH", "FFG"])  # not rectangular
    with pytest.raises(lookahead.Error):
        lookahead.make("FrozenLake-v1", desc=["SXF", "FFG"])


def test_bad_actions():
    env = lookahead.make("Pendulum-v1")
    with pytest.raises(lookahead.Error, match="call reset"):
        env.step(np.zeros(1))
    env.reset(seed=0)
    with pytest.raises(lookahead.Error) as e:
        env.step(np.zeros(2))
    assert one_line(e) == "Pendulum-v1: action has shape (2,), expected (1,)"
    with pytest.raises(lookahead.Error, match=r"shape \(1, 1\)"):
        env.step(np.zeros((1, 1)))
    with pytest.raises(lookahead.Error, match="action\\[0\\] = nan is not finite"):
        env.step(np.array([np.nan]))
    with pytest.raises(TypeError, match="must hold real numbers, got dtype <U1"):
        env.step(np.array(["a"]))
    with pytest.raises(TypeError, match="must hold real numbers"):
        env.step(np.array([1 + 2j]))
    cart = lookahead.make("CartPole-v1")
    cart.reset(seed=0)
    with pytest.raises(lookahead.Error, match=r"CartPole-v1: action 2 is not an integer in \[0, 2\)"):
        cart.step(2)
    with pytest.raises(lookahead.Error, match="action -1"):
        cart.step(np.int64(-1))
    with pytest.raises(TypeError, match="action must be an integer, got float 1.0"):
        cart.step(1.0)
    with pytest.raises(TypeError):
        cart.step(None)
    with pytest.raises(lookahead.Error, match="out of range"):
        cart.step(2**70)
    assert cart.step(np.array(1))[1] == 1.0  # a 0-d integer array is an integer


def test_bad_states():
    env = lookahead.make("Pendulum-v1")
    with pytest.raises(lookahead.Error, match="state\\[1\\] = nan is not finite"):
        env.unwrapped.state = [0.0, np.nan]
    with pytest.raises(lookahead.Error, match=r"state has shape \(3,\), expected \(2,\)"):
        env.unwrapped.state = [0.0, 1.0, 2.0]
    with pytest.raises(TypeError):
        env.unwrapped.state = "up"
    lake = lookahead.make("FrozenLake-v1")
    with pytest.raises(lookahead.Error, match=r"state 16 is not an integer in \[0, 16\)"):
        lake.unwrapped.s = 16
    with pytest.raises(lookahead.Error, match="uniform"):
        lake.unwrapped.queue_uniforms([1.5])


def test_cartpole_reset_bounds_are_refused_not_ignored():
    with pytest.raises(lookahead.Error, match="not supported"):
        lookahead.make("CartPole-v1").reset(seed=0, options={"low": -0.1, "high": 0.1})
