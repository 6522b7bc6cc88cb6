#!/usr/bin/env python3
"""Two settings of `muzero train` sweeps compared seed by seed (issue 20).

  python3 docs/figures/muzero_stalls/compare.py --a DIR... --b DIR... [--budget 10000]

Each side pools the finished cells (cells/<id>/result.json) of its sweep
directories by seed (a seed found twice on one side is an error). A run
solves when its first solved evaluation comes within BUDGET env steps;
otherwise its env steps to solve count as +inf. Prints per side the seeds,
the solved count, the median and quartiles of env steps to solve (as
seed_table.py computes them); then, over the seeds both sides ran, how many
each solves alone and how many each solves faster, each with the exact
two-sided sign-test p-value of that split (how often a fair coin splits at
least that unevenly). Only the standard library.
"""
import argparse
import json
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from seed_table import quantile  # noqa: E402


def pooled(dirs, budget):
    steps = {}
    for d in dirs:
        root = pathlib.Path(d)
        results = sorted(root.glob("cells/*/result.json"))
        if not results:
            raise SystemExit(f"compare.py: no cells/*/result.json under '{d}'")
        for result in results:
            j = json.loads(result.read_text())
            seed = j["seed"]
            if seed in steps:
                raise SystemExit(f"compare.py: seed {seed} twice on one side ('{result}')")
            s = j["env_steps_to_solve"]
            steps[seed] = math.inf if s is None or s > budget else float(s)
    return steps


def sign_test(k, n):
    """Two-sided exact binomial p-value of k successes of n at 1/2."""
    if n == 0:
        return 1.0
    tail = min(k, n - k)
    p = sum(math.comb(n, i) for i in range(tail + 1)) / 2.0**n
    return min(1.0, 2.0 * p)


def describe(name, steps):
    v = list(steps.values())
    solved = sum(1 for s in v if s != math.inf)
    print(f"{name}: {len(v)} seeds, solved {solved}; env steps to solve median "
          f"{quantile(v, 0.5)} (q1 {quantile(v, 0.25)}, q3 {quantile(v, 0.75)})")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--a", nargs="+", required=True, help="sweep directories of setting A")
    parser.add_argument("--b", nargs="+", required=True, help="sweep directories of setting B")
    parser.add_argument("--budget", type=float, default=10000.0,
                        help="env steps within which a first solve counts (default 10000)")
    args = parser.parse_args()
    if not args.budget > 0:
        parser.error(f"--budget = {args.budget} must be > 0")
    a, b = pooled(args.a, args.budget), pooled(args.b, args.budget)
    describe("A", a)
    describe("B", b)
    both = sorted(set(a) & set(b))
    print(f"paired over the {len(both)} seeds both ran:")
    a_only = sum(1 for s in both if a[s] != math.inf and b[s] == math.inf)
    b_only = sum(1 for s in both if b[s] != math.inf and a[s] == math.inf)
    print(f"  solved by A alone {a_only}, by B alone {b_only} "
          f"(sign test p = {sign_test(a_only, a_only + b_only):.3g})")
    a_faster = sum(1 for s in both if a[s] < b[s])
    b_faster = sum(1 for s in both if b[s] < a[s])
    print(f"  faster with A {a_faster}, with B {b_faster}, ties {len(both) - a_faster - b_faster} "
          f"(sign test p = {sign_test(a_faster, a_faster + b_faster):.3g})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
