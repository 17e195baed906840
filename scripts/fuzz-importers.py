#!/usr/bin/env python3
"""Mutation fuzz of `indoorfuse import` on the public datasets.

For each dataset folder found under --data, copies it to a scratch folder, damages one of its
files (truncation, a bad field, a dropped line, a garbage line, an empty file, a NaN), runs the
importer on the copy and checks the outcome: success, or a clean refusal (exit 1 or 2) whose
message names file:line. A crash (a signal), a hang or a refusal without a location is reported.

    scripts/fuzz-importers.py [--data ../shared/data] [--iterations 5] [--seed 1] [--bin build/bin/indoorfuse]

Exit status: 0 when every case was clean, 1 otherwise, 2 when nothing could be run.
"""
import argparse
import os
import random
import shutil
import subprocess
import sys
import tempfile

FORMATS = {
    "navigine-pedometer-logs": "navigine-steps",
    "oxford-step-counter": "oxford-steps",
    "mpu6050-imu-calibration": "mpu6050-calib",
    "xio-fusion-sample": "xio-fusion",
    "ng-ble-rss-distance": "ng-rss-distance",
    "ilc2020-sample": "ilc2020",
    "ipin2023-track3": "ipin2023",
    "kolakowski-ble-rss-flat": "kolakowski",
    "position-annotated-ble-rssi": "position-annotated",
    "uji-ble-rss": "uji-ble",
}
KINDS = ["truncate", "field", "drop-line", "garbage-line", "empty", "nan"]


def damage(data: bytes, kind: str, rnd: random.Random) -> bytes:
    lines = data.split(b"\n")
    if kind == "truncate":
        return data[: rnd.randrange(len(data) + 1)]
    if kind == "empty":
        return b""
    if kind == "garbage-line":
        junk = bytes(rnd.randrange(256) for _ in range(rnd.randrange(1, 80)))
        lines.insert(rnd.randrange(len(lines) + 1), junk)
        return b"\n".join(lines)
    if len(lines) < 2:
        return data[: len(data) // 2]
    k = rnd.randrange(len(lines))
    if kind == "drop-line":
        del lines[k]
    elif kind == "nan":
        lines[k] = lines[k].replace(b"1", b"nan", 1)
    else:  # field
        sep = rnd.choice([b",", b";", b" ", b"\t"])
        parts = lines[k].split(sep)
        parts[rnd.randrange(len(parts))] = rnd.choice([b"abc", b"", b"1e999", b"-", b"9" * 40])
        lines[k] = sep.join(parts)
    return b"\n".join(lines)


def main() -> int:
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=os.path.join(root, "..", "shared", "data"))
    ap.add_argument("--iterations", type=int, default=5, help="damaged copies per dataset")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bin", default=os.path.join(root, "build", "bin", "indoorfuse"))
    args = ap.parse_args()
    if not os.access(args.bin, os.X_OK):
        print(f"fuzz-importers: {args.bin} not built (make build)", file=sys.stderr)
        return 2
    rnd = random.Random(args.seed)
    ran = bad = 0
    with tempfile.TemporaryDirectory() as scratch:
        for folder, fmt in FORMATS.items():
            src = os.path.join(args.data, folder)
            if not os.path.isdir(src):
                print(f"fuzz-importers: DATA MISSING: {src} (skipped)", file=sys.stderr)
                continue
            files = [os.path.relpath(os.path.join(d, f), src) for d, _, fs in os.walk(src) for f in fs
                     if not f.endswith(".md") and os.path.getsize(os.path.join(d, f)) < 30e6]
            for _ in range(args.iterations):
                work = os.path.join(scratch, folder)
                shutil.rmtree(work, ignore_errors=True)
                shutil.copytree(src, work)
                victim = os.path.join(work, rnd.choice(files))
                kind = rnd.choice(KINDS)
                with open(victim, "rb") as f:
                    data = f.read()
                with open(victim, "wb") as f:
                    f.write(damage(data, kind, rnd))
                out = os.path.join(scratch, "out-" + folder)
                shutil.rmtree(out, ignore_errors=True)
                cmd = [args.bin, "import", fmt, "--input", work, "--out", out, "--site-out", out + ".site.json"]
                ran += 1
                try:
                    p = subprocess.run(cmd, capture_output=True, timeout=300)
                except subprocess.TimeoutExpired:
                    bad += 1
                    print(f"HANG  {folder} {kind} {os.path.relpath(victim, work)}")
                    continue
                last = (p.stderr.decode(errors="replace").strip().splitlines() or [""])[-1]
                case = f"{folder} {kind} {os.path.relpath(victim, work)}"
                if p.returncode not in (0, 1, 2):
                    bad += 1
                    print(f"CRASH {case}: exit {p.returncode} {last}")
                elif p.returncode != 0 and ":" not in last:
                    bad += 1
                    print(f"NOLOC {case}: {last}")
    if ran == 0:
        print("fuzz-importers: no dataset found", file=sys.stderr)
        return 2
    print(f"fuzz-importers: {ran} damaged copies, {bad} bad outcomes")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
