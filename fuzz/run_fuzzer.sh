#!/bin/bash
# Runs one libFuzzer harness on a seed corpus of the project's own files: a fixed number of
# executions from a fixed seed (-seed=1), so that CI repeats exactly the run verified before a
# commit, capped at SECONDS on a slow machine (which then runs a prefix of the same sequence).
# A longer or differently seeded run is for looking (docs/reliability.md), not for the gate.
#   run_fuzzer.sh HARNESS NAME CORPUS_ROOT SOURCE_DIR SECONDS
# Fails (exit non-zero) on any finding: libFuzzer writes the input as crash-*/leak-*/timeout-*
# into the corpus folder; turn it into a regression test (docs/reliability.md).
set -euo pipefail
harness=$1 name=$2 root=$3 src=$4 seconds=$5
corpus=$root/$name
mkdir -p "$corpus"
seed() { for f in "$@"; do [ -f "$f" ] && cp "$f" "$corpus/seed-$(basename "$f")"; done; return 0; }
case "$name" in
  event_log) head -c 20000 "$src/tests/data/golden.log" > "$corpus/seed-golden-head.log" ;;
  site) seed "$src/tests/data/golden.site.json" ;;
  config) seed "$src"/presets/*.json ;;
  scenario) seed "$src"/scenarios/*.json "$src/tests/data/golden-scenario.json" ;;
  site_image)
    bin=$(dirname "$harness")/../bin/indoorfuse
    [ -x "$bin" ] || bin=$(dirname "$harness")/../../bin/indoorfuse
    if [ -x "$bin" ]; then "$bin" site --compile "$src/tests/data/golden.site.json" --out "$corpus/seed.bin" > /dev/null 2>&1 || true; fi ;;
  serve_message)
    printf 'espresense/devices/phone:1/a\n{"id": "phone:1", "rssi": -61, "indoorfuse_t_s": 1.0}' > "$corpus/seed-1"
    printf 'espresense/devices/node:b/a\n{"id": "node:b", "rssi": -70}' > "$corpus/seed-2"
    printf 'espresense/rooms/a/status\nonline' > "$corpus/seed-3" ;;
  import)
    # First byte: the format's index; then a few lines of the project's own test files.
    for f in "$src/tests/data/golden.log" "$src/tests/data/golden.best.track.csv"; do
      for i in 0 1 2 3 4 5 6 7 8 9 10 11; do
        { printf "\\x$(printf %02x "$i")"; head -c 3000 "$f"; } > "$corpus/seed-$i-$(basename "$f")"
      done
    done ;;
esac
case "$name" in
  event_log | scenario) runs=6000 ;;  # each input replayed / simulated
  import) runs=15000 ;;
  *) runs=30000 ;;
esac
cd "$corpus"
ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1} "$harness" -seed=1 -runs="$runs" -max_total_time="$seconds" -timeout=10 \
  -rss_limit_mb=2048 -max_len=65536 -print_final_stats=1 "$corpus" 2>&1 | tail -25
status=${PIPESTATUS[0]}
if ls "$corpus"/crash-* "$corpus"/leak-* "$corpus"/timeout-* "$corpus"/oom-* > /dev/null 2>&1; then
  echo "fuzz.$name: FINDING kept in $corpus" >&2
  exit 1
fi
exit "$status"
