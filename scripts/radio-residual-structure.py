#!/usr/bin/env python3
"""How much of a moving receiver's RSSI error is shared between nearby readings.

For each anchor, fit RSSI = P0 - 10 gamma log10(d) by least squares over a walked (or driven)
recording with ground truth at every reading, then pool the residuals' correlation between
pairs of readings of the same anchor, at most --window seconds apart, binned by the distance
between the two positions. The correlation just above 0 m is the share of the residual
variance that persists (shadowing, obstruction); what falls to 0 within a metre or two is its
decorrelation distance; the rest is fresh per reading (fading, noise).

Used to size the radio of scenarios/museum-hall.json from public recordings that are not the
one it is compared with (docs/simulation.md, docs/decisions/0015-turn-driven-heading-bias.md):

  python3 scripts/radio-residual-structure.py --danis ../shared/data/position-annotated-ble-rssi \\
      --kolakowski ../shared/data/kolakowski-ble-rss-flat
  build/bin/indoorfuse simulate --scenario museum-hall --seed 7 --out /tmp/mh.csv --site-out /tmp/mh.json
  python3 scripts/radio-residual-structure.py --sim /tmp/mh.csv /tmp/mh.json

Standard library only.
"""
import argparse
import bisect
import csv
import glob
import json
import math
import os
import re
import sys

import simulated_log

BINS = [0, 0.05, 0.15, 0.3, 0.6, 1.0, 1.5, 2.5, 4, 6, 10]


def fit(distances, rssi):
    xs = [-10 * math.log10(max(d, 0.5)) for d in distances]
    n = len(xs)
    mx, my = sum(xs) / n, sum(rssi) / n
    sxx = sum((x - mx) ** 2 for x in xs)
    gamma = sum((x - mx) * (y - my) for x, y in zip(xs, rssi)) / sxx
    p0 = my - gamma * mx
    return p0, gamma, [y - (p0 + gamma * x) for x, y in zip(xs, rssi)]


def report(name, per_anchor, window_s):
    """per_anchor: {anchor: [(t, x, y, distance, rssi), ...]}"""
    sums = [[0.0, 0] for _ in BINS]
    print(f"{name}:")
    for anchor, rows in sorted(per_anchor.items()):
        if len(rows) < 50:
            continue
        rows.sort()
        p0, gamma, res = fit([r[3] for r in rows], [r[4] for r in rows])
        var = sum(r * r for r in res) / len(res)
        print(f"  anchor {anchor}: n = {len(rows)}, P0 = {p0:.1f} dBm, gamma = {gamma:.2f}, "
              f"residual sd = {math.sqrt(var):.2f} dB")
        for i in range(len(rows)):
            ti, xi, yi = rows[i][:3]
            for j in range(i + 1, len(rows)):
                tj, xj, yj = rows[j][:3]
                if tj - ti > window_s:
                    break
                k = bisect.bisect_right(BINS, math.hypot(xi - xj, yi - yj)) - 1
                if k < len(BINS) - 1:
                    sums[k][0] += res[i] * res[j] / var
                    sums[k][1] += 1
    print(f"  residual correlation by separation (pairs at most {window_s:g} s apart):")
    for k in range(len(BINS) - 1):
        if sums[k][1]:
            print(f"    {BINS[k]:5.2f}-{BINS[k + 1]:5.2f} m: rho = {sums[k][0] / sums[k][1]:+.3f} "
                  f"({sums[k][1]} pairs)")


def kolakowski(folder):
    anchors = {r["id"]: (float(r["x"]), float(r["y"]), float(r["z"]))
               for r in csv.DictReader(open(os.path.join(folder, "anchors.csv")))}
    per = {a: [] for a in anchors}
    for r in csv.DictReader(open(os.path.join(folder, "calibration", "calibration_df.csv"))):
        t, x, y = float(r["ts"]) * 1e-9, float(r["x"]), float(r["y"])
        for a, (ax, ay, az) in anchors.items():
            v = r["rssi_" + a]
            if v:
                # the tag rides 1.3 m up (the dataset's README)
                d = math.sqrt((x - ax) ** 2 + (y - ay) ** 2 + (1.3 - az) ** 2)
                per[a].append((t, x, y, d, float(v)))
    return per


def danis(folder):
    text = open(os.path.join(folder, "cnf", "tetam.dev")).read()
    m = re.search(r"Dongles:(\{.*?\})\s*(\n|$)", text, re.S)
    anchors = {mac: tuple(v[0]) for mac, v in json.loads(m.group(1)).items()}
    per = {a: [] for a in anchors}
    for path in sorted(glob.glob(os.path.join(folder, "trk", "*.mbd"))):
        for line in open(path):
            p = line.strip().split(",")
            if len(p) < 7 or p[1] not in anchors:
                continue
            t, x, y, z = float(p[0]), float(p[4]), float(p[5]), float(p[6])
            ax, ay, az = anchors[p[1]]
            per[p[1]].append((t, x, y, math.sqrt((x - ax) ** 2 + (y - ay) ** 2 + (z - az) ** 2), float(p[3])))
    return per


def simulated(log_path, site_path, height_difference_m):
    anchors, truth, adverts = simulated_log.read(log_path, site_path)
    times = [t for t, _, _ in truth]
    per = {a: [] for a in anchors}
    for t, a, rssi in adverts:
        k = bisect.bisect_right(times, t)
        if k == 0 or k >= len(times):
            continue
        (t0, x0, y0), (t1, x1, y1) = truth[k - 1], truth[k]
        w = (t - t0) / (t1 - t0) if t1 > t0 else 0
        x, y = x0 + w * (x1 - x0), y0 + w * (y1 - y0)
        ax, ay = anchors[a]
        per[a].append((t, x, y, math.sqrt((x - ax) ** 2 + (y - ay) ** 2 + height_difference_m ** 2), rssi))
    return per


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--kolakowski", help="folder of kolakowski-ble-rss-flat")
    ap.add_argument("--danis", help="folder of position-annotated-ble-rssi")
    ap.add_argument("--sim", nargs=2, metavar=("LOG", "SITE"), help="a simulated event log and its site")
    ap.add_argument("--sim-height-difference", type=float, default=1.5,
                    help="beacon above receiver in the simulated scenario (m; museum-hall: 1.5)")
    ap.add_argument("--window", type=float, default=30, help="pairs at most this many seconds apart")
    args = ap.parse_args()
    if not (args.kolakowski or args.danis or args.sim):
        ap.error("give at least one of --kolakowski, --danis, --sim")
    for name, folder, reader in (("Kolakowski (robot, 6 anchors)", args.kolakowski, kolakowski),
                                 ("Danis et al. (walked, 12 receivers)", args.danis, danis)):
        if folder is None:
            continue
        if not os.path.isdir(folder):
            print(f"DATA MISSING: {folder}", file=sys.stderr)
            continue
        report(name, reader(folder), args.window)
    if args.sim:
        report(f"simulated {args.sim[0]}", simulated(args.sim[0], args.sim[1], args.sim_height_difference), args.window)


if __name__ == "__main__":
    main()
