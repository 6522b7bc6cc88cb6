"""Trajectory solvers from Python: built-in and Python models, solve and
solve_batch, checked against the controller, an LQR solution computed here,
one-by-one solves, and the bad inputs."""

import math
import os
import signal
import threading
import time

import numpy as np
import pytest

import lookahead
from lookahead import mpc


def numpy_pendulum_step(x, u, g=10.0, m=1.0, l=1.0, dt=0.05):
    """Pendulum-v1's step in NumPy, in Gymnasium's order."""
    th, thdot = x
    torque = min(max(u[0], -2.0), 2.0)
    newthdot = thdot + (3 * g / (2 * l) * math.sin(th) + 3.0 / (m * l**2) * torque) * dt
    newthdot = min(max(newthdot, -8.0), 8.0)
    return np.array([th + newthdot * dt, newthdot])


def test_swingup_problem_solve_is_the_controllers_first_tick():
    problem = mpc.ShootingProblem.pendulum_swingup(horizon=10)
    assert (problem.horizon, problem.nx, problem.nu) == (10, 2, 1)
    assert problem.u_min.tolist() == [-2.0] and problem.u_max.tolist() == [2.0]
    r = mpc.solve(problem, [np.pi, 1.0], solver="ilqr", iterations=5, eps=1e-2)
    controller = mpc.PendulumMpc(solver="ilqr", horizon=10, iterations=5, eps=1e-2)
    assert controller.act([np.pi, 1.0]) == r["controls"][0, 0]
    assert r["states"].shape == (11, 2) and r["controls"].shape == (10, 1)
    assert r["feedback"].shape == (10, 1, 2)
    assert 1 <= r["iterations"] <= 5
    # The reported cost is the rollout's.
    states, cost = problem.rollout([np.pi, 1.0], r["controls"])
    assert np.array_equal(states, r["states"])
    assert cost == pytest.approx(r["cost"], rel=1e-12)


def test_builtin_pendulum_model_is_the_worlds_step():
    model = mpc.pendulum_dynamics()
    env = lookahead.make("Pendulum-v1")
    env.reset(seed=0)
    env.unwrapped.state = [np.pi, 1.0]
    x = np.array([np.pi, 1.0])
    for u in (0.5, -2.0, 1.7, 3.0):
        x = model.step(x, [u])
        env.step(np.array([u]))
        assert np.array_equal(x, env.unwrapped.state)
    Fx, Fu = model.jacobians([0.3, -0.2], [0.1])
    assert Fx.shape == (2, 2) and Fu.shape == (2, 1)


def test_linear_quadratic_problem_matches_the_riccati_solution():
    # A double integrator: iLQR on a linear model with a quadratic cost and no
    # box is exact after one step, so its controls are the LQR controls.
    dt = 0.1
    A = np.array([[1.0, dt], [0.0, 1.0]])
    B = np.array([[0.5 * dt * dt], [dt]])
    Q = np.diag([1.0, 0.1])
    R = np.array([[0.01]])
    Qf = np.diag([10.0, 1.0])
    N = 30
    problem = mpc.ShootingProblem(mpc.linear_dynamics(A, B), N, Q, R, terminal_Q=Qf)
    x0 = np.array([1.0, -0.5])
    r = mpc.solve(problem, x0, solver="ilqr", iterations=50)
    assert r["converged"]
    # Riccati recursion for sum x'Qx + u'Ru + x_N' Qf x_N.
    P = Qf
    gains = []
    for _ in range(N):
        K = np.linalg.solve(R + B.T @ P @ B, B.T @ P @ A)
        P = Q + A.T @ P @ (A - B @ K)
        gains.append(K)
    gains.reverse()
    x = x0
    for k in range(N):
        u = -gains[k] @ x
        assert r["controls"][k, 0] == pytest.approx(u[0], abs=1e-7)
        x = A @ x + B @ u
    assert r["cost"] == pytest.approx(float(x0 @ P @ x0), rel=1e-9)


def test_python_model_gives_the_builtin_models_solution():
    calls = []

    def step(x, u):
        calls.append(1)
        assert x.dtype == np.float64 and x.shape == (2,) and u.shape == (1,)
        return numpy_pendulum_step(x, u)

    py_model = mpc.python_dynamics(step, nx=2, nu=1, name="numpy-pendulum")
    assert py_model.name == "numpy-pendulum" and py_model.python_calls == 0
    Q, R = np.diag([1.0, 0.1]), np.array([[0.001]])
    kwargs = dict(horizon=10, Q=Q, R=R, goal=[0.0, 0.0], u_min=[-2.0], u_max=[2.0],
                  angle_dims=[0])
    py_problem = mpc.ShootingProblem(py_model, **kwargs)
    cpp_problem = mpc.ShootingProblem(mpc.pendulum_dynamics(), **kwargs)
    x0 = [np.pi, 1.0]
    a = mpc.solve(py_problem, x0, iterations=5, eps=1e-2)
    b = mpc.solve(cpp_problem, x0, iterations=5, eps=1e-2)
    assert py_model.python_calls == len(calls) > 0
    # Central differences instead of the analytic Jacobians: close, not equal.
    assert a["cost"] == pytest.approx(b["cost"], rel=1e-5)
    assert np.allclose(a["controls"], b["controls"], atol=1e-3)
    # Gradient-free solvers call step only.
    c = mpc.solve(py_problem, x0, solver="cem", iterations=3, samples=64, seed=1)
    d = mpc.solve(cpp_problem, x0, solver="cem", iterations=3, samples=64, seed=1)
    assert c["cost"] == pytest.approx(d["cost"], rel=1e-12)


def test_python_jacobians_are_used_and_checked():
    def jac(x, u):
        Fx = np.array([[1.0, 0.1], [0.0, 1.0]])
        Fu = np.array([[0.0], [0.1]])
        return Fx, Fu

    model = mpc.python_dynamics(lambda x, u: np.array([x[0] + 0.1 * x[1], x[1] + 0.1 * u[0]]),
                                nx=2, nu=1, jacobians=jac)
    Fx, Fu = model.jacobians([0.0, 0.0], [0.0])
    assert np.array_equal(Fx, [[1.0, 0.1], [0.0, 1.0]]) and np.array_equal(Fu, [[0.0], [0.1]])
    bad = mpc.python_dynamics(lambda x, u: x, nx=2, nu=1, jacobians=lambda x, u: np.eye(2))
    with pytest.raises(lookahead.Error, match="pair"):
        bad.jacobians([0.0, 0.0], [0.0])


def test_solve_batch_equals_one_by_one_on_any_thread_count():
    problem = mpc.ShootingProblem.pendulum_swingup(horizon=15)
    rng = np.random.default_rng(3)
    starts = np.column_stack([rng.uniform(-np.pi, np.pi, 12), rng.uniform(-1, 1, 12)])
    one = mpc.solve_batch(problem, starts, iterations=5, threads=1)
    two = mpc.solve_batch(problem, starts, iterations=5, threads=2)
    assert one["states"].shape == (12, 16, 2) and one["controls"].shape == (12, 15, 1)
    for key in ("states", "controls", "cost", "iterations", "converged"):
        assert np.array_equal(one[key], two[key]), key
    assert one["status"] == two["status"]
    for i in (0, 7, 11):
        r = mpc.solve(problem, starts[i], iterations=5)
        assert np.array_equal(r["controls"], one["controls"][i])
        assert r["cost"] == one["cost"][i]
    assert one["problems_per_second"] > 0


def test_warm_start_is_used():
    problem = mpc.ShootingProblem.pendulum_swingup(horizon=10)
    first = mpc.solve(problem, [np.pi, 0.0], iterations=20)
    again = mpc.solve(problem, [np.pi, 0.0], iterations=1, warm_start=first["controls"])
    assert again["cost"] <= first["cost"] + 1e-12
    with pytest.raises(lookahead.Error, match="warm_start has 3 controls, the horizon is 10"):
        mpc.solve(problem, [np.pi, 0.0], warm_start=np.zeros((3, 1)))


def test_pendulum_mpc_run_batch_matches_the_cli_batch_rule():
    controller = mpc.PendulumMpc(solver="ilqr", horizon=10, iterations=5, eps=1e-2)
    batch = controller.run_batch([np.pi, 1.0], steps=60, episodes=3, threads=2)
    single = controller.run([np.pi, 1.0], 60)
    # Episode 0 starts at init: the same episode as run().
    assert np.array_equal(batch["episodes"][0]["actions"], single["actions"])
    assert batch["total_rewards"][0] == single["total_reward"]
    assert batch["total_reward_mean"] == pytest.approx(np.mean(batch["total_rewards"]))
    assert not np.array_equal(batch["episodes"][1]["states"][0], [np.pi, 1.0])
    serial = controller.run_batch([np.pi, 1.0], steps=60, episodes=3, threads=1)
    assert np.array_equal(serial["total_rewards"], batch["total_rewards"])


def test_bad_inputs_raise_clear_errors():
    problem = mpc.ShootingProblem.pendulum_swingup(horizon=5)
    with pytest.raises(lookahead.Error, match="unknown solver|not one of|valid"):
        mpc.solve(problem, [0.0, 0.0], solver="newton")
    with pytest.raises(lookahead.Error, match=r"x0\[1\] = nan is not finite"):
        mpc.solve(problem, [0.0, np.nan])
    with pytest.raises(lookahead.Error, match=r"x0 has shape \(3,\), expected \(2,\)"):
        mpc.solve(problem, [0.0, 0.0, 0.0])
    with pytest.raises(TypeError, match="x0 must hold real numbers"):
        mpc.solve(problem, ["a", "b"])
    with pytest.raises(lookahead.Error, match=r"starts has shape \(4,\), expected \(n, 2\)"):
        mpc.solve_batch(problem, np.zeros(4))
    with pytest.raises(lookahead.Error, match="threads = 0"):
        mpc.solve_batch(problem, np.zeros((2, 2)), threads=0)
    with pytest.raises(lookahead.Error, match="unknown dynamics|unknown parameter|gravity"):
        mpc.pendulum_dynamics(gravity=9.8)
    with pytest.raises(lookahead.Error, match=r"Q has shape \(1, 1\), expected \(2, 2\)"):
        mpc.ShootingProblem(mpc.pendulum_dynamics(), 10, np.eye(1), np.eye(1))
    with pytest.raises(lookahead.Error, match="both u_min and u_max"):
        mpc.ShootingProblem(mpc.pendulum_dynamics(), 10, np.eye(2), np.eye(1), u_min=[-1.0])
    with pytest.raises(lookahead.Error, match="horizon = 0"):
        mpc.ShootingProblem(mpc.pendulum_dynamics(), 0, np.eye(2), np.eye(1))
    with pytest.raises(TypeError, match="step must be callable"):
        mpc.python_dynamics(3, nx=2, nu=1)
    with pytest.raises(lookahead.Error, match="nx = 0"):
        mpc.python_dynamics(lambda x, u: x, nx=0, nu=1)
    with pytest.raises(lookahead.Error, match="terminal_value"):
        mpc.PendulumMpc(terminal_value="")
    with pytest.raises(lookahead.Error, match="no-such-file"):
        mpc.PendulumMpc(terminal_value="/nonexistent/no-such-file.json")


def test_python_model_errors_reach_the_caller():
    def raises(x, u):
        raise RuntimeError("model exploded")

    problem = mpc.ShootingProblem(mpc.python_dynamics(raises, 2, 1), 5, np.eye(2), np.eye(1))
    for solver in ("ilqr", "ceres", "ceres-ms", "cem", "mppi", "nlopt:LN_BOBYQA"):
        with pytest.raises(RuntimeError, match="model exploded"):
            mpc.solve(problem, [0.0, 0.0], solver=solver)
    # A result of the wrong size is a failed model step: the solve reports it.
    wrong = mpc.ShootingProblem(mpc.python_dynamics(lambda x, u: np.zeros(3), 2, 1), 5,
                                np.eye(2), np.eye(1))
    r = mpc.solve(wrong, [0.0, 0.0])
    assert r["status"] == "numerical_failure"
    assert "step(x, u)'s result has shape (3,), expected (2,)" in r["message"]
    with pytest.raises(lookahead.Error, match="nan is not finite"):
        mpc.python_dynamics(lambda x, u: np.array([np.nan, 0.0]), 2, 1).step([0.0, 0.0], [0.0])


def test_two_threads_solve_side_by_side():
    # The GIL is released: two Python threads get the same answers as one.
    problem = mpc.ShootingProblem.pendulum_swingup(horizon=10)
    starts = np.column_stack([np.linspace(-3, 3, 40), np.zeros(40)])
    expected = mpc.solve_batch(problem, starts, iterations=5)
    out = [None, None]

    def work(i):
        out[i] = mpc.solve_batch(problem, starts, iterations=5)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for r in out:
        assert np.array_equal(r["controls"], expected["controls"])


def _interrupt_after(seconds):
    timer = threading.Timer(seconds, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    return timer


@pytest.mark.skipif(threading.current_thread() is not threading.main_thread(),
                    reason="signals reach only the main thread")
def test_ctrl_c_stops_long_calls():
    problem = mpc.ShootingProblem.pendulum_swingup(horizon=30)
    starts = np.column_stack([np.linspace(-3, 3, 400000), np.zeros(400000)])
    calls = {
        "solve_batch": lambda: mpc.solve_batch(problem, starts, iterations=10, threads=2),
        "PendulumMpc.run": lambda: mpc.PendulumMpc(horizon=30).run([np.pi, 0.0], 10000000),
        "dyna.train": lambda: lookahead.dyna.train("8x8", agent="dyna", planning=50,
                                                   episodes=100000, seeds=2, threads=2),
    }
    for name, call in calls.items():
        timer = _interrupt_after(0.3)
        start = time.monotonic()
        with pytest.raises(KeyboardInterrupt):
            call()
        timer.join()
        # Each call alone runs for minutes; stopped within a few polls.
        assert time.monotonic() - start < 3.0, name
    # Nothing is left tripped: the next call runs normally.
    assert mpc.solve(problem, [np.pi, 0.0], iterations=2)["iterations"] >= 1
