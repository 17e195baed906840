#!/usr/bin/env python3
"""Soak: a one-hour simulated walk replayed in `best`, its error per 5-minute window and the
replay's memory over time.

The walk is the shipped fc132 scenario with its loops raised to last an hour (283 loops of the
3.5 x 4.6 m room, about 4.6 km) at --seed (default 2001, a scored seed no default was chosen on). The
replay is `indoorfuse run --mode best` (started, as `run` is by default, at the first radio
fix). While it runs, its resident memory is sampled from /proc every 20 ms.

    scripts/soak.py [--bin build/bin/indoorfuse] [--seed 2001] [--minutes 60] [--json]

Prints a Markdown table (docs/reliability.md quotes it). Exit status: 0 when the error stays
bounded (no window's mean above twice the first window's, nor above 2 m) and memory is flat
after loading (the samples from the end of loading on within 8 MiB of each other),
1 otherwise, 2 when the binary is missing.
"""
import argparse
import bisect
import json
import os
import subprocess
import sys
import tempfile
import time

WINDOW_S = 300.0


def rss_mib(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        return None
    return None


def truth_of(log_path):
    t, x, y = [], [], []
    with open(log_path) as f:
        for line in f:
            if ",truth_pos," in line:
                p = line.split(",")
                t.append(float(p[0]))
                x.append(float(p[2]))
                y.append(float(p[3]))
    return t, x, y


def at(truth, t_s):
    t, x, y = truth
    i = bisect.bisect_left(t, t_s)
    if i <= 0 or i >= len(t):
        return None
    a = (t_s - t[i - 1]) / (t[i] - t[i - 1]) if t[i] > t[i - 1] else 0.0
    return x[i - 1] + a * (x[i] - x[i - 1]), y[i - 1] + a * (y[i] - y[i - 1])


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bin", default=os.path.join(root, "build", "bin", "indoorfuse"))
    ap.add_argument("--seed", type=int, default=2001)
    ap.add_argument("--minutes", type=float, default=60)
    ap.add_argument("--json", action="store_true")
    args = ap.parse_args()
    if not os.access(args.bin, os.X_OK):
        print(f"soak: {args.bin} not built (make build)", file=sys.stderr)
        return 2
    with open(os.path.join(root, "scenarios", "fc132.json")) as f:
        scenario = json.load(f)
    seconds_per_loop = 203.4 / scenario["loops"]  # `simulate --scenario fc132`: 203.4 s for 16 loops
    scenario["loops"] = max(1, round(args.minutes * 60 / seconds_per_loop))
    scenario["name"] = f"fc132-soak-{args.minutes:g}min"
    with tempfile.TemporaryDirectory() as tmp:
        sc, log, site, track = (os.path.join(tmp, n) for n in ("soak.json", "soak.log", "soak.site.json", "track.csv"))
        with open(sc, "w") as f:
            json.dump(scenario, f)
        sim = subprocess.run([args.bin, "simulate", "--scenario", sc, "--seed", str(args.seed), "--out", log,
                              "--site-out", site], capture_output=True, text=True)
        if sim.returncode != 0:
            print(sim.stderr, file=sys.stderr)
            return 1
        start = time.monotonic()
        p = subprocess.Popen([args.bin, "run", "--mode", "best", "--log", log, "--site", site, "--out", track],
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        samples = []
        while p.poll() is None:
            r = rss_mib(p.pid)
            if r is not None:
                samples.append((time.monotonic() - start, r))
            time.sleep(0.02)
        err = p.stderr.read().decode(errors="replace")
        if p.returncode != 0:
            print(err, file=sys.stderr)
            return 1
        wall = time.monotonic() - start
        truth = truth_of(log)
        windows = {}
        with open(track) as f:
            header = f.readline().strip().split(",")
            it, ix, iy, ist = (header.index(c) for c in ("t_s", "x_m", "y_m", "status"))
            for line in f:
                q = line.strip().split(",")
                if q[ist] not in ("ok", "dead_reckoning", "outside_bounds", "degenerate"):
                    continue
                t_s = float(q[it])
                tr = at(truth, t_s)
                if tr is None:
                    continue
                e = ((float(q[ix]) - tr[0]) ** 2 + (float(q[iy]) - tr[1]) ** 2) ** 0.5
                windows.setdefault(int(t_s // WINDOW_S), []).append(e)
        log_mib = os.path.getsize(log) / 2**20
    rows = []
    for k in sorted(windows):
        e = sorted(windows[k])
        rows.append({"from_min": k * WINDOW_S / 60, "to_min": (k + 1) * WINDOW_S / 60, "n": len(e),
                     "mean_m": sum(e) / len(e), "p75_m": e[min(len(e) - 1, int(0.75 * len(e)))], "max_m": e[-1]})
    # Loaded: where the samples reach, for good, within 2 MiB of the replay's plateau (the
    # median of the last quarter of the samples; the log is read whole before the replay
    # starts, streaming it is issue 19's). Flat: what the samples from then to the last one on
    # the plateau (the exit frees memory) spread over.
    tail = sorted(r for _, r in samples[len(samples) * 3 // 4:]) or [0.0]
    final = tail[len(tail) // 2]
    on = [i for i, (_, r) in enumerate(samples) if r >= final - 2.0]
    last = on[-1] if on else -1
    first = last
    while first > 0 and samples[first - 1][1] >= final - 2.0:
        first -= 1
    loaded_at = samples[first][0] if on else wall
    later = [r for _, r in samples[first:last + 1]] if on else []
    flat_mib = (max(later) - min(later)) if later else 0.0
    bounded = all(r["mean_m"] <= max(2 * rows[0]["mean_m"], 0) and r["mean_m"] <= 2.0 for r in rows) if rows else False
    flat = flat_mib <= 8.0
    out = {"walk_minutes": args.minutes, "seed": args.seed, "log_mib": round(log_mib, 1), "replay_s": round(wall, 2),
           "peak_rss_mib": round(max(r for _, r in samples), 1) if samples else None,
           "loaded_after_s": round(loaded_at, 2), "rss_after_loading_mib": round(final, 1),
           "rss_spread_after_loading_mib": round(flat_mib, 1), "windows": rows}
    if args.json:
        print(json.dumps(out, indent=1))
    else:
        print(f"{args.minutes:g}-minute fc132 walk (seed {args.seed}), log {log_mib:.1f} MiB, replayed in {wall:.1f} s; "
              f"loaded after {loaded_at:.1f} s; peak RSS {out['peak_rss_mib']} MiB (while loading), "
              f"{final:.1f} MiB after, within {flat_mib:.1f} MiB from the end of loading to the end of the replay "
              f"({len(later)} of {len(samples)} samples).\n")
        print("| minutes | estimates | mean error | p75 | max |")
        print("| --- | ---: | ---: | ---: | ---: |")
        for r in rows:
            print(f"| {r['from_min']:.0f}-{r['to_min']:.0f} | {r['n']} | {r['mean_m']:.2f} m | {r['p75_m']:.2f} m | {r['max_m']:.2f} m |")
    if not bounded:
        print("soak: the error is not bounded (a window above twice the first, or above 2 m)", file=sys.stderr)
    if not flat:
        print(f"soak: memory grew by {flat_mib:.1f} MiB after loading", file=sys.stderr)
    return 0 if bounded and flat else 1


if __name__ == "__main__":
    sys.exit(main())
