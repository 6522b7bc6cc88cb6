"""The homework's MPC on the pendulum, from Python.

Box-constrained iLQR MPC (mpc.pytorch's setting: T = 10, LQR_ITER = 5,
eps = 1e-2) swings Pendulum-v1 up from (pi, 1) over 500 steps; the total
reward is mpc.pytorch's -373.56. Run from the repository root after
scripts/build:

    PYTHONPATH=build/release/python python3 examples/python/pendulum_mpc.py
"""

import numpy as np

import lookahead

controller = lookahead.mpc.PendulumMpc(solver="ilqr", horizon=10, iterations=5, eps=1e-2)
episode = controller.run(init=[np.pi, 1.0], steps=500)

angle = (episode["states"][:, 0] + np.pi) % (2 * np.pi) - np.pi
upright = np.flatnonzero(np.abs(angle) >= 0.1)
print(f"total reward {episode['total_reward']:.2f} over {len(episode['actions'])} steps")
print(f"upright (|angle| < 0.1) from step {upright[-1] + 1 if len(upright) else 0}")
print(f"median solve per step {np.median(episode['solve_seconds']) * 1e6:.1f} us")

# The same controller step by step, as a Gymnasium loop would use it.
env = lookahead.make("Pendulum-v1")
env.reset(seed=0)
env.unwrapped.state = np.array([np.pi, 1.0])
controller.reset()
total = 0.0
for _ in range(500):
    torque = controller.act(env.unwrapped.state)
    _, reward, terminated, truncated, _ = env.step(np.array([torque], dtype=np.float32))
    total += reward
print(f"the same by act() and env.step(): total reward {total:.2f}")
