#!/bin/bash
# Regenerates docs/img/report.png, the README's picture of an HTML report: the fc132 scenario
# (seed 2001, a scored seed) run in lsq, pdr and best, drawn by `indoorfuse report` and rendered by headless
# Chromium. Run from the source tree after `make build`:  scripts/report-screenshot.sh
set -euo pipefail
cd "$(dirname "$0")/.."
cli=$(realpath "${INDOORFUSE_CLI:-build/bin/indoorfuse}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
(
  cd "$work"
  "$cli" simulate --scenario fc132 --seed 2001 --out fc132.log --site-out fc132.site.json > /dev/null
  "$cli" report --site fc132.site.json --log fc132.log --mode lsq --mode pdr --mode best --out report.html > /dev/null
)
chromium --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=900,1280 \
  --screenshot="$work/report.png" "file://$work/report.html" > /dev/null 2>&1
mkdir -p docs/img
mv "$work/report.png" docs/img/report.png
echo "docs/img/report.png ($(stat -c %s docs/img/report.png) bytes)"
