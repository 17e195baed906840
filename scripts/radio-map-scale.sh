#!/bin/bash
# How long a large radio-map survey takes to build (docs/decisions/0020-radio-map-likelihood.md):
# generates a site of 50 beacons over 100 x 60 m with a survey every metre (each spot hearing
# the beacons within 25 m, log-distance RSSI with 4 dB of noise: about 75,000 readings), then
# times `indoorfuse run` on a one-advert log with the map in use and with "use": false.
#
#   scripts/radio-map-scale.sh [build/bin/indoorfuse]
set -euo pipefail
cd "$(dirname "$0")/.."
cli=${1:-build/bin/indoorfuse}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
python3 - "$tmp" <<'PY'
import json, math, random, sys
out = sys.argv[1]
random.seed(1)
beacons = [{"id": f"b{i}", "x_m": random.uniform(0, 100), "y_m": random.uniform(0, 60),
            "rssi_at_1m_dbm": -59, "path_loss_exponent": 2} for i in range(50)]
points = []
for x in range(101):
    for y in range(61):
        rssi = {}
        for b in beacons:
            d = math.hypot(x - b["x_m"], y - b["y_m"])
            if d < 25:
                rssi[b["id"]] = round(-59 - 20 * math.log10(max(d, 0.5)) + random.gauss(0, 4), 1)
        if rssi:
            points.append({"x_m": x, "y_m": y, "rssi": rssi})
site = {"beacons": beacons, "bounds": {"min_x_m": 0, "min_y_m": 0, "max_x_m": 100, "max_y_m": 60},
        "radio_map": {"points": points}}
json.dump(site, open(f"{out}/map.site.json", "w"))
site["radio_map"]["use"] = False
json.dump(site, open(f"{out}/off.site.json", "w"))
print(f"{len(points)} survey spots, {sum(len(p['rssi']) for p in points)} readings")
PY
printf '# indoorfuse event log v1\nt_s,type,v1,v2,v3,v4\n0.5,advert,b1,-60,,\n1.0,scan_end,,,,\n' > "$tmp/one.log"
for s in map off; do
  start=$(date +%s.%N)
  "$cli" run --site "$tmp/$s.site.json" --log "$tmp/one.log" --mode best --json > "$tmp/$s.json"
  end=$(date +%s.%N)
  python3 -c "print(f'$s: {$end - $start:.2f} s wall clock')"
done
python3 -c "import json; print('map as built:', json.load(open('$tmp/map.json'))['radio_map'])"
