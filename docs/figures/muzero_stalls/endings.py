#!/usr/bin/env python3
"""How the greedy episodes of trained CartPole-v1 MuZero runs end (issue 20).

  PYTHONPATH=build/release/python python3 docs/figures/muzero_stalls/endings.py RUN_DIR... [--episodes N]

RUN_DIR is a `muzero train --out` directory (a sweep cell's is
cells/<id>/run). Each run's deployed network (lookahead.muzero.load) plays N
greedy episodes (default 20) of lookahead.make("CartPole-v1") reset with
seeds 5000, 5001, ...; each episode is counted by how it ended, read from
its last observation: the cart past +-2.4 (x), the pole past 12 degrees
(theta) or the 500-step limit. Prints one line per run: the mean length,
the counts and the side the cart left on.
"""
import argparse

import lookahead


def endings(run_dir, episodes):
    agent = lookahead.muzero.load(run_dir)
    env = lookahead.make("CartPole-v1")
    counts = {"x": 0, "theta": 0, "limit": 0}
    sides = {"+": 0, "-": 0}
    lengths = []
    for episode in range(episodes):
        observation, _ = env.reset(seed=5000 + episode)
        agent.reset(seed=episode)
        steps = 0
        terminated = truncated = False
        while not (terminated or truncated):
            observation, _, terminated, truncated, _ = env.step(agent.act(observation))
            steps += 1
        lengths.append(steps)
        if not terminated:
            counts["limit"] += 1
        elif abs(observation[0]) > 2.4:
            counts["x"] += 1
            sides["+" if observation[0] > 0 else "-"] += 1
        else:
            counts["theta"] += 1
    return sum(lengths) / len(lengths), counts, sides


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="+", help="muzero train --out directories")
    parser.add_argument("--episodes", type=int, default=20)
    args = parser.parse_args()
    if args.episodes < 1:
        parser.error(f"--episodes = {args.episodes} must be >= 1")
    print("run\tmean_length\tcart_out\tpole_down\tlimit\tcart_side")
    for run in args.runs:
        mean, counts, sides = endings(run, args.episodes)
        side = "".join(s for s, n in sides.items() if n > 0) or "none"
        print(f"{run}\t{mean:.2f}\t{counts['x']}\t{counts['theta']}\t{counts['limit']}\t{side}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
