// The service's logic without a broker: config.yaml reading, device matching, windows, rooms,
// timeouts and the device table's bound.
#include "indoorfuse/host/serve/tracker.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "indoorfuse/host/io/input_error.hpp"
#include "test_support.hpp"
#include "indoorfuse/host/serve/service.hpp"

namespace {

using indoorfuse::host::serve::DeviceSnapshot;
using indoorfuse::host::serve::OutMessage;
using indoorfuse::host::serve::ServeConfig;
using indoorfuse::host::serve::Tracker;

std::string write_yaml(const std::string& name, const std::string& text) {
  const std::string path = indoorfuse::test::temp_dir() + "serve_" + name;
  std::ofstream(path) << text;
  return path;
}

const char* kConfig = R"(mqtt:
  host: broker.local
  port: 8883
  ssl: true
  user: tracker
  pass: secret
  client_id: side-by-side
  discovery_topic: ha
timeout: 10s
away_timeout: 1m
gps: {latitude: 1, longitude: 2}
floors:
  - id: ground
    bounds: [[0, 0, 0], [10, 4, 3]]
    rooms:
      - name: West
        points: [[0, 0], [5, 0], [5, 4], [0, 4]]
      - name: East
        points: [[5, 0], [10, 0], [10, 4], [5, 4]]
nodes:
  - name: West Corner
    point: [0, 0, 1]
    floors: [ground]
  - name: Middle
    point: [5, 4, 1]
    floors: [ground]
  - name: East Corner
    point: [10, 0, 1]
    floors: [ground]
devices:
  - id: "phone:*"
  - name: "Keys*"
exclude_devices:
  - id: "phone:junk*"
indoorfuse:
  max_devices: 2
  room_hold_updates: 2
  unknown_setting: 1
)";

std::string reading(const std::string& id, double rssi, double t, const std::string& name = "") {
  nlohmann::json j = {{"id", id}, {"rssi", rssi}, {"indoorfuse_t_s", t}};
  if (!name.empty()) j["name"] = name;
  return j.dump();
}

/// Readings of a device near (1, 1) (-59 dBm at 1 m, exponent 2), `windows` seconds of them,
/// the service's clock at the reading's time.
void near_west_corner(Tracker& tr, int windows, std::vector<OutMessage>* out) {
  for (int w = 0; w < windows; ++w) {
    for (const auto& [node, rssi] : {std::pair<const char*, double>{"west_corner", -62}, {"middle", -73}, {"east_corner", -78}}) {
      tr.on_message(std::string("espresense/devices/phone:1/") + node, reading("phone:1", rssi, w), w, out);
    }
  }
}

ServeConfig config() { return indoorfuse::host::serve::load_serve_config(write_yaml("config.yaml", kConfig)); }

TEST(ServeConfig, ReadsTheCompanionSectionsAndWarnsOfTheRest) {
  const ServeConfig c = config();
  EXPECT_EQ(c.mqtt.host, "broker.local");
  EXPECT_EQ(c.mqtt.port, 8883);
  EXPECT_TRUE(c.mqtt.ssl);
  EXPECT_EQ(c.mqtt.username, "tracker");
  EXPECT_EQ(c.mqtt.password, "secret");
  EXPECT_EQ(c.mqtt.discovery_topic, "ha");
  EXPECT_DOUBLE_EQ(c.timeout_s, 10);
  EXPECT_DOUBLE_EQ(c.away_timeout_s, 60);
  ASSERT_EQ(c.nodes.size(), 3u);
  EXPECT_EQ(c.nodes[0].id, "west_corner");  // ESPresense's topic spelling of the name
  EXPECT_EQ(c.find_node("east_corner"), 2u);
  ASSERT_EQ(c.floors.size(), 1u);
  EXPECT_EQ(c.floors[0].rooms.size(), 2u);
  EXPECT_EQ(c.engine.mode, indoorfuse::fusion::Mode::kKf);
  ASSERT_EQ(c.warnings.size(), 2u);
  EXPECT_NE(c.warnings[0].find("`indoorfuse.unknown_setting`"), std::string::npos) << c.warnings[0];
  EXPECT_NE(c.warnings[1].find("`gps`"), std::string::npos) << c.warnings[1];
  EXPECT_NE(c.warnings[1].find(":11:"), std::string::npos) << c.warnings[1];
}

TEST(ServeConfig, TheShippedExampleLoads) {
  const ServeConfig c = indoorfuse::host::serve::load_serve_config(std::string(INDOORFUSE_SOURCE_DIR) +
                                                                   "/examples/serve/config.yaml");
  EXPECT_EQ(c.nodes.size(), 6u);
  EXPECT_EQ(c.site().beacons[3].path_loss_exponent.value_or(0), 2.0);
}

TEST(ServeConfig, GlobsAndSlugs) {
  using indoorfuse::host::serve::glob_match;
  EXPECT_TRUE(glob_match("phone:*", "phone:abc"));
  EXPECT_TRUE(glob_match("*", ""));
  EXPECT_TRUE(glob_match("a?c*", "abcdef"));
  EXPECT_FALSE(glob_match("phone:*", "watch:1"));
  EXPECT_FALSE(glob_match("a?c", "ac"));
  EXPECT_EQ(indoorfuse::host::serve::node_slug("Upstairs  Hallway!"), "upstairs_hallway");
}

TEST(Tracker, NothingIsPublishedBeforeTheFirstFix) {
  Tracker tr(config());
  std::vector<OutMessage> out;
  // Readings no position fits (0.6 m from one corner, 3.5 m from the far one): no fix.
  for (int w = 0; w < 4; ++w) {
    for (const char* node : {"west_corner", "middle", "east_corner"}) {
      tr.on_message(std::string("espresense/devices/phone:1/") + node,
                    reading("phone:1", node == std::string("west_corner") ? -55 : -70, w + 0.1), 0, &out);
    }
  }
  EXPECT_TRUE(out.empty());
  EXPECT_EQ(tr.metrics().updates, 0u);
}

TEST(Tracker, FusesOncePerWindowAndPublishesLikeTheCompanion) {
  Tracker tr(config());
  std::vector<OutMessage> out;
  // Three nodes heard in each of two windows; the first reading of the third window closes the second.
  for (int w = 0; w < 3; ++w) {
    for (const char* node : {"west_corner", "middle", "east_corner"}) {
      // A device near (1, 1): -59 dBm at 1 m, exponent 2.
      const std::string n = node;
      const double rssi = n == "west_corner" ? -62 : n == "middle" ? -73 : -78;
      tr.on_message(std::string("espresense/devices/phone:1/") + node, reading("phone:1", rssi, w + 0.1), 0, &out);
      if (w == 2) break;
    }
  }
  EXPECT_EQ(tr.metrics().updates, 2u);
  EXPECT_EQ(tr.metrics().accepted, 7u);
  std::size_t discovery = 0, attributes = 0, state = 0;
  for (const OutMessage& m : out) {
    EXPECT_TRUE(m.retain) << m.topic;
    if (m.topic == "ha/device_tracker/indoorfuse-phone_1/config") {
      ++discovery;
      const nlohmann::json j = nlohmann::json::parse(m.payload);
      EXPECT_EQ(j["state_topic"], "espresense/companion/phone:1");
      EXPECT_EQ(j["availability_topic"], "indoorfuse/side-by-side/status");
    } else if (m.topic == "espresense/companion/phone:1/attributes") {
      ++attributes;
      const nlohmann::json j = nlohmann::json::parse(m.payload);
      for (const char* k : {"x", "y", "z", "confidence", "fixes", "room", "floor", "last_seen", "covariance_m2"}) {
        EXPECT_TRUE(j.contains(k)) << k;
      }
      EXPECT_EQ(j["fixes"], 3);
      EXPECT_LT(j["x"].get<double>(), 5);  // loudest at the west corner
    } else if (m.topic == "espresense/companion/phone:1") {
      ++state;
      EXPECT_EQ(m.payload, "West");
    }
  }
  EXPECT_EQ(discovery, 1u);
  EXPECT_EQ(attributes, 2u);
  EXPECT_EQ(state, 1u);  // published when it changes only
}

TEST(Tracker, MatchesDevicesAndBoundsTheTable) {
  Tracker tr(config());
  std::vector<OutMessage> out;
  tr.on_message("espresense/devices/watch:1/middle", reading("watch:1", -60, 1), 0, &out);
  tr.on_message("espresense/devices/phone:junk1/middle", reading("phone:junk1", -60, 1), 0, &out);
  tr.on_message("espresense/devices/tile:9/middle", reading("tile:9", -60, 1, "Keys of the car"), 0, &out);
  tr.on_message("espresense/devices/phone:1/middle", reading("phone:1", -60, 1), 0, &out);
  tr.on_message("espresense/devices/phone:2/middle", reading("phone:2", -60, 1), 0, &out);
  const auto& r = tr.metrics().rejected;
  EXPECT_EQ(r.at("untracked_device"), 1u);
  EXPECT_EQ(r.at("excluded_device"), 1u);
  EXPECT_EQ(r.at("device_table_full"), 1u);  // max_devices 2: tile:9 (by name) and phone:1
  EXPECT_EQ(tr.devices(), 2u);
  EXPECT_EQ(tr.metrics().messages_in, tr.metrics().accepted + 3);
}

TEST(Tracker, StaleThenAwayDevicesAreMarkedAndDropped) {
  Tracker tr(config());
  std::vector<OutMessage> out;
  near_west_corner(tr, 3, &out);
  out.clear();
  tr.tick(2 + 11, &out);  // timeout 10 s
  bool not_home = false;
  for (const OutMessage& m : out) not_home = not_home || (m.topic == "espresense/companion/phone:1" && m.payload == "not_home");
  EXPECT_TRUE(not_home);
  EXPECT_EQ(tr.devices(), 1u);
  tr.tick(2 + 61, &out);  // away_timeout 60 s
  EXPECT_EQ(tr.devices(), 0u);
  EXPECT_EQ(tr.metrics().devices_dropped, 1u);
}

TEST(Tracker, SnapshotRoundTripsThroughSqlite) {
  Tracker tr(config());
  std::vector<OutMessage> out;
  near_west_corner(tr, 3, &out);
  const std::vector<DeviceSnapshot> snaps = tr.snapshot(3, 1000);
  ASSERT_EQ(snaps.size(), 1u);
  const std::string db = indoorfuse::test::temp_dir() + "serve_state.sqlite";
  std::remove(db.c_str());
  indoorfuse::host::serve::save_snapshot(db, snaps);
  const std::vector<DeviceSnapshot> back = indoorfuse::host::serve::load_snapshot(db);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].id, "phone:1");
  EXPECT_DOUBLE_EQ(back[0].x_m, snaps[0].x_m);
  EXPECT_DOUBLE_EQ(back[0].last_seen_unix_s, 1000 - 1);
  Tracker fresh(config());
  fresh.restore(back, 0, 1030);  // 31 s later: kept (away_timeout 60 s)
  EXPECT_EQ(fresh.devices(), 1u);
  Tracker late(config());
  late.restore(back, 0, 1100);  // 101 s later: away
  EXPECT_EQ(late.devices(), 0u);
}

TEST(Tracker, NodeReadingsCalibrateTheReceiversPathLossWhenAskedTo) {
  // The receivers at (0,0,1), (5,4,1), (10,0,1) hear each other: RSSI(1 m) -65 dBm, gamma 2.5.
  std::string yaml = kConfig;
  yaml += "  node_calibration: true\n";
  const ServeConfig c = indoorfuse::host::serve::load_serve_config(write_yaml("calib.yaml", yaml));
  Tracker tr(c);
  Tracker off(config());
  std::vector<OutMessage> out;
  unsigned seed = 1;
  const auto noise = [&seed] {  // a small deterministic spread, +-1 dB
    seed = seed * 1103515245u + 12345u;
    return static_cast<double>((seed >> 16) % 2001) / 1000.0 - 1.0;
  };
  for (int k = 0; k < 60; ++k) {
    for (const char* tx : {"middle", "east_corner"}) {
      const std::size_t a = c.find_node("west_corner"), b = c.find_node(tx);
      const double d = std::hypot(c.nodes[a].x - c.nodes[b].x, c.nodes[a].y - c.nodes[b].y);
      const double rssi = -65 - 25 * std::log10(d) + noise();
      const std::string topic = std::string("espresense/devices/node:") + tx + "/west_corner";
      tr.on_message(topic, reading(std::string("node:") + tx, rssi, k), k, &out);
      off.on_message(topic, reading(std::string("node:") + tx, rssi, k), k, &out);
    }
  }
  EXPECT_EQ(tr.devices(), 0u);  // node readings are not devices
  EXPECT_EQ(tr.metrics().node_readings, 120u);
  EXPECT_EQ(tr.metrics().node_calibrations, 2u);
  const auto& m = tr.node_model(c.find_node("west_corner"));
  EXPECT_NEAR(m.rssi_at_1m_dbm, -65, 1.5);
  EXPECT_NEAR(m.exponent, 2.5, 0.2);
  EXPECT_EQ(off.metrics().node_calibrations, 0u);  // opt-in
  EXPECT_EQ(off.node_model(0).rssi_at_1m_dbm, -59);
}

TEST(ServeConfig, RefusesWhatItCannotUse) {
  using indoorfuse::host::InputError;
  EXPECT_THROW(indoorfuse::host::serve::load_serve_config(write_yaml("bad1.yaml", "nodes: [")), InputError);
  EXPECT_THROW(indoorfuse::host::serve::load_serve_config(write_yaml("bad2.yaml", "mqtt: {port: 70000}\n")), InputError);
  EXPECT_THROW(indoorfuse::host::serve::load_serve_config(
                   write_yaml("bad3.yaml", "nodes:\n  - {name: a, point: [0, 0]}\n  - {name: a, point: [1, 0]}\n")),
               InputError);
  EXPECT_THROW(indoorfuse::host::serve::load_serve_config(write_yaml("bad4.yaml", "timeout: 5x\n")), InputError);
}

}  // namespace
