#!/bin/bash
# Browser tests of the HTML reports: each case makes a page with the CLI and checks it in
# headless Chromium (check_report.mjs). Exit 77 (ctest: skipped) when Chromium or playwright-core
# is missing, loudly; under CI=true a missing browser fails instead.
#
#   report_test.sh CASE CLI WORK_DIR DATA_DIR
set -euo pipefail
case_name=$1
cli=$2
work=$3/$case_name
data=${INDOORFUSE_DATA_DIR:-$4}
here=$(cd "$(dirname "$0")" && pwd)
check() { node "$here/check_report.mjs" "$@"; }

missing=""
[ -x "${CHROMIUM:-/usr/bin/chromium}" ] || missing="$missing chromium (apt-get install chromium)"
command -v node > /dev/null || missing="$missing node (apt-get install nodejs)"
[ -d "$here/node_modules/playwright-core" ] || missing="$missing playwright-core (npm ci --prefix tests/browser)"
if [ -n "$missing" ]; then
  echo "BROWSER TEST SKIPPED: missing$missing; make test installs them (scripts/install-deps.sh)" >&2
  if [ "${CI:-}" = "true" ]; then exit 1; fi
  exit 77
fi

rm -rf "$work"
mkdir -p "$work"
cd "$work"

simulate() {  # scenario -> NAME.log, NAME.site.json
  "$cli" simulate --scenario "$1" --seed 3 --out "$1.log" --site-out "$1.site.json" > /dev/null
}

case "$case_name" in
  report)
    # Given tracks and tracks run here, particle clouds; every track's vertices counted.
    simulate fc132
    "$cli" run --site fc132.site.json --log fc132.log --mode lsq --out lsq.csv > /dev/null
    "$cli" run --site fc132.site.json --log fc132.log --mode pdr --out pdr.csv > /dev/null
    "$cli" report --site fc132.site.json --log fc132.log --track lsq.csv --label lsq --track pdr.csv \
      --label "dead reckoning" --mode best --particles-every 25 --out report.html
    grep -q 'class="particles"' report.html || { echo "no particle cloud on the page" >&2; exit 1; }
    check --html report.html --log fc132.log --track lsq=lsq.csv --track "dead reckoning=pdr.csv" \
      --labels "lsq,dead reckoning,best" --sections 1 --screenshot report.png
    ;;
  run)
    simulate multi-room
    "$cli" run --site multi-room.site.json --log multi-room.log --mode best --out best.csv \
      --report run.html > /dev/null
    check --html run.html --log multi-room.log --track best=best.csv --labels best --sections 1
    ;;
  demo)
    "$cli" demo --runs 1 --scenario fc132 --scenario multi-room --report demo.html > /dev/null
    check --html demo.html --sections 2 --labels "lsq,lsq-omega,pdr,seed-kf,seed-pf,best"
    ;;
  accuracy)
    if [ ! -d "$data" ]; then
      echo "DATA MISSING: $data (the accuracy report's browser test is skipped)" >&2
      if [ "${CI:-}" = "true" ]; then exit 1; fi
      exit 77
    fi
    "$cli" bench accuracy --data "$data" --json --report accuracy.html > rows.json 2> /dev/null || true
    [ -s accuracy.html ] || { echo "bench accuracy wrote no report" >&2; exit 1; }
    rows=$(python3 -c 'import json,sys; print(len(json.load(open("rows.json"))))')
    check --html accuracy.html --bars "$rows" --sections 1
    ;;
  long)
    # One hour at 10 Hz: decimated for drawing, said so on the page, under 5 MB.
    python3 - << 'EOF'
import math
with open("long.log", "w") as log, open("long.csv", "w") as csv:
    log.write("# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n")
    csv.write("t_s,x_m,y_m,status,source,cov_xx_m2,cov_xy_m2,cov_yy_m2\n")
    for k in range(36001):
        t = k * 0.1
        x, y = 5 + 4 * math.cos(t / 30), 5 + 4 * math.sin(t / 30)
        log.write(f"{t:.3f},truth_pos,{x:.4f},{y:.4f},,\n")
        csv.write(f"{t:.3f},{x + 0.3 * math.sin(t):.4f},{y + 0.3 * math.cos(t):.4f},ok,fix,0.1,0,0.1\n")
with open("long.site.json", "w") as f:
    f.write('{"beacons": [{"id": "a", "x_m": 0, "y_m": 0}, {"id": "b", "x_m": 10, "y_m": 0}, {"id": "c", "x_m": 5, "y_m": 10}]}\n')
EOF
    "$cli" report --site long.site.json --log long.log --track long.csv --label hour --out long.html > /dev/null
    check --html long.html --log long.log --track hour=long.csv --labels hour --decimated
    ;;
  broken)
    # The checker itself fails on a broken page: a script error, a path short of one vertex,
    # and an empty page.
    simulate fc132
    "$cli" run --site fc132.site.json --log fc132.log --mode lsq --out lsq.csv --report good.html > /dev/null
    check --html good.html --log fc132.log --track lsq=lsq.csv
    sed 's|</body>|<script>notDefined()</script></body>|' good.html > script-error.html
    python3 - << 'EOF'
import re
s = open("good.html").read()
s = re.sub(r'(class="track"[^>]* d="M[-\d. ]+) L[-\d.]+ [-\d.]+', r'\1', s, count=1)
open("short-path.html", "w").write(s)
open("empty.html", "w").write('<!DOCTYPE html><html><body><section class="report-section"><h2>x</h2></section></body></html>')
EOF
    for page in script-error short-path empty; do
      rc=0
      check --html "$page.html" --log fc132.log --track lsq=lsq.csv 2> "$page.err" || rc=$?
      [ "$rc" -ne 0 ] || { echo "the checker passed the broken page $page.html" >&2; exit 1; }
      [ "$rc" -eq 1 ] || { echo "the checker could not run on $page.html (exit $rc)" >&2; cat "$page.err" >&2; exit 1; }
    done
    ;;
  *)
    echo "unknown case $case_name" >&2
    exit 2
    ;;
esac
echo "browser test $case_name: passed"
