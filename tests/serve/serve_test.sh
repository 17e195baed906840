#!/bin/bash
# indoorfuse serve against a real Mosquitto broker on a free loopback port (no mock).
#   serve_test.sh CASE CLI WORK_DIR
# Cases: equivalence faults restart auth tls snapshot config. Exit 77 (skipped, loudly) when
# mosquitto is not installed; under CI=true that fails instead.
set -euo pipefail
case_name=$1
cli=$2
work=$3/$case_name
here=$(cd "$(dirname "$0")" && pwd)

for tool in mosquitto mosquitto_sub mosquitto_pub mosquitto_passwd openssl python3; do
  if ! command -v "$tool" > /dev/null; then
    echo "SERVE TEST SKIPPED: $tool is missing; make test installs it (scripts/install-deps.sh)" >&2
    if [ "${CI:-}" = "true" ]; then exit 1; fi
    exit 77
  fi
done

rm -rf "$work"
mkdir -p "$work"
cd "$work"
pids=()
cleanup() {
  for p in "${pids[@]}"; do kill "$p" 2> /dev/null || true; done
  wait 2> /dev/null || true
}
trap cleanup EXIT
fail() {
  echo "FAIL ($case_name): $*" >&2
  for f in serve.err serve2.err broker.log; do [ -f "$f" ] && { echo "--- $f" >&2; tail -20 "$f" >&2; }; done
  exit 1
}

free_port() { python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'; }
port=$(free_port)

# broker [extra config lines...]: starts mosquitto on $port, waits until it listens.
broker() {
  # max_queued_messages: a slow subscriber (the sanitizer build) must not have QoS 1 messages
  # dropped by the broker's default queue of 1000 while a replay publishes at full speed.
  { echo "listener $port 127.0.0.1"; echo "persistence false"; echo "user $(id -un)"; echo "max_queued_messages 0"; printf '%s\n' "$@"
    case " $* " in *allow_anonymous*) ;; *) echo "allow_anonymous true" ;; esac; } > broker.conf
  mosquitto -c broker.conf >> broker.log 2>&1 &
  broker_pid=$!
  pids+=("$broker_pid")
  for _ in $(seq 100); do
    if python3 -c "import socket,sys; s=socket.socket(); sys.exit(s.connect_ex(('127.0.0.1', $port)))"; then return 0; fi
    sleep 0.05
  done
  fail "the broker did not start"
}

# A config.yaml from a site JSON: every beacon a node with its path loss; rooms left | right.
# make_config SITE [mqtt lines...]
make_config() {
  python3 - "$@" << EOF
import json, sys
site = json.load(open(sys.argv[1]))
extra = sys.argv[2:]
b = site.get("bounds", {"min_x_m": 0, "min_y_m": 0, "max_x_m": 12, "max_y_m": 5})
mid = (b["min_x_m"] + b["max_x_m"]) / 2
out = ["mqtt:", "  host: 127.0.0.1", "  port: $port", "  client_id: test-$case_name"] + ["  " + e for e in extra]
out += ["timeout: 30", "away_timeout: 120", "floors:", "  - id: ground", "    name: Ground",
        f"    bounds: [[{b['min_x_m']}, {b['min_y_m']}, 0], [{b['max_x_m']}, {b['max_y_m']}, 3]]", "    rooms:",
        f"      - name: Left", f"        points: [[{b['min_x_m']}, {b['min_y_m']}], [{mid}, {b['min_y_m']}], [{mid}, {b['max_y_m']}], [{b['min_x_m']}, {b['max_y_m']}]]",
        f"      - name: Right", f"        points: [[{mid}, {b['min_y_m']}], [{b['max_x_m']}, {b['min_y_m']}], [{b['max_x_m']}, {b['max_y_m']}], [{mid}, {b['max_y_m']}]]",
        "nodes:"]
for n in site["beacons"]:
    out += [f"  - id: {n['id']}", f"    name: Node {n['id']}", f"    point: [{n['x_m']}, {n['y_m']}, {n.get('z_m', 0)}]", "    floors: [ground]"]
out += ["indoorfuse:", "  engine:", "    mode: kf", "  window_s: 1", "  metrics_interval_s: 1", "  nodes:"]
for n in site["beacons"]:
    out.append(f"    {n['id']}: {{rssi_at_1m_dbm: {n.get('rssi_at_1m_dbm', -59)!r}, path_loss_exponent: {n.get('path_loss_exponent', 2)!r}}}")
open("config.yaml", "w").write("\n".join(out) + "\n")
EOF
}

# The offline twin of what serve fuses: the log's adverts, and a scan end at the end of each
# window of the grid t0 + k * window (docs/serve.md); the last one, when the device goes quiet,
# at its last reading.
reference_log() {  # LOG OUT
  python3 - "$1" "$2" << 'EOF'
import math, sys
w = 1.0
adverts = []
for line in open(sys.argv[1]):
    f = line.rstrip("\n").split(",")
    if len(f) > 2 and f[1] == "advert":
        adverts.append(f)
out = ["# indoorfuse event log v1", "t_s,type,v1,v2,v3,v4"]
t0 = None; end = None; open_ = False
for f in adverts:
    t = float(f[0])
    if t0 is None:
        t0 = t; end = t + w
    if open_ and t >= end:
        out.append(f"{end:.6f},scan_end,,,,"); open_ = False
    if t >= end:
        end = t0 + (math.floor((t - t0) / w) + 1) * w
    out.append(",".join(f)); open_ = True; last = f[0]
if open_:
    out.append(f"{last},scan_end,,,,")
open(sys.argv[2], "w").write("\n".join(out) + "\n")
EOF
}

start_serve() {  # [extra serve args...]
  "$cli" serve --config config.yaml --state state.sqlite "$@" > serve.out 2> serve.err &
  serve_pid=$!
  pids+=("$serve_pid")
  for _ in $(seq 100); do
    grep -q "connected to" serve.err 2> /dev/null && return 0
    kill -0 "$serve_pid" 2> /dev/null || fail "serve exited early"
    sleep 0.05
  done
  fail "serve did not connect"
}

stop_serve() {
  kill -TERM "$serve_pid"
  wait "$serve_pid" || fail "serve did not stop cleanly (exit $?)"
}

# metric KEY: from the last metrics line serve printed on stopping.
metric() {
  python3 -c "
import json, sys
line = [l for l in open('serve.err') if 'stopped; {' in l][-1]
j = json.loads(line[line.index('{'):].split(' (')[0])
v = j
for k in sys.argv[1].split('.'): v = v.get(k, 0) if isinstance(v, dict) else 0
print(v)" "$1"
}

simulate() {  # SCENARIO SEED
  "$cli" simulate --scenario "$1" --seed "$2" --out walk.log --site-out site.json > /dev/null
}

case "$case_name" in
  equivalence)
    # Positions published over MQTT equal the offline run of the same readings, one for one.
    simulate multi-room 2
    make_config site.json
    broker
    mosquitto_sub -h 127.0.0.1 -p "$port" -t 'espresense/companion/+/attributes' -v > attributes.txt &
    pids+=($!)
    start_serve
    "$cli" publish --log walk.log --config config.yaml --speed 0 > publish.out
    sleep 3  # the last window closes when the device is quiet for two windows
    stop_serve
    sleep 0.3
    reference_log walk.log reference.log
    "$cli" run --site site.json --log reference.log --mode kf --out reference.csv > /dev/null
    python3 - << 'EOF' || fail "published positions differ from the offline run"
import csv, json, sys
pub = []
for line in open("attributes.txt"):
    topic, payload = line.split(" ", 1)
    a = json.loads(payload)
    pub.append((a["t_s"], a["x"], a["y"]))
ref = [(float(r["t_s"]), float(r["x_m"]), float(r["y_m"])) for r in csv.DictReader(open("reference.csv"))]
print(f"{len(pub)} published positions, {len(ref)} offline")
if len(pub) != len(ref) or len(ref) < 50:
    sys.exit(1)
worst = max(max(abs(p[0] - r[0]), abs(p[1] - r[1]), abs(p[2] - r[2])) for p, r in zip(pub, ref))
print(f"largest difference {worst:.2e}")
sys.exit(0 if worst < 1e-4 else 1)
EOF
    n=$(grep -c ',advert,' walk.log)
    [ "$(metric messages_in)" = "$n" ] || fail "messages_in $(metric messages_in), published $n"
    [ "$(metric accepted)" = "$n" ] || fail "accepted $(metric accepted) of $n"
    ;;
  faults)
    # Bad messages are counted by reason, never a crash; good ones still go through.
    simulate multi-room 3
    make_config site.json
    broker
    start_serve
    pub() { mosquitto_pub -h 127.0.0.1 -p "$port" -q 1 -t "$1" -m "$2"; }
    pub espresense/devices/phone:1/a1 '{"id": "phone:1", "rssi": -70'            # malformed_json
    pub espresense/devices/phone:1/a1 '[1, 2]'                                    # malformed_json
    pub espresense/devices/phone:1/a1 '{"rssi": -70}'                             # missing_id
    pub espresense/devices/phone:1/a1 '{"id": "phone:1"}'                         # bad_rssi
    pub espresense/devices/phone:1/a1 '{"id": "phone:1", "rssi": "NaN"}'          # bad_rssi
    pub espresense/devices/phone:1/a1 '{"id": "phone:1", "rssi": 500}'            # bad_rssi
    pub espresense/devices/phone:1/a1 '{"id": "phone:1", "rssi": -1e999}'         # malformed_json (nlohmann: out of range)
    pub espresense/devices/phone:1/nowhere '{"id": "phone:1", "rssi": -70}'       # unknown_node
    pub espresense/rooms/nowhere/status 'online'                                  # unknown_node
    pub "espresense/devices/$(printf 'x%.0s' $(seq 300))/a1" '{"id": "x", "rssi": -70}'  # bad_topic (over 256 bytes)
    pub espresense/devices/node:a2/a1 '{"id": "node:a2", "rssi": -65}'            # accepted (node reading)
    pub espresense/rooms/a1/telemetry '{"uptime": 10}'                            # accepted
    # Six windows of readings from four nodes, each the site's own model at one spot (3, 2) m,
    # so that the engine can take a first fix from them.
    good=$(python3 - << 'EOF'
import json, math
site = {b["id"]: b for b in json.load(open("site.json"))["beacons"]}
for k in range(1, 7):
    for i, node in enumerate(["a1", "a2", "a3", "b1"], 1):
        b = site[node]
        d = math.hypot(b["x_m"] - 3.0, b["y_m"] - 2.0)
        rssi = round(b["rssi_at_1m_dbm"] - 10 * b["path_loss_exponent"] * math.log10(d))
        print(f'{node} {{"id": "phone:1", "rssi": {rssi}, "indoorfuse_t_s": {k}.{i}}}')
EOF
)
    while read -r node message; do
      pub espresense/devices/phone:1/$node "$message"
    done <<< "$good"
    sleep 0.5
    kill -0 "$serve_pid" || fail "serve died on bad input"
    stop_serve
    python3 - << 'EOF' || fail "wrong counts"
import json
line = [l for l in open("serve.err") if "stopped; {" in l][-1]
j = json.loads(line[line.index("{"):].split(" (")[0])
print(j)
want = {"malformed_json": 3, "missing_id": 1, "bad_rssi": 3, "unknown_node": 2, "bad_topic": 1}
assert j["rejected_by_reason"] == want, j["rejected_by_reason"]
assert j["messages_in"] == j["accepted"] + j["rejected"] == 12 + 24, j
assert j["node_readings"] == 1 and j["updates"] >= 1, j  # the good readings still reach the engine
EOF
    # Each reason is logged, at most once a minute.
    [ "$(grep -c 'rejected (bad_rssi)' serve.err)" = 1 ] || fail "bad_rssi logged $(grep -c 'rejected (bad_rssi)' serve.err) times"
    ;;
  restart)
    # The broker restarts mid-stream: serve reconnects with backoff and keeps the device.
    simulate multi-room 4
    make_config site.json
    python3 -c "
lines = open('walk.log').read().splitlines()
head = lines[:2]; body = [l for l in lines[2:] if ',advert,' in l]
half = len(body) // 2
open('first.log', 'w').write('\n'.join(head + body[:half]) + '\n')
open('second.log', 'w').write('\n'.join(head + body[half:]) + '\n')"
    broker
    start_serve
    "$cli" publish --log first.log --config config.yaml --speed 0 > /dev/null
    sleep 0.5
    kill "$broker_pid"
    wait "$broker_pid" 2> /dev/null || true
    sleep 1.5
    broker
    for _ in $(seq 100); do
      [ "$(grep -c 'connected to' serve.err)" -ge 2 ] && break
      sleep 0.1
    done
    [ "$(grep -c 'connected to' serve.err)" -ge 2 ] || fail "serve did not reconnect"
    grep -q "connection lost" serve.err || fail "serve did not notice the lost connection"
    "$cli" publish --log second.log --config config.yaml --speed 0 > /dev/null
    sleep 3
    stop_serve
    n=$(grep -c ',advert,' walk.log)
    [ "$(metric accepted)" = "$n" ] || fail "accepted $(metric accepted) of $n across the restart"
    [ "$(metric devices_created)" = 1 ] || fail "the device was created $(metric devices_created) times"
    ;;
  auth)
    # Username and password: the right ones connect, a wrong one is refused with a clear error.
    simulate multi-room 5
    mosquitto_passwd -b -c passwd tracker 's3cret pass' > /dev/null 2>&1
    broker "allow_anonymous false" "password_file $work/passwd"
    make_config site.json "username: tracker" "password: s3cret pass"
    start_serve
    mosquitto_sub -h 127.0.0.1 -p "$port" -u tracker -P 's3cret pass' -t 'indoorfuse/test-auth/status' -C 1 -W 5 > status.txt
    [ "$(cat status.txt)" = online ] || fail "status topic: $(cat status.txt)"
    stop_serve
    make_config site.json "username: tracker" "password: wrong"
    rc=0
    timeout 20 "$cli" serve --config config.yaml > serve2.out 2> serve2.err || rc=$?
    [ "$rc" = 2 ] || fail "a wrong password gave exit $rc"
    grep -qi "refused" serve2.err || fail "no refusal message: $(cat serve2.err)"
    ;;
  tls)
    # TLS with a CA made here, and a client certificate the broker requires.
    simulate multi-room 6
    openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.crt -days 2 -subj "/CN=indoorfuse test CA" 2> /dev/null
    openssl req -newkey rsa:2048 -nodes -keyout server.key -out server.csr -subj "/CN=localhost" 2> /dev/null
    printf 'subjectAltName=IP:127.0.0.1,DNS:localhost\n' > san.ext
    openssl x509 -req -in server.csr -CA ca.crt -CAkey ca.key -CAcreateserial -out server.crt -days 2 -extfile san.ext 2> /dev/null
    openssl req -newkey rsa:2048 -nodes -keyout client.key -out client.csr -subj "/CN=indoorfuse" 2> /dev/null
    openssl x509 -req -in client.csr -CA ca.crt -CAkey ca.key -CAcreateserial -out client.crt -days 2 2> /dev/null
    broker "cafile $work/ca.crt" "certfile $work/server.crt" "keyfile $work/server.key" "require_certificate true" "allow_anonymous true"
    make_config site.json "ssl: true"
    printf '  mqtt:\n    ca_file: ca.crt\n    cert_file: client.crt\n    key_file: client.key\n' >> config.yaml
    mosquitto_sub -h 127.0.0.1 -p "$port" --cafile ca.crt --cert client.crt --key client.key \
      -t 'espresense/companion/+/attributes' -C 3 -W 30 > attributes.txt &
    sub_pid=$!
    pids+=("$sub_pid")
    start_serve
    "$cli" publish --log walk.log --config config.yaml --speed 0 > /dev/null
    wait "$sub_pid" || fail "no position over TLS"
    [ "$(wc -l < attributes.txt)" = 3 ] || fail "$(wc -l < attributes.txt) positions over TLS"
    stop_serve
    # Without the client certificate the broker refuses.
    sed -i '/cert_file\|key_file/d' config.yaml
    rc=0
    timeout 20 "$cli" serve --config config.yaml --duration 3 > serve2.out 2> serve2.err || rc=$?
    grep -q "connected to" serve2.err && fail "connected without the client certificate"
    ;;
  snapshot)
    # SIGTERM saves the devices to SQLite; the next start restores them and tracks on from there.
    simulate multi-room 8
    make_config site.json
    broker
    start_serve
    "$cli" publish --log walk.log --config config.yaml --speed 0 > /dev/null
    sleep 3
    stop_serve
    grep -q "1 device states saved" serve.err || fail "no snapshot saved"
    python3 -c "
import sqlite3
rows = sqlite3.connect('state.sqlite').execute('SELECT id, x_m, y_m, updates FROM devices').fetchall()
assert len(rows) == 1 and rows[0][0] == 'indoorfuse-sim' and rows[0][3] > 50, rows
print(rows)" || fail "the snapshot is not what was tracked"
    mv serve.err serve1.err
    start_serve
    grep -q "1 of 1 saved device states restored" serve.err || fail "the state was not restored: $(cat serve.err)"
    stop_serve
    ;;
  config)
    # Bad configs are refused with the file and line; nothing is started.
    printf 'mqtt:\n  host: [unclosed\n' > bad.yaml
    rc=0; "$cli" serve --config bad.yaml 2> err.txt || rc=$?
    [ "$rc" = 2 ] && grep -q "bad.yaml:" err.txt || fail "malformed YAML: exit $rc, $(cat err.txt)"
    printf 'nodes:\n  - name: a\n    point: [0, 0, 0]\n' > few.yaml
    rc=0; "$cli" serve --config few.yaml 2> err.txt || rc=$?
    [ "$rc" = 2 ] && grep -q "at least 3" err.txt || fail "too few nodes: exit $rc, $(cat err.txt)"
    printf 'nodes:\n  - name: a\n    point: [0, 0]\n  - name: b\n    point: [1, 0]\n  - name: c\n    point: [x, 1]\n' > num.yaml
    rc=0; "$cli" serve --config num.yaml 2> err.txt || rc=$?
    [ "$rc" = 2 ] && grep -q "num.yaml:7" err.txt || fail "non-numeric point: exit $rc, $(cat err.txt)"
    printf 'timeout: 30\nnodes:\n  - {name: a, point: [0, 0]}\n  - {name: b, point: [1, 0]}\n  - {name: c, point: [0, 1]}\nindoorfuse:\n  engine: {mode: kf, kf: {no_such_key: 1}}\n' > eng.yaml
    rc=0; "$cli" serve --config eng.yaml 2> err.txt || rc=$?
    [ "$rc" = 2 ] && grep -q "no_such_key" err.txt || fail "unknown engine key: exit $rc, $(cat err.txt)"
    ;;
  *)
    echo "unknown case $case_name" >&2
    exit 2
    ;;
esac
echo "serve test $case_name: passed"
