#!/usr/bin/env python3
"""Cost per megabyte of every indoorfuse reader, on real and on hostile input.

Each case runs one command on one input and records its wall time and peak resident memory
(the child's own maximum RSS, from wait4). Three kinds of case:

  scaled   a generated input at two sizes: the cost per MB is the slope between them, which
           stays flat when the reader is linear in its input;
  dataset  an importer on a public dataset folder under --data (one size: what a user has);
  hostile  an input whose values, not its size, would make a reader work without bound
           (a line of commas, a timestamp a day or 30 years ahead, a step count of 1e10): each
           must end in a refusal or a result at the same per-MB cost as ordinary input.

    scripts/reader-cost.py [--data ../shared/data] [--bin build/bin/indoorfuse] [--json]

Prints a Markdown table (docs/reliability.md quotes it). Exit status: 0 when every hostile case
stayed within its bounds (2 s and 300 MB of RSS above the binary's baseline), 1 otherwise,
2 when the binary is missing.
"""
import argparse
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time

HOSTILE_SECONDS = 2.0
HOSTILE_EXTRA_MIB = 300.0


GNU_TIME = "/usr/bin/time"  # Debian package `time`


def measure(cmd):
    """(seconds, peak RSS in MiB, exit status, last stderr line) of one command.

    The peak is GNU time's %M: a child forked straight from this script would start from the
    script's own high-water mark (Linux keeps it across exec), so it is taken one process away."""
    with tempfile.NamedTemporaryFile("r") as rss:
        start = time.monotonic()
        p = subprocess.run([GNU_TIME, "-q", "-o", rss.name, "-f", "%M"] + cmd,
                           stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
        seconds = time.monotonic() - start
        kib = float((rss.read().strip().splitlines() or ["0"])[-1])
    last = (p.stderr.decode(errors="replace").strip().splitlines() or [""])[-1]
    return seconds, kib / 1024.0, p.returncode, last[:160]


def size_mib(path):
    if os.path.isdir(path):
        return sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(path) for f in fs) / 2**20
    return os.path.getsize(path) / 2**20


# ---- generated inputs -------------------------------------------------------------------------

def event_log(path, seconds, gap_at=None, gap_s=0.0):
    """A walk-like log: accel and gyro at 100 Hz, a quaternion at 100 Hz, adverts from three
    beacons and a scan end every second, truth every 0.5 s. Optionally a clock gap."""
    with open(path, "w") as f:
        f.write("# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n")
        offset = 0.0
        for i in range(int(seconds * 100)):
            t = i / 100.0
            if gap_at is not None and t >= gap_at:
                offset = gap_s
            t += offset
            az = 9.81 + 1.5 * ((i % 55) / 27.5 - 1.0)
            f.write(f"{t:.6f},accel,0.1,0.05,{az:.4f},\n{t:.6f},gyro,0.001,0.002,0.01,\n"
                    f"{t:.6f},quat,1,0,0,0\n")
            if i % 50 == 0:
                f.write(f"{t:.6f},truth_pos,{(i % 400) / 100.0:.3f},1.0,,\n")
            if i % 100 == 99:
                for b in range(3):
                    f.write(f"{t:.6f},advert,b{b},{-60 - b},,\n")
                f.write(f"{t:.6f},scan_end,,,,\n")


def site(path, beacons):
    doc = {"beacons": [{"id": f"b{i}", "x_m": (i % 100) * 0.5, "y_m": (i // 100) * 0.5,
                        "rssi_at_1m_dbm": -59.0, "path_loss_exponent": 2.0} for i in range(beacons)],
           "bounds": {"min_x_m": -1, "min_y_m": -1, "max_x_m": 51, "max_y_m": beacons / 200 + 1}}
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)


def track(path, rows):
    with open(path, "w") as f:
        f.write("t_s,x_m,y_m,status\n")
        for i in range(rows):
            f.write(f"{i / 10.0:.3f},{(i % 40) / 10.0:.3f},1.000,ok\n")


def rss_table(path, seconds):
    with open(path, "w") as f:
        f.write("t_s,beacon_id,rssi_dbm,x_m,y_m\n")
        for i in range(int(seconds * 10)):
            f.write(f"{i / 10.0:.2f},b{i % 3},{-60 - i % 7},{(i % 40) / 10.0:.2f},1.0\n")


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.environ.get("INDOORFUSE_DATA_DIR", os.path.join(root, "..", "shared", "data")))
    ap.add_argument("--bin", default=os.path.join(root, "build", "bin", "indoorfuse"))
    ap.add_argument("--json", action="store_true", help="print the rows as JSON")
    args = ap.parse_args()
    if not os.access(args.bin, os.X_OK):
        print(f"reader-cost: {args.bin} not built (make build)", file=sys.stderr)
        return 2
    if not os.access(GNU_TIME, os.X_OK):
        print(f"reader-cost: {GNU_TIME} missing (apt-get install time)", file=sys.stderr)
        return 2
    b = args.bin
    rows = []
    bad = 0
    with tempfile.TemporaryDirectory() as tmp:
        j = lambda name: os.path.join(tmp, name)
        baseline = measure([b, "--help"])[1]
        one_track = j("one.csv")
        track(one_track, 1)
        small_site = j("site3.json")
        site(small_site, 3)
        ranges = j("ranges.csv")
        with open(ranges, "w") as f:
            f.write("t_s,beacon_id,range_m\n0,b0,1\n0,b1,1\n0,b2,1\n")

        # scaled: two sizes each, cost per MB from the slope
        scaled = [
            ("event log (`eval --truth`)", lambda p, k: event_log(p, 600 * k), lambda p: [b, "eval", "--truth", p, "--track", one_track]),
            ("track CSV (`eval --track`)", lambda p, k: track(p, 120000 * k), None),
            ("site JSON (`trilaterate --site`)", lambda p, k: site(p, 20000 * k), lambda p: [b, "trilaterate", "--site", p, "--ranges", ranges]),
            ("RSSI table (`import rss-table`)", lambda p, k: rss_table(p, 20000 * k), lambda p: [b, "import", "rss-table", "--input", p, "--out", p + ".log"]),
        ]
        truth_for_track = j("truth.log")
        event_log(truth_for_track, 60)
        for name, make, cmd in scaled:
            pts = []
            for k in (1, 4):
                p = j(f"scaled{k}.in")
                make(p, k)
                c = cmd(p) if cmd else [b, "eval", "--truth", truth_for_track, "--track", p]
                s, rss, rc, last = measure(c)
                pts.append((size_mib(p), s, rss, rc, last))
            (m1, s1, r1, rc1, l1), (m4, s4, r4, rc4, l4) = pts
            slope_s = (s4 - s1) / (m4 - m1)
            slope_m = (r4 - r1) / (m4 - m1)
            ok = rc1 == 0 and rc4 == 0
            rows.append({"case": "scaled", "reader": name, "mib": round(m4, 1), "seconds": round(s4, 3),
                         "peak_rss_mib": round(r4, 1), "s_per_mib": round(slope_s, 4),
                         "rss_mib_per_mib": round(slope_m, 2), "exit": rc4, "note": "" if ok else (l1 or l4)})
            bad += 0 if ok else 1

        # dataset: each importer on its public folder
        datasets = [
            ("navigine-pedometer-logs", "navigine-steps"), ("oxford-step-counter", "oxford-steps"),
            ("mpu6050-imu-calibration", "mpu6050-calib"), ("xio-fusion-sample", "xio-fusion"),
            ("ng-ble-rss-distance", "ng-rss-distance"), ("ilc2020-sample", "ilc2020"),
            ("ipin2023-track3", "ipin2023"), ("kolakowski-ble-rss-flat", "kolakowski"),
            ("position-annotated-ble-rssi", "position-annotated"), ("uji-ble-rss", "uji-ble"),
        ]
        for folder, fmt in datasets:
            src = os.path.join(args.data, folder)
            if not os.path.isdir(src):
                print(f"reader-cost: DATA MISSING: {src} (row skipped)", file=sys.stderr)
                continue
            out = j("out-" + fmt)
            s, rss, rc, last = measure([b, "import", fmt, "--input", src, "--out", out + "/", "--site-out", out + ".site.json"])
            mib = size_mib(src)
            rows.append({"case": "dataset", "reader": f"`import {fmt}`", "mib": round(mib, 1), "seconds": round(s, 3),
                         "peak_rss_mib": round(rss, 1), "s_per_mib": round(s / mib, 4),
                         "rss_mib_per_mib": round((rss - baseline) / mib, 2), "exit": rc,
                         "note": "" if rc == 0 else last})

        # hostile: values that would make work without bound
        commas = "," * (10 * 2**20)
        hostile = []
        p = j("commas.log")
        with open(p, "w") as f:
            f.write("# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n" + commas + "\n")
        hostile.append(("event log: one 10 MiB line of commas", p, [b, "eval", "--truth", p, "--track", one_track], 2))
        p = j("commas.csv")
        with open(p, "w") as f:
            f.write("t_s,beacon_id,rssi_dbm\n" + commas + "\n")
        hostile.append(("RSSI table: one 10 MiB line of commas", p, [b, "import", "rss-table", "--input", p, "--out", p + ".log"], 2))
        p = j("day-gap.log")
        event_log(p, 120, gap_at=60, gap_s=86400)
        hostile.append(("event log with a one-day clock jump, replayed in `best`", p,
                        [b, "run", "--log", p, "--site", small_site, "--mode", "best"], 0))
        p = j("era-gap.log")
        event_log(p, 120, gap_at=60, gap_s=1e9)
        hostile.append(("event log with a 30-year clock jump, replayed in `best`", p,
                        [b, "run", "--log", p, "--site", small_site, "--mode", "best"], 0))
        ipin = os.path.join(args.data, "ipin2023-track3")
        if os.path.isdir(ipin):
            work = j("ipin-gap")
            shutil.copytree(ipin, work)
            logs = sorted(os.listdir(os.path.join(work, "logfiles")))
            with open(os.path.join(work, "logfiles", logs[0]), "a") as f:
                f.write("ACCE;1000000000.000;1000000000.000;0.1;0.2;9.8;3\n")
            hostile.append(("IPIN log ending 1e9 s after its start (`import ipin2023`)", work,
                            [b, "import", "ipin2023", "--input", work, "--out", j("ipin-gap-out") + "/"], 0))
        p = j("oxford")
        os.makedirs(p)
        with open(os.path.join(p, "user9_hand_1.csv"), "w") as f:  # the validation layout
            f.write("".join(f"{1000000000 + i * 10000000},0.1,0.2,9.8,0,0,0\n" for i in range(2000)))
            f.write("1020000000000,0.1,0.2,9.8,0,10000000000,0\n")
        hostile.append(("Oxford step count of 1e10 (`import oxford-steps`)", p,
                        [b, "import", "oxford-steps", "--input", p, "--out", j("oxford-out") + "/"], 2))
        p = j("huge-config.json")
        with open(p, "w") as f:
            f.write("{" + " " * (10 * 2**20) + "\"pf\": {\"particles\": 1e300}}")
        hostile.append(("engine config padded to 10 MiB with a count of 1e300 (`config`)", p, [b, "config", "--config", p, "--print"], 2))

        for name, path, cmd, want in hostile:
            s, rss, rc, last = measure(cmd)
            ok = rc == want and s <= HOSTILE_SECONDS and rss - baseline <= HOSTILE_EXTRA_MIB
            bad += 0 if ok else 1
            rows.append({"case": "hostile", "reader": name, "mib": round(size_mib(path), 1), "seconds": round(s, 3),
                         "peak_rss_mib": round(rss, 1), "s_per_mib": None, "rss_mib_per_mib": None, "exit": rc,
                         "note": ("" if ok else "OUT OF BOUNDS: ") + (last if rc else "")})

    if args.json:
        print(json.dumps({"baseline_rss_mib": round(baseline, 1), "rows": rows}, indent=1))
    else:
        print(f"Binary's own peak RSS (`--help`): {baseline:.1f} MiB.\n")
        print("| case | reader | input MiB | s | peak RSS MiB | s / MiB | RSS MiB / MiB | exit | outcome |")
        print("| --- | --- | ---: | ---: | ---: | ---: | ---: | ---: | --- |")
        for r in rows:
            f = lambda v, fmt: "" if v is None else format(v, fmt)
            print(f"| {r['case']} | {r['reader']} | {r['mib']:.1f} | {r['seconds']:.3f} | {r['peak_rss_mib']:.1f} | "
                  f"{f(r['s_per_mib'], '.4f')} | {f(r['rss_mib_per_mib'], '.2f')} | {r['exit']} | {r['note']} |")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
