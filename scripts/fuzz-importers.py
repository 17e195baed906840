#!/usr/bin/env python3
"""Mutation fuzz of `indoorfuse import` on the public datasets.

For each dataset folder found under --data, copies it to a scratch folder, damages one of its
files (truncation, a bad field, a dropped line, a garbage line, an empty file, a NaN, a huge but
finite value, a timestamp jumped far ahead), runs the importer on the copy and checks the
outcome. Clean outcomes are exactly two: exit 0 with outputs that hold no nan or inf, or exit 2
with a last line 'indoorfuse import: PATH[:LINE]: reason' where PATH exists under the damaged
copy. Anything else is reported: a crash (a signal), a hang, another exit status, a refusal
that does not name an existing file, a non-finite number in an output.

    scripts/fuzz-importers.py [--data ../shared/data] [--iterations 5] [--seed 1] [--bin build/bin/indoorfuse]

Exit status: 0 when every case was clean, 1 otherwise (or when a dataset is missing under
CI=true), 2 when nothing could be run.
"""
import argparse
import os
import random
import re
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
KINDS = ["truncate", "field", "drop-line", "garbage-line", "empty", "nan", "huge", "time-jump"]
REFUSAL = re.compile(r"^indoorfuse import: (/[^\n]*?)(?::(\d+))?: \S")
NON_FINITE = re.compile(rb"(^|[,;\t ])[-+]?(nan|inf|infinity)([,;\t \r]|$)", re.IGNORECASE | re.MULTILINE)
NUMBER = re.compile(rb"[-+]?\d+\.?\d*(?:[eE][-+]?\d+)?")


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
    elif kind in ("huge", "time-jump"):
        # A number of the line replaced by a finite value no sensor gives (huge), or its first
        # number (the time, in every format here) moved a day to 30 years ahead (time-jump).
        found = list(NUMBER.finditer(lines[k]))
        if found:
            m = rnd.choice(found) if kind == "huge" else found[0]
            if kind == "huge":
                value = rnd.choice([b"1e300", b"-1e300", b"3.5e38", b"1e19", b"9223372036854775808", b"1e-320"])
            else:
                value = repr(float(m.group()) + rnd.choice([86400, 86400e3, 1e9, 1e12])).encode()
            lines[k] = lines[k][: m.start()] + value + lines[k][m.end():]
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
    ap.add_argument("--data", default=os.environ.get("INDOORFUSE_DATA_DIR", os.path.join(root, "..", "shared", "data")))
    ap.add_argument("--iterations", type=int, default=5, help="damaged copies per dataset")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--bin", default=os.path.join(root, "build", "bin", "indoorfuse"))
    args = ap.parse_args()
    if not os.access(args.bin, os.X_OK):
        print(f"fuzz-importers: {args.bin} not built (make build)", file=sys.stderr)
        return 2
    rnd = random.Random(args.seed)
    ran = bad = missing = 0
    with tempfile.TemporaryDirectory() as scratch:
        for folder, fmt in FORMATS.items():
            src = os.path.join(args.data, folder)
            if not os.path.isdir(src):
                print(f"fuzz-importers: DATA MISSING: {src} (skipped)", file=sys.stderr)
                missing += 1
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
                last = (p.stderr.decode(errors="replace").strip().split("\n") or [""])[-1]
                case = f"{folder} {kind} {os.path.relpath(victim, work)}"
                if p.returncode == 0:
                    outputs = [os.path.join(d, f) for d, _, fs in os.walk(out) for f in fs]
                    outputs += [out + ".site.json"] if os.path.exists(out + ".site.json") else []
                    for o in outputs:
                        with open(o, "rb") as f:
                            hit = NON_FINITE.search(f.read())
                        if hit:
                            bad += 1
                            print(f"NONFINITE {case}: {os.path.basename(o)} holds '{hit.group().strip().decode()}'")
                            break
                elif p.returncode != 2:
                    bad += 1
                    print(f"EXIT{p.returncode} {case}: {last}")
                else:
                    m = REFUSAL.match(last)
                    if not m or not os.path.exists(m.group(1)) or not os.path.abspath(m.group(1)).startswith(work):
                        bad += 1
                        print(f"NOLOC {case}: {last}")
    if ran == 0:
        print("fuzz-importers: no dataset found", file=sys.stderr)
        return 2
    print(f"fuzz-importers: {ran} damaged copies, {bad} bad outcomes")
    if missing and os.environ.get("CI") == "true":
        print(f"fuzz-importers: {missing} datasets missing under CI=true", file=sys.stderr)
        return 1
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
