#!/bin/bash
# Regenerates the golden tracks in tests/data/ (tests/data/README.md): one per mode and preset
# with 500 particles, and the device track with the device's 5000. Run after `make build`, from
# anywhere; review the diff and say in the commit why the numbers moved.
set -euo pipefail
cd "$(dirname "$0")/.."
cli=${INDOORFUSE_CLI:-build/bin/indoorfuse}
data=tests/data
for mode in lsq pdr kf pf seed-kf seed-pf best; do
  rm -f "$data/golden.$mode.track.csv"
  "$cli" run --site "$data/golden.site.json" --log "$data/golden.log" --mode "$mode" \
      --particles 500 --seed 1 --start truth --out "$data/golden.$mode.track.csv" > /dev/null
done
rm -f "$data/device.best.track.csv"
"$cli" run --site "$data/golden.site.json" --log "$data/golden.log" --mode best \
    --particles 5000 --seed 1 --start truth --out "$data/device.best.track.csv" > /dev/null
echo "golden tracks regenerated in $data/ (git diff --stat $data)"
