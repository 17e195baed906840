#!/bin/bash
# make serve-demo: a Mosquitto broker on a free loopback port, `indoorfuse serve` with
# examples/serve/config.yaml, and `indoorfuse publish` replaying a simulated walk through the
# two-room floor ten times faster than real time. Positions print as they are published; the
# service is stopped with SIGTERM (its device table saved to SQLite) and the run ends with its
# metrics. Bounded: well under a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
cli=$(realpath "${INDOORFUSE_CLI:-build/bin/indoorfuse}")
work=$(mktemp -d)
broker_pid=""
serve_pid=""
cleanup() {
  [ -n "$serve_pid" ] && kill "$serve_pid" 2> /dev/null || true
  [ -n "$broker_pid" ] && kill "$broker_pid" 2> /dev/null || true
  wait 2> /dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
printf 'listener %s 127.0.0.1\nallow_anonymous true\npersistence false\n' "$port" > "$work/mosquitto.conf"
mosquitto -c "$work/mosquitto.conf" > "$work/mosquitto.log" 2>&1 &
broker_pid=$!
sed "s/^  port: 1883$/  port: $port/" examples/serve/config.yaml > "$work/config.yaml"
"$cli" simulate --scenario multi-room --seed 7 --out "$work/walk.log" --site-out "$work/site.json" > /dev/null
for _ in $(seq 50); do  # the broker takes a moment to listen
  mosquitto_pub -h 127.0.0.1 -p "$port" -t indoorfuse/demo/ping -n 2> /dev/null && break
  sleep 0.1
done
echo "== broker on 127.0.0.1:$port; indoorfuse serve with examples/serve/config.yaml"
"$cli" serve --config "$work/config.yaml" --state "$work/devices.sqlite" --print-positions --duration 50 &
serve_pid=$!
sleep 1
echo "== indoorfuse publish: a simulated 70 s walk through Room A and Room B, 10x real time"
"$cli" publish --log "$work/walk.log" --config "$work/config.yaml" --speed 10
sleep 3  # the last window closes once the device is quiet
kill -TERM "$serve_pid"
wait "$serve_pid"
serve_pid=""
echo "== retained state of the device (what Home Assistant shows):"
mosquitto_sub -h 127.0.0.1 -p "$port" -t 'espresense/companion/indoorfuse-sim' -C 1 -W 5 -v || true
echo "serve-demo: done"
