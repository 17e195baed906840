"""The truth and the adverts of a simulated event log (`indoorfuse simulate --out L --site-out S`),
for the scripts that study the simulator's radio beside a public recording's. Standard library.
"""
import json


def read(log_path, site_path):
    """(beacons {id: (x, y)}, truth [(t, x, y)], adverts [(t, id, rssi)]) in the log's order."""
    with open(site_path) as f:
        site = json.load(f)
    beacons = {b["id"]: (b["x_m"], b["y_m"]) for b in site["beacons"]}
    truth, adverts = [], []
    with open(log_path) as f:
        for line in f:
            if line.startswith("#") or line.startswith("t_s"):
                continue
            p = line.rstrip("\n").split(",")
            if p[1] == "truth_pos":
                truth.append((float(p[0]), float(p[2]), float(p[3])))
            elif p[1] == "advert":
                adverts.append((float(p[0]), p[2], float(p[3])))
    return beacons, truth, adverts
