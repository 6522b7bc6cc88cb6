"""One env.step from Python: lookahead's Pendulum-v1 against a pure-NumPy
Pendulum step (Gymnasium's PendulumEnv.step, written out here).

Run: PYTHONPATH=build/release/python /usr/bin/python3 python/bench/bench_step.py
Prints the median over `repeats` batches of the time per step, in µs.
"""

import statistics
import sys
import time

import numpy as np

import lookahead


class NumpyPendulum:
    """Gymnasium's Pendulum-v1 step, operation for operation (no wrappers)."""

    def __init__(self):
        self.max_speed, self.max_torque, self.dt, self.g, self.m, self.l = 8, 2.0, 0.05, 10.0, 1.0, 1.0
        self.state = np.array([np.pi, 1.0])

    def step(self, u):
        th, thdot = self.state
        g, m, l, dt = self.g, self.m, self.l, self.dt
        u = np.clip(u, -self.max_torque, self.max_torque)[0]
        costs = (((th + np.pi) % (2 * np.pi)) - np.pi) ** 2 + 0.1 * thdot**2 + 0.001 * (u**2)
        newthdot = thdot + (3 * g / (2 * l) * np.sin(th) + 3.0 / (m * l**2) * u) * dt
        newthdot = np.clip(newthdot, -self.max_speed, self.max_speed)
        newth = th + newthdot * dt
        self.state = np.array([newth, newthdot])
        obs = np.array([np.cos(newth), np.sin(newth), newthdot], dtype=np.float32)
        return obs, -costs, False, False, {}


def per_step_us(step, action, n=2000, repeats=31):
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        for _ in range(n):
            step(action)
        times.append((time.perf_counter() - t0) / n * 1e6)
    return statistics.median(times)


def main():
    action = np.array([0.5])
    env = lookahead.make("Pendulum-v1", max_episode_steps=10**9)
    env.reset(seed=0)
    world = env.unwrapped._world
    reference = NumpyPendulum()
    rows = [
        ("lookahead env.step (package)", per_step_us(env.step, action)),
        ("lookahead _lookahead.World.step (extension only)", per_step_us(world.step, action)),
        ("pure-NumPy Pendulum step (Gymnasium's code)", per_step_us(reference.step, action)),
    ]
    f32 = np.array([0.5], dtype=np.float32)
    rows.append(("lookahead env.step, float32 action", per_step_us(env.step, f32)))
    print(f"python {sys.version.split()[0]}, numpy {np.__version__}; median of 31 batches of 2000 steps")
    for name, us in rows:
        print(f"{name:52s} {us:7.3f} us/step")


if __name__ == "__main__":
    main()
