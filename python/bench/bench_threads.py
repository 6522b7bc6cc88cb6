"""Two Python threads against one: the GIL is released in solve_batch and
dyna.train, so two threads calling them side by side should get nearly twice
the throughput of one on a machine with two free cores. Also the cost of a
Python model (python_dynamics) against the built-in one.

Run: PYTHONPATH=build/release/python /usr/bin/python3 python/bench/bench_threads.py [--json FILE]
Prints, for each call, the median over `repeats` rounds of the throughput of
one thread and of two threads side by side, and their ratio.
"""

import argparse
import json
import math
import statistics
import threading
import time

import numpy as np

import lookahead
from lookahead import mpc


def side_by_side(work, threads):
    """Wall seconds for `threads` Python threads each running work() once."""
    pool = [threading.Thread(target=work) for _ in range(threads)]
    t0 = time.perf_counter()
    for t in pool:
        t.start()
    for t in pool:
        t.join()
    return time.perf_counter() - t0


def ratio(work, units, repeats):
    """(units/s with one thread, units/s with two, ratio), medians over rounds."""
    one, two = [], []
    for _ in range(repeats):
        one.append(units / side_by_side(work, 1))
        two.append(2 * units / side_by_side(work, 2))
    a, b = statistics.median(one), statistics.median(two)
    return a, b, b / a


def numpy_pendulum_step(x, u):
    th, thdot = x
    torque = min(max(u[0], -2.0), 2.0)
    newthdot = thdot + (15.0 * math.sin(th) + 3.0 * torque) * 0.05
    newthdot = min(max(newthdot, -8.0), 8.0)
    return np.array([th + newthdot * 0.05, newthdot])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--json", help="also write the numbers to this file")
    parser.add_argument("--repeats", type=int, default=7)
    args = parser.parse_args()
    out = {}

    problem = mpc.ShootingProblem.pendulum_swingup(horizon=10)
    starts = np.column_stack([np.linspace(-3, 3, 2000), np.linspace(-1, 1, 2000)])
    a, b, r = ratio(lambda: mpc.solve_batch(problem, starts, iterations=5), len(starts),
                    args.repeats)
    out["solve_batch"] = {"one_thread_per_s": a, "two_threads_per_s": b, "ratio": r}
    print(f"solve_batch (2000 pendulum problems, T=10, 5 iLQR iterations): "
          f"{a:,.0f}/s one thread, {b:,.0f}/s two threads, ratio {r:.2f}")

    def dyna():
        lookahead.dyna.train("8x8", agent="dyna", planning=10, episodes=300, seeds=2)

    a, b, r = ratio(dyna, 1, args.repeats)
    out["dyna_train"] = {"one_thread_per_s": a, "two_threads_per_s": b, "ratio": r}
    print(f"dyna.train (8x8, n=10, 300 episodes, 2 seeds): "
          f"{a:.2f} runs/s one thread, {b:.2f} runs/s two threads, ratio {r:.2f}")

    # The slow path: the same problem with the step in Python.
    py_model = mpc.python_dynamics(numpy_pendulum_step, 2, 1)
    kwargs = dict(horizon=10, Q=np.diag([1.0, 0.1]), R=np.array([[0.001]]),
                  u_min=[-2.0], u_max=[2.0], angle_dims=[0])
    py_problem = mpc.ShootingProblem(py_model, **kwargs)
    cpp_problem = mpc.ShootingProblem(mpc.pendulum_dynamics(), **kwargs)
    times = {"python": [], "builtin": []}
    for _ in range(args.repeats):
        for name, p in (("python", py_problem), ("builtin", cpp_problem)):
            t0 = time.perf_counter()
            for _ in range(20):
                mpc.solve(p, [np.pi, 1.0], iterations=5, eps=1e-2)
            times[name].append((time.perf_counter() - t0) / 20 * 1e6)
    calls_before = py_model.python_calls
    mpc.solve(py_problem, [np.pi, 1.0], iterations=5, eps=1e-2)
    calls = py_model.python_calls - calls_before
    py_us, cpp_us = statistics.median(times["python"]), statistics.median(times["builtin"])
    per_call = (py_us - cpp_us) / calls
    out["python_dynamics"] = {"solve_us": py_us, "builtin_solve_us": cpp_us,
                              "calls_per_solve": calls, "us_per_call": per_call}
    print(f"iLQR solve T=10, 5 iterations: {py_us:.0f} us with a Python step "
          f"({calls} calls), {cpp_us:.1f} us built in: {per_call:.2f} us per Python call")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(out, f, indent=2)


if __name__ == "__main__":
    main()
