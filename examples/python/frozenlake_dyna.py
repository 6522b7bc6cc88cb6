"""Dyna-Q on FrozenLake 8x8, from Python: how planning changes N1 and N2.

The homework's question: with n planning steps per real step, how many
episodes until the first goal (N1), and how many more until the second
(N2)? Twenty seeds per n on the non-slippery 8x8 lake (greedy with
optimistic initial values), then the slippery lake with a count model. Run
from the repository root after scripts/build:

    PYTHONPATH=build/release/python python3 examples/python/frozenlake_dyna.py
"""

import numpy as np

import lookahead

print("8x8, not slippery, 20 seeds x 300 episodes")
for n in (0, 5, 10, 50):
    agent = "q" if n == 0 else "dyna"
    run = lookahead.dyna.train("8x8", agent=agent, planning=n, episodes=300, seeds=20,
                               explore="optimistic")
    print(f"  n = {n:2d}: N1 median {run['n1_median']:g}, N2 median {run['n2_median']:g}, "
          f"greedy policy optimal from episode {run['first_optimal_episode_median']:g} "
          f"(median), {run['updates_per_second'] / 1e6:.0f}M updates/s")

# The slippery lake: a count model planned by expected updates, and the
# time-aware agent (a count model planned over (state, steps left)). The
# exact success probability of the greedy policy after every episode is in
# per_episode["greedy_success"].
print("8x8 slippery, 10 seeds x 500 episodes, n = 10")
for agent in ("dyna-stoch-expected", "time-aware"):
    run = lookahead.dyna.train("8x8", agent=agent, planning=10, episodes=500, seeds=10,
                               slippery=True, explore="epsilon")
    last = run["per_episode"]["episode"] == run["per_episode"]["episode"].max()
    success = run["per_episode"]["greedy_success"][last]
    print(f"  {agent}: final greedy success within 200 steps, median {np.median(success):.3f} "
          f"(best possible {run['optimal_success_probability']:.4f})")
