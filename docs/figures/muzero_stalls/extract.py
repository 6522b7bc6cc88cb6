#!/usr/bin/env python3
"""Data of the stall figure (issue 20) from the diagnosis sweep's cells.

  python3 docs/figures/muzero_stalls/extract.py SWEEP_DIR OUT_DIR

Writes per seed S: seedS_diag.csv (the diagnostics.csv rows averaged over
windows of 10 rows = 100 training steps at diagnostics_interval 10, the
window's last env_steps) and seedS_eval.csv (env_steps, eval_mean of every
evaluation in log.csv). Only the standard library.
"""
import csv
import json
import math
import pathlib
import sys

WINDOW = 10


def main():
    root, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
    out.mkdir(parents=True, exist_ok=True)
    for result in sorted(root.glob("cells/*/result.json")):
        seed = json.loads(result.read_text())["seed"]
        run = result.parent / "run"
        with open(run / "diagnostics.csv") as f:
            rows = list(csv.reader(f))
        header, data = rows[0], [[float(x) for x in r] for r in rows[1:]]
        with open(out / f"seed{seed}_diag.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            for i in range(0, len(data) - WINDOW + 1, WINDOW):
                block = data[i:i + WINDOW]
                mean = [sum(r[c] for r in block) / WINDOW for c in range(len(header))]
                mean[0], mean[1], mean[2] = block[-1][0], block[-1][1], block[-1][2]
                w.writerow([f"{v:.6g}" for v in mean])
        with open(run / "log.csv") as f:
            log = list(csv.DictReader(f))
        with open(out / f"seed{seed}_eval.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(["env_steps", "eval_mean"])
            for r in log:
                if not math.isnan(float(r["eval_mean"])):
                    w.writerow([r["env_steps"], r["eval_mean"]])


if __name__ == "__main__":
    main()
