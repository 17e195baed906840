# An ESPresense-companion config.yaml for the simulated two-room floor (scenarios/multi-room.json),
# as `make serve-demo` runs it. Every section but `indoorfuse:` is read as ESPresense-companion
# reads it; keys indoorfuse does not use are kept and named in one warning each.
mqtt:
  host: 127.0.0.1
  port: 1883
  ssl: false
  username:
  password:
  client_id: indoorfuse-demo
  discovery_topic: homeassistant

# How long before a device is considered stale (state not_home), then away (dropped).
timeout: 30
away_timeout: 120

gps:                       # not used by indoorfuse (one warning)
  latitude: 51.5246
  longitude: -0.1340

floors:
  - id: ground
    name: Ground floor
    bounds: [[0, 0, 0], [12, 5, 3]]
    rooms:
      - name: Room A
        points: [[0, 0], [6, 0], [6, 5], [0, 5]]
      - name: Room B
        points: [[6, 0], [12, 0], [12, 5], [6, 5]]

nodes:
  - name: a1
    point: [0.2, 0.2, 0]
    floors: ["ground"]
  - name: a2
    point: [5.8, 0.2, 0]
    floors: ["ground"]
  - name: a3
    point: [3.0, 4.8, 0]
    floors: ["ground"]
  - name: b1
    point: [6.2, 0.2, 0]
    floors: ["ground"]
  - name: b2
    point: [11.8, 0.2, 0]
    floors: ["ground"]
  - name: b3
    point: [9.0, 4.8, 0]
    floors: ["ground"]

devices:
  - id: "indoorfuse-sim*"
  - id: "phone:*"
  - name: "*"

exclude_devices:
  - id: "iBeacon:e5ca1ade-f007-ba11-0000-000000000000-*"

# indoorfuse's own settings (docs/serve.md).
indoorfuse:
  engine:
    mode: kf                   # RSSI only: a few KB per device
  window_s: 1                  # a device's readings are fused once a second
  room_hold_updates: 2         # a new room is published after 2 updates in it
  state_file: indoorfuse-serve.sqlite
  nodes:                       # path loss per receiver (else path_loss below)
    a1: {rssi_at_1m_dbm: -59.0, path_loss_exponent: 1.8}
    a2: {rssi_at_1m_dbm: -60.0, path_loss_exponent: 1.9}
    a3: {rssi_at_1m_dbm: -58.0, path_loss_exponent: 1.7}
    b1: {rssi_at_1m_dbm: -61.0, path_loss_exponent: 2.0}
    b2: {rssi_at_1m_dbm: -59.5, path_loss_exponent: 1.8}
    b3: {rssi_at_1m_dbm: -60.0, path_loss_exponent: 1.9}
  path_loss:
    rssi_at_1m_dbm: -59
    path_loss_exponent: 2
