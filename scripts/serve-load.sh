#!/bin/bash
# Load benchmark of indoorfuse serve (docs/benchmarks.md): Mosquitto on a free loopback port,
# the service pinned to core 0, the load generator (build/bin/indoorfuse_serve_load) on core 1:
# DEVICES devices x NODES nodes x 1 message per second for DURATION seconds. Prints one JSON
# object: the generator's end-to-end latency (burst sent -> position received back), the
# service's own metrics, its CPU share and peak RSS, and whether nothing was lost
# (messages sent == messages in == accepted + rejected).
#   scripts/serve-load.sh [DEVICES 1000] [NODES 8] [DURATION 60]
set -euo pipefail
cd "$(dirname "$0")/.."
devices=${1:-1000}
nodes=${2:-8}
duration=${3:-60}
bin=$(realpath "${INDOORFUSE_BIN:-build/bin}")
work=$(mktemp -d)
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\nmax_queued_messages 100000\n' "$port" > "$work/broker.conf"
mosquitto -c "$work/broker.conf" > "$work/broker.log" 2>&1 &
pids+=($!)
python3 - "$work/config.yaml" "$port" "$nodes" "$devices" << 'PY'
import math, sys
path, port, nodes, devices = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
out = ["mqtt:", "  host: 127.0.0.1", f"  port: {port}", "  client_id: indoorfuse-load", "timeout: 30", "away_timeout: 120",
       "floors:", "  - id: ground", "    bounds: [[-11, -11, 0], [11, 11, 3]]", "    rooms:",
       "      - name: West", "        points: [[-11, -11], [0, -11], [0, 11], [-11, 11]]",
       "      - name: East", "        points: [[0, -11], [11, -11], [11, 11], [0, 11]]", "nodes:"]
for n in range(nodes):
    a = 2 * math.pi * n / nodes
    out += [f"  - name: n{n}", f"    point: [{10 * math.cos(a):.3f}, {10 * math.sin(a):.3f}, 0]", "    floors: [ground]"]
out += ["indoorfuse:", "  window_s: 0.9", f"  max_devices: {devices + 10}", "  metrics_interval_s: 5"]
open(path, "w").write("\n".join(out) + "\n")
PY
sleep 0.5
taskset -c 0 "$bin/indoorfuse" serve --config "$work/config.yaml" > "$work/serve.out" 2> "$work/serve.err" &
serve_pid=$!
pids+=("$serve_pid")
sleep 1
ticks=$(getconf CLK_TCK)
cpu0=$(awk '{print $14 + $15}' "/proc/$serve_pid/stat")
t0=$(date +%s.%N)
taskset -c 1 "$bin/indoorfuse_serve_load" --port "$port" --devices "$devices" --nodes "$nodes" --rate 1 \
  --duration "$duration" > "$work/load.json"
cpu1=$(awk '{print $14 + $15}' "/proc/$serve_pid/stat")
t1=$(date +%s.%N)
rss_kb=$(awk '/VmHWM/ {print $2}' "/proc/$serve_pid/status")
kill -TERM "$serve_pid"
wait "$serve_pid"
python3 - "$work/load.json" "$work/serve.err" "$cpu0" "$cpu1" "$ticks" "$t0" "$t1" "$rss_kb" << 'PY'
import json, sys
load = json.load(open(sys.argv[1]))
line = [l for l in open(sys.argv[2]) if "stopped; {" in l][-1]
m = json.loads(line[line.index("{"):].split(" (")[0])
cpu = (float(sys.argv[4]) - float(sys.argv[3])) / float(sys.argv[5]) / (float(sys.argv[7]) - float(sys.argv[6]))
out = {"load": load, "service": m, "service_cpu_share_of_one_core": round(cpu, 3),
       "service_peak_rss_mb": round(int(sys.argv[8]) / 1024, 1),
       "nothing_lost": m["messages_in"] == m["accepted"] + m["rejected"] and m["messages_in"] == load["messages_sent"]}
print(json.dumps(out, indent=2))
PY
