#!/usr/bin/env python3
"""How much two RSSI readings of one beacon share when the receiver stands still.

A receiver that stands at one spot hears each beacon through the same shadowing, obstruction
and (in a still room) much the same multipath: its readings there do not average the error
away. This script splits the error into a part fixed at the spot and a part that changes from
second to second: per link and spot, the readings are averaged over 1 s; the spot's mean about
a pooled log-distance fit is the fixed part (its variance across links and spots: "between"),
the 1 s means' spread about the spot's own mean the changing part ("within"). The correlation
of two 1 s readings taken at one spot, far apart in time, is between / (between + within);
--lags also prints it at given lags (the changing part's own autocovariance added).

  python3 scripts/standing-still-correlation.py --danis ../shared/data/position-annotated-ble-rssi
  build/bin/indoorfuse simulate --scenario museum-visit --seed 7 --out /tmp/mv.csv --site-out /tmp/mv.json
  python3 scripts/standing-still-correlation.py --sim /tmp/mv.csv /tmp/mv.json

The Daniş et al. static points (4 spots x 12 receivers, 30 min each) are the only public
recording here with a receiver and a transmitter both still for long; the simulated log's spots
are its walker's pauses of 10 s or more. Used for decision 0021. Standard library only.
"""
import argparse
import glob
import json
import math
import os
import re

import simulated_log


def mean(v):
    return sum(v) / len(v)


def variance(v):
    m = mean(v)
    return sum((x - m) ** 2 for x in v) / len(v)


def danis_spots(folder):
    """(link distance m, [(t_s, rssi)]) per static file."""
    text = open(os.path.join(folder, "cnf", "tetam.dev")).read()
    dongles = json.loads(text.split("Dongles:")[1].split("Beacons:")[0])
    position = {v[2]: v[0] for v in dongles.values()}
    spots = []
    for path in sorted(glob.glob(os.path.join(folder, "hst", "set_1", "*.mbd"))):
        m = re.match(r"(sensor\d+)_([\d.]+)_([\d.]+)_([\d.]+)\.mbd$", os.path.basename(path))
        if not m:
            continue
        at = [float(m.group(i)) for i in (2, 3, 4)]
        readings = []
        for line in open(path):
            f = line.strip().split(",")
            if len(f) >= 4:
                readings.append((float(f[0]), float(f[3])))
        spots.append((math.dist(position[m.group(1)], at), readings))
    return spots


def simulated_spots(log_path, site_path, height_difference_m, min_pause_s):
    """The walker's pauses: truth unchanged for min_pause_s or more, one spot per beacon."""
    beacons, truth, adverts = simulated_log.read(log_path, site_path)
    pauses = []  # (t0, t1, x, y)
    k = 0
    while k < len(truth):
        j = k
        while j + 1 < len(truth) and math.dist(truth[j + 1][1:], truth[k][1:]) < 0.01:
            j += 1
        if truth[j][0] - truth[k][0] >= min_pause_s:
            pauses.append((truth[k][0], truth[j][0], truth[k][1], truth[k][2]))
        k = j + 1
    spots = []
    for t0, t1, x, y in pauses:
        for bid, (bx, by) in beacons.items():
            readings = [(t, r) for t, b, r in adverts if b == bid and t0 <= t <= t1]
            if len(readings) >= 10:
                d = math.sqrt((bx - x) ** 2 + (by - y) ** 2 + height_difference_m ** 2)
                spots.append((d, readings))
    return spots


def report(name, spots, lags):
    spots = [s for s in spots if len(s[1]) >= 10]
    xs = [-10 * math.log10(max(d, 0.5)) for d, _ in spots]
    ys = [mean([r for _, r in readings]) for _, readings in spots]
    mx, my = mean(xs), mean(ys)
    gamma = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    p0 = my - gamma * mx
    between = variance([y - (p0 + gamma * x) for x, y in zip(xs, ys)])
    seconds = []  # per spot: {second: mean RSSI}
    for _, readings in spots:
        bins = {}
        t0 = readings[0][0]
        for t, r in readings:
            bins.setdefault(int(t - t0), []).append(r)
        seconds.append({k: mean(v) for k, v in bins.items()})
    within = mean([variance(list(s.values())) for s in seconds if len(s) >= 5])
    print(f"{name}: {len(spots)} link-spots, pooled fit P0 {p0:.1f} dBm, exponent {gamma:.2f}")
    print(f"  fixed at the spot (between) {between:.1f} dB^2, 1 s means about the spot's mean "
          f"(within) {within:.1f} dB^2")
    print(f"  correlation of two 1 s readings at one spot, far apart in time: "
          f"{between / (between + within):.2f}")
    for lag in lags:
        covs = []
        for s in seconds:
            mu = mean(list(s.values()))
            pairs = [(s[k] - mu) * (s[k + lag] - mu) for k in s if k + lag in s]
            if len(pairs) >= 5:
                covs.append(mean(pairs))
        if covs:
            print(f"  at {lag:>3} s: {(between + mean(covs)) / (between + within):.2f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--danis", help="folder of position-annotated-ble-rssi")
    ap.add_argument("--sim", nargs=2, metavar=("LOG", "SITE"), help="a simulated event log and its site")
    ap.add_argument("--sim-height-difference", type=float, default=1.5,
                    help="beacon height above the receiver in the simulated scenario (m)")
    ap.add_argument("--min-pause", type=float, default=10, help="simulated pauses at least this long (s)")
    ap.add_argument("--lags", type=int, nargs="*", default=[1, 5, 10], help="lags to print (s)")
    args = ap.parse_args()
    if not args.danis and not args.sim:
        ap.error("give --danis and/or --sim")
    if args.danis:
        report("Danis et al. static points", danis_spots(args.danis), args.lags)
    if args.sim:
        report("simulated pauses", simulated_spots(args.sim[0], args.sim[1], args.sim_height_difference,
                                                   args.min_pause), args.lags)


if __name__ == "__main__":
    main()
