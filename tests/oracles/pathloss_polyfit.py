#!/usr/bin/python3
"""Independent oracle for the joint path-loss fit: numpy.polyfit of RSSI on 10*log10(d).

Usage: pathloss_polyfit.py FILE.csv DIST_COLUMN RSSI_COLUMN DIST_SCALE
Prints "gamma p0 sigma" where sigma is the residual standard deviation (ddof=1).
"""
import csv
import sys

import numpy as np


def main() -> None:
    path, dist_col, rssi_col, scale = sys.argv[1], sys.argv[2], sys.argv[3], float(sys.argv[4])
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    d = np.array([float(r[dist_col]) * scale for r in rows])
    r = np.array([float(r[rssi_col]) for r in rows])
    x = 10.0 * np.log10(d)
    slope, intercept = np.polyfit(x, r, 1)
    residual = r - (intercept + slope * x)
    print(f"{-slope:.12g} {intercept:.12g} {np.std(residual, ddof=1):.12g}")


if __name__ == "__main__":
    main()
