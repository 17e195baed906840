#!/usr/bin/env python3
"""Scores candidate `best` settings on the simulator's tuning seeds, as decision 0015 chose.

For each config (a JSON object laid over the `best` preset, as `indoorfuse demo --best-config`
takes it) runs `indoorfuse demo --seed 7 --runs 24` on the eight walk scenarios (museum-visit joined for decision 0021) and prints, against
the --base config (the preset as it is by default): the geometric mean over the scenarios of `best`'s p75 ratio (below 1 is
better) and the largest rise of a scenario's fusion gain (best's p75 over the better of pdr and
lsq). Seeds 7-30 are tuning seeds (docs/decisions/0007-tuning-and-scored-seeds.md); never point
this at the scored seeds (2001 and on).

  python3 scripts/tune-grid.py --base '{"pf": {"heading_bias_walk_rad": 0.05, "heading_bias_turn_walk": 0}}' \
      '[{"pf": {"heading_bias_walk_rad": 0.01, "heading_bias_turn_walk": 0.075}}]'

(decision 0015's table: its old walk as the base).

Standard library only; about 45 s per config on the project's 2-core VM.
"""
import argparse
import json
import math
import os
import subprocess
import tempfile

SCENARIOS = ["fc132", "fc132-nimble", "fc112", "hall-12x12", "multi-room", "museum-hall", "museum-hall-misplaced", "museum-visit"]


def run(cli, config, seed, runs):
    with tempfile.NamedTemporaryFile("w", suffix=".json", delete=False) as f:
        json.dump(config, f)
        path = f.name
    try:
        out = subprocess.run([cli, "demo", "--seed", str(seed), "--runs", str(runs), "--scenario", *SCENARIOS,
                              "--best-config", path, "--json"], capture_output=True, text=True, check=True).stdout
    finally:
        os.unlink(path)
    d = json.loads(out)
    return {s: (d[s]["best"]["mean_m"], d[s]["best"]["p75_m"], d[s]["best"]["fusion_gain"]) for s in SCENARIOS}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("configs", help="a JSON array of config objects")
    ap.add_argument("--cli", default="build/bin/indoorfuse")
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--runs", type=int, default=24)
    ap.add_argument("--base", default="{}", help="the config the ratios are taken against (default: the preset)")
    args = ap.parse_args()
    if args.seed + args.runs > 1001:
        ap.error("seeds above 1000 are scored seeds: no choice is made on them")
    base = run(args.cli, json.loads(args.base), args.seed, args.runs)
    print("base:", " | ".join(f"{s} {m:.3f}/{p:.3f} g{g:.2f}" for s, (m, p, g) in base.items()), flush=True)
    for config in json.loads(args.configs):
        r = run(args.cli, config, args.seed, args.runs)
        geo = math.exp(sum(math.log(r[s][1] / base[s][1]) for s in SCENARIOS) / len(SCENARIOS))
        worst = max(r[s][2] - base[s][2] for s in SCENARIOS)
        print(f"{json.dumps(config)}  geometric mean of p75 ratios {geo:.4f}, worst fusion gain rise {worst:+.3f}  " +
              " | ".join(f"{s} {m:.3f}/{p:.3f}" for s, (m, p, _) in r.items()), flush=True)


if __name__ == "__main__":
    main()
