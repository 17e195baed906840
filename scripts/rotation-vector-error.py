#!/usr/bin/env python3
"""How far a simulated log's quaternion heading is from the walker's direction of motion.

For each truth_pos sample while walking (more than 0.8 m covered over the second around it),
the bearing of the reported quaternion's body x axis minus the direction of motion; prints the
mean and the spread about it (docs/decisions/0017-absolute-heading-bias.md):

  build/bin/indoorfuse simulate --scenario museum-hall-phone --seed 7 --out /tmp/mhp.csv --site-out /tmp/mhp.json
  python3 scripts/rotation-vector-error.py /tmp/mhp.csv

Standard library only. Meant for the simulator's logs (body x forward, 10 Hz truth).
"""
import bisect
import math
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    quats, truth = [], []
    with open(sys.argv[1]) as f:
        for line in f:
            p = line.strip().split(",")
            if line.startswith("#") or len(p) < 4 or p[0] == "t_s":
                continue
            if p[1] == "quat":
                quats.append((float(p[0]), [float(v) for v in p[2:6]]))
            elif p[1] == "truth_pos":
                truth.append((float(p[0]), float(p[2]), float(p[3])))
    if not quats or len(truth) < 11:
        sys.exit(f"{sys.argv[1]}: no quaternions or too little truth")
    times = [t for t, _ in quats]
    errors = []
    for i in range(5, len(truth) - 5):
        t = truth[i][0]
        dx, dy = truth[i + 5][1] - truth[i - 5][1], truth[i + 5][2] - truth[i - 5][2]
        if math.hypot(dx, dy) < 0.8:
            continue
        w, x, y, z = quats[min(bisect.bisect_left(times, t), len(quats) - 1)][1]
        bearing = math.atan2(2 * (x * y + w * z), 1 - 2 * (y * y + z * z))
        errors.append(math.remainder(bearing - math.atan2(dy, dx), 2 * math.pi))
    mean = sum(errors) / len(errors)
    sd = math.sqrt(sum((e - mean) ** 2 for e in errors) / len(errors))
    print(f"{len(errors)} samples while walking: mean {math.degrees(mean):.1f} deg, sd about it {math.degrees(sd):.1f} deg")


if __name__ == "__main__":
    main()
