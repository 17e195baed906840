#!/usr/bin/env python3
"""Scores barometer floor-tracker settings on `two-floor`, as decision 0016 chose.

For each `floors` object (laid over the `best` preset through `run --config`), simulates the
scenario at each seed, runs `best` and prints the mean and worst share of time on the truth's
floor, the floor changes a minute against the truth's, and the mean error:

  python3 scripts/floors-grid.py '[{"level_tracking_s": 600, "smoothing_s": 2}, {}]'
  python3 scripts/floors-grid.py --seeds 2001-2006 '[{}]'     # the scored seeds: report only

Seeds 1-12 are the tuning seeds the decision used. Standard library only.
"""
import argparse
import json
import os
import subprocess
import tempfile


def seeds_of(text):
    lo, _, hi = text.partition("-")
    return list(range(int(lo), int(hi or lo) + 1))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("configs", help='a JSON array of "floors" objects')
    ap.add_argument("--cli", default="build/bin/indoorfuse")
    ap.add_argument("--seeds", default="1-12", help="a range, e.g. 1-12")
    args = ap.parse_args()
    seeds = seeds_of(args.seeds)
    with tempfile.TemporaryDirectory() as work:
        for s in seeds:
            subprocess.run([args.cli, "simulate", "--scenario", "two-floor", "--seed", str(s),
                            "--out", f"{work}/t{s}.log", "--site-out", f"{work}/t{s}.json"],
                           check=True, capture_output=True)
        for floors in json.loads(args.configs):
            config = os.path.join(work, "c.json")
            with open(config, "w") as f:
                json.dump({"floors": floors}, f)
            rows = []
            for s in seeds:
                out = subprocess.run([args.cli, "run", "--site", f"{work}/t{s}.json", "--log", f"{work}/t{s}.log",
                                      "--mode", "best", "--config", config, "--json"],
                                     check=True, capture_output=True, text=True).stdout
                d = json.loads(out)
                rows.append((d["floors"]["accuracy_pct"], d["floors"]["changes_per_min"],
                             d["floors"]["truth_changes_per_min"], d["mean_m"]))
            n = len(rows)
            print(f"{json.dumps(floors)}: on the truth's floor {sum(r[0] for r in rows) / n:.1f} % "
                  f"(worst {min(r[0] for r in rows):.1f} %), changes {sum(r[1] for r in rows) / n:.2f}/min "
                  f"(truth {sum(r[2] for r in rows) / n:.2f}), mean error {sum(r[3] for r in rows) / n:.3f} m",
                  flush=True)


if __name__ == "__main__":
    main()
