#!/usr/bin/env python3
"""Per-seed table of a `lookahead sweep` of `muzero train` cells (issue 20).

  python3 docs/figures/muzero_stalls/seed_table.py SWEEP_DIR [THRESHOLD] [BUDGET]

For every finished cell (cells/<id>/result.json): env steps to the first
solved evaluation, the last evaluation's mean and the best; then the solved
count (a first solve after BUDGET env steps, default 10,000 — the evaluation
that closes the episode running past the budget — does not count), the median and quartiles of env steps to solve with a seed that never
solved counted as +inf (linear interpolation between order statistics; a
quantile touching +inf is reported as "inf"), and the distribution of the
last evaluation (how many >= THRESHOLD, default 475; min, quartiles, median)
and, for runs with eval.keep_best, of the kept network's held-out score.
Only the standard library.
"""
import json
import math
import pathlib
import sys


def quantile(values, q):
    v = sorted(values)
    h = q * (len(v) - 1)
    lo = math.floor(h)
    hi = min(lo + 1, len(v) - 1)
    if math.isinf(v[hi]) or math.isinf(v[lo]):
        return math.inf if h > lo or math.isinf(v[lo]) else v[lo]
    return v[lo] + (h - lo) * (v[hi] - v[lo])


def main():
    root = pathlib.Path(sys.argv[1])
    threshold = float(sys.argv[2]) if len(sys.argv) > 2 else 475.0
    budget = float(sys.argv[3]) if len(sys.argv) > 3 else 10000.0
    rows = []
    for result in sorted(root.glob("cells/*/result.json")):
        j = json.loads(result.read_text())
        # The kept network's held-out score (eval.keep_best; null otherwise).
        kept = j.get("final_eval_mean_return")
        rows.append((j["seed"], j["env_steps_to_solve"], j["eval_mean_return"],
                     j["best_eval_mean_return"], kept, result.parent.name))
    rows.sort()
    print("seed\tenv_steps_to_solve\tlast_eval\tbest_eval\tkept_final_eval\tcell")
    for seed, solve, last, best, kept, cell in rows:
        print(f"{seed}\t{solve if solve is not None else '-'}\t{last}\t{best}\t"
              f"{kept if kept is not None else '-'}\t{cell}")
    steps = [math.inf if r[1] is None or r[1] > budget else float(r[1]) for r in rows]
    last = [float(r[2]) for r in rows]
    kept = [float(r[4]) for r in rows if r[4] is not None]
    n = len(rows)
    if n == 0:
        return
    print(f"\ncells {n}; solved within {budget:g} env steps "
          f"{sum(1 for s in steps if s != math.inf)} / {n}")
    print("env steps to solve: median {} q1 {} q3 {}".format(
        quantile(steps, 0.5), quantile(steps, 0.25), quantile(steps, 0.75)))
    print("last eval: >= {} on {} / {}; min {} q1 {} median {} q3 {}".format(
        threshold, sum(1 for l in last if l >= threshold), n, min(last),
        quantile(last, 0.25), quantile(last, 0.5), quantile(last, 0.75)))
    if kept:
        print("kept network (held-out): >= {} on {} / {}; min {} q1 {} median {} q3 {}".format(
            threshold, sum(1 for k in kept if k >= threshold), len(kept), min(kept),
            quantile(kept, 0.25), quantile(kept, 0.5), quantile(kept, 0.75)))


if __name__ == "__main__":
    main()
