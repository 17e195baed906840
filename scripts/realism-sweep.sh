#!/bin/sh
# The realism check's sweep (docs/simulation.md): one walker/IMU model for both of the seed's
# rooms, its per-turn heading error (the IMU's yaw_scale_error) swept, each value run over many
# seeded runs so that the figures are the simulator's expectation rather than one draw of six.
# Prints, per value, the seed-protocol means (first 200 estimates per run) of PDR in FC-112
# (seed Table 9) and of the seed's KF and PF in FC-132 (Tables 10, 11), then the score of a
# position drawn at random on each room's loop.
#
#   scripts/realism-sweep.sh [RUNS] [VALUES...]     (defaults: 48 runs; 0.025 0.05 0.08 0.12 0.16)
#
# Needs build/bin/indoorfuse (make build). About 20 s per value at 48 runs on 2 cores.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
bin="$root/build/bin/indoorfuse"
[ -x "$bin" ] || { echo "realism-sweep: $bin not built (run make build)" >&2; exit 1; }
runs=${1:-48}
[ $# -gt 0 ] && shift
values=${*:-0.025 0.05 0.08 0.12 0.16}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

printf '%-16s %14s %16s %16s %14s\n' "yaw_scale_error" "fc112 pdr" "fc132 seed-kf" "fc132 seed-pf" "fc132 best"
printf '%-16s %14s %16s %16s %14s\n' "(seed tables)" "4.54-5.70" "1.36-2.13" "1.00-2.09" "-"
for v in $values; do
  dir="$work/$v"
  mkdir -p "$dir"
  for sc in fc112 fc132; do
    # The scenario with its IMU's yaw_scale_error overridden (the first brace opens the object).
    sed "0,/{/s//{ \"imu\": { \"yaw_scale_error\": $v },/" "$root/scenarios/$sc.json" > "$dir/$sc.json"
  done
  "$bin" demo --runs "$runs" --scenario-dir "$dir" --scenario fc112 --scenario fc132 2>/dev/null |
    awk -v v="$v" '
      /^fc112$/ { sc = "fc112" } /^fc132$/ { sc = "fc132" }
      sc == "fc112" && $1 == "pdr" { pdr = $9 }
      sc == "fc132" && $1 == "seed-kf" { kf = $9 }
      sc == "fc132" && $1 == "seed-pf" { pf = $9 }
      sc == "fc132" && $1 == "best" && $2 ~ /^[0-9]+$/ { best = $9 }
      END { printf "%-16s %14s %16s %16s %14s\n", v, pdr, kf, pf, best }'
done

# A position drawn at random on the loop, against the walker's true position (also at random on
# it): the error of an estimate that has lost all track of the walker.
awk 'BEGIN {
  srand(1)
  split("8.40 6.15 3.50 4.60", r, " ")
  for (k = 0; k < 2; ++k) {
    a = r[2 * k + 1]; b = r[2 * k + 2]; sum = 0; n = 200000
    for (i = 0; i < n; ++i) {
      for (j = 0; j < 2; ++j) {
        s = rand() * 2 * (a + b)
        if (s < a) { x[j] = s; y[j] = 0 }
        else if (s < a + b) { x[j] = a; y[j] = s - a }
        else if (s < 2 * a + b) { x[j] = 2 * a + b - s; y[j] = b }
        else { x[j] = 0; y[j] = 2 * (a + b) - s }
      }
      sum += sqrt((x[0] - x[1]) ^ 2 + (y[0] - y[1]) ^ 2)
    }
    printf "random position on the %s x %s m loop: mean error %.2f m\n", a, b, sum / n
  }
}'
