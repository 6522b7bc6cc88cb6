"""Search and MuZero from Python against the C++ program.

1. Simulations per second of lookahead.search in a Python episode loop
   (search / env.step / advance) against `lookahead search --json`'s
   simulations_per_second for the same settings (CartPole-v1, pUCT and UCT,
   100 simulations, rollouts of 50).
2. Wall seconds of lookahead.muzero.train against `lookahead muzero train`
   for the same configuration and seed (the numbers are equal; only time is
   compared).
3. Two Python threads training side by side against one (the GIL is
   released for the whole run).

Run: PYTHONPATH=build/release/python LOOKAHEAD_CLI=build/release/bin/lookahead \
     /usr/bin/python3 python/bench/bench_search.py
"""

import json
import os
import statistics
import subprocess
import tempfile
import threading
import time

import lookahead

CLI = os.environ.get("LOOKAHEAD_CLI", "build/release/bin/lookahead")


def cli_search(algorithm, simulations, episodes, extra):
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "s.json")
        subprocess.run([CLI, "search", "--env", "cartpole", "--algorithm", algorithm,
                        "--simulations", str(simulations), "--episodes", str(episodes),
                        "--max-steps", "200", "--quiet", "--json", out, *extra], check=True)
        with open(out) as f:
            return json.load(f)


def python_search(algorithm, simulations, episodes, settings):
    env = lookahead.make("CartPole-v1")
    searcher = lookahead.search.Searcher(algorithm, simulations=simulations, **settings)
    seconds, sims = 0.0, 0
    for e in range(episodes):
        env.reset(seed=e)
        for _ in range(200):
            t0 = time.perf_counter()
            r = searcher.search(env)
            seconds += time.perf_counter() - t0
            sims += r["simulations"]
            searcher.advance(r["action"])
            _, _, terminated, truncated, _ = env.step(r["action"])
            if terminated or truncated:
                break
    return sims / seconds


def main():
    print("search on CartPole-v1, 100 simulations, rollouts of 50, 3 episodes of at most 200 steps")
    for algorithm, extra, settings in (("puct", [], {}),
                                       ("uct", ["--exploration", "20"], {"exploration": 20.0})):
        cli = [cli_search(algorithm, 100, 3, extra)["simulations_per_second"] for _ in range(3)]
        py = [python_search(algorithm, 100, 3, settings) for _ in range(3)]
        print(f"  {algorithm:5s} CLI {statistics.median(cli):10.0f} sims/s   "
              f"Python {statistics.median(py):10.0f} sims/s   ratio {statistics.median(py) / statistics.median(cli):.3f}")

    config = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "configs",
                          "muzero_cartpole.toml")
    with tempfile.TemporaryDirectory() as d:
        t0 = time.perf_counter()
        subprocess.run([CLI, "muzero", "train", "--config", config, "--seed", "2",
                        "--stop-when-solved", "--out", os.path.join(d, "cli"), "--quiet"], check=True)
        cli_seconds = time.perf_counter() - t0
        t0 = time.perf_counter()
        run = lookahead.muzero.train(config, seed=2, stop_when_solved=True, out=os.path.join(d, "py"))
        py_seconds = time.perf_counter() - t0
    print(f"muzero train (example config, seed 2, solved at {run['env_steps_to_solve']} env steps): "
          f"CLI {cli_seconds:.2f} s, Python {py_seconds:.2f} s")

    # Two threads: one training thread each inside (train.threads = 1).
    small = {"train": {"shards": 1, "threads": 1}, "budget": {"max_env_steps": 1500},
             "eval": {"interval_steps": 0}}

    def work():
        lookahead.muzero.train(small, seed=1)

    def wall(threads):
        pool = [threading.Thread(target=work) for _ in range(threads)]
        t0 = time.perf_counter()
        for t in pool:
            t.start()
        for t in pool:
            t.join()
        return time.perf_counter() - t0

    one = statistics.median(1 / wall(1) for _ in range(3))
    two = statistics.median(2 / wall(2) for _ in range(3))
    print(f"muzero train, 1500 env steps, train.threads = 1: one thread {one:.3f} runs/s, "
          f"two threads {two:.3f} runs/s, ratio {two / one:.2f}")


if __name__ == "__main__":
    main()
