#include "indoorfuse/host/import/importers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

std::string dir_with(const std::string& name, std::initializer_list<std::pair<const char*, const char*>> files) {
  const std::string d = indoorfuse::test::temp_dir() + "import_" + name;
  std::filesystem::create_directories(d);
  for (const auto& [f, text] : files) std::ofstream(d + "/" + f) << text;
  return d;
}

int count(const ImportedRecording& r, EventType type) {
  return static_cast<int>(std::count_if(r.events.begin(), r.events.end(),
                                        [type](const LogEvent& e) { return e.type == type; }));
}

TEST(Importers, NavigineBleFromItsDescription) {
  // Files named freely: the importer recognises them by content.
  const std::string d = dir_with("nav", {{"tx.txt", "(1,2,AAAA) 0.0 0.0 BEACON\n(1,3,AAAA) 4.0 0.0 BEACON\n"},
                                         {"m.log", "1000 (1,2,AAAA) -60 BEACON\n1500 (1,3,AAAA) -65 BEACON\n"
                                                   "1700 (9,9,ZZZZ) -70 BEACON\n2600 (1,2,AAAA) -61 BEACON\n"},
                                         {"truth.log", "1.0 2.0 0.5 0 0\n1.5 2.0 1.6 0 0\n"},
                                         {"README.md", "Navigine indoor dataset for the tests\n\nSee the wiki.\n"}});
  const auto recs = import_dataset("navigine-ble", d);
  ASSERT_EQ(recs.size(), 1u);
  ASSERT_EQ(recs[0].site.beacons.size(), 2u);
  EXPECT_EQ(recs[0].site.beacons[1].x_m, 4.0);
  int adverts = 0, scans = 0, truth = 0;
  for (const LogEvent& e : recs[0].events) {
    adverts += e.type == EventType::kAdvert;
    scans += e.type == EventType::kScanEnd;
    truth += e.type == EventType::kTruthPos;
  }
  EXPECT_EQ(adverts, 3);  // the unknown transmitter is dropped
  EXPECT_EQ(scans, 2);
  EXPECT_EQ(truth, 2);  // the README beside the data is not read as a benchmarks file
  EXPECT_EQ(recs[0].events.front().t_s, 0.0);  // time counted from the first measurement
}

TEST(Importers, NavigineBleTracksInFoldersTakeTheirOwnTruth) {
  const std::string d = dir_with("nav_tracks", {{"transmitters.txt", "(1,2,AAAA) 0.0 0.0 BEACON\n"}});
  for (const char* track : {"a", "b"}) {
    const std::string t = d + "/" + track;
    std::filesystem::create_directories(t);
    std::ofstream(t + "/measurements.log") << "1000 (1,2,AAAA) -60 BEACON\n";
    std::ofstream(t + "/benchmarks.log") << (track[0] == 'a' ? "1.0 2.0 0.0 0 0\n" : "5.0 6.0 0.0 0 0\n");
  }
  const auto recs = import_dataset("navigine-ble", d);
  ASSERT_EQ(recs.size(), 2u);
  for (const ImportedRecording& r : recs) {
    ASSERT_EQ(count(r, EventType::kTruthPos), 1) << r.source;
    const bool a = r.source.find("/a/") != std::string::npos;
    for (const LogEvent& e : r.events) {
      if (e.type == EventType::kTruthPos) EXPECT_EQ(e.v[0], a ? 1.0 : 5.0) << r.source;
    }
  }
}

TEST(Importers, TheRegistryFindsAFormatByItsKeyFile) {
  // Two formats with detectors, side by side; nothing else in the folder.
  const std::string d = dir_with("detect", {{"a.csv", "device,elapsed,rss,dist\nx,0,-60,100\n"},
                                            {"b.csv", "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s)\n"}});
  const std::vector<std::string> found = formats_found(d);
  EXPECT_EQ(found, (std::vector<std::string>{"xio-fusion", "ng-rss-distance"}));
  EXPECT_TRUE(formats_found(dir_with("none", {{"c.txt", "hello\n"}})).empty());
}

TEST(Importers, RefusesMalformedInput) {
  const std::string bad = dir_with("navbad", {{"tx.txt", "(1,2,AAAA) zero 0.0 BEACON\n"},
                                              {"m.log", "1000 (1,2,AAAA) -60 BEACON\n"}});
  try {
    (void)import_dataset("navigine-ble", bad);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("tx.txt:1:"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)import_dataset("nonsense", bad), std::invalid_argument);
  EXPECT_THROW((void)import_dataset("navigine-steps", "/nonexistent"), InputError);
}

TEST(Importers, OxfordOptimisationLayout) {
  // One folder per trial: accelerometer `ts_ns,accuracy,x,y,z` and foot contacts `ts_ns,left,right`.
  const std::string d = indoorfuse::test::temp_dir() + "import_oxopt/Pixel_X_Hard_InHand_1";
  std::filesystem::create_directories(d);
  {
    std::ofstream a(d + "/accelerometer.csv");
    for (int i = 0; i < 50; ++i) a << 1000000000LL + i * 20000000LL << ",3,0.1,0.2," << 9.8 + 0.1 * (i % 5) << "\n";
    std::ofstream s(d + "/stepcounter.csv");
    s << "1000000000,1,0\n1100000000,0,0\n1200000000,0,1\n1300000000,1,0\n1400000000,1,1\n";
    std::ofstream(d + "/notes.txt") << "free text\n";
  }
  const auto recs = import_dataset("oxford-steps", d);
  ASSERT_EQ(recs.size(), 1u);
  int accel = 0, steps = 0;
  for (const LogEvent& e : recs[0].events) {
    accel += e.type == EventType::kAccel;
    steps += e.type == EventType::kTruthStep;
  }
  EXPECT_EQ(accel, 50);
  EXPECT_EQ(steps, 3);
  EXPECT_EQ(read_imu_log(recs[0].source, ImuLogFormat::kOxford).layout, "optimisation");  // 0 -> 1 edges: right at 1.2 and 1.4 s, left at 1.3 s (the first line is no edge)
  EXPECT_NE(std::find(recs[0].comments.begin(), recs[0].comments.end(), "true_steps 3"), recs[0].comments.end());
  std::ofstream(d + "/stepcounter.csv") << "1000000000,1,0\n1100000000,2,0\n";
  try {
    (void)import_dataset("oxford-steps", d);
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("stepcounter.csv:2:"), std::string::npos) << e.what();
  }
}

TEST(Importers, PublicStepLogs) {
  const std::string dir = test::data_dir() + "/navigine-pedometer-logs";
  INDOORFUSE_REQUIRE_DATA(dir);
  const auto recs = import_dataset("navigine-steps", dir);
  EXPECT_EQ(recs.size(), 7u);
  for (const auto& r : recs) {
    ASSERT_FALSE(r.events.empty());
    EXPECT_EQ(r.events.front().type, EventType::kAccel);
  }
}

std::string expect_input_error(const std::string& format, const std::string& path) {
  try {
    (void)import_dataset(format, path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << format << " accepted " << path;
  return "";
}

TEST(Importers, AStepCountNoWalkHasIsRefusedBeforeAnythingIsAllocated) {
  // An Oxford steps_ground_truth of 1e10 made the reader push ten billion step times; a
  // Navigine TRUE_STEPS of 1e300 was converted to an integer (undefined). Both are refused with
  // their line now.
  const std::string ox = dir_with("ox_huge", {{"walk.csv", "1000000000,0.1,0.2,9.8,0,0,0\n"
                                                           "1010000000,0.1,0.2,9.8,0,10000000000,0\n"}});
  const std::string m = expect_input_error("oxford-steps", ox);
  EXPECT_NE(m.find("walk.csv:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("steps_ground_truth"), std::string::npos) << m;
  const std::string jump = dir_with("ox_jump", {{"walk.csv", "1000000000,0.1,0.2,9.8,0,0,0\n"
                                                            "1010000000,0.1,0.2,9.8,0,500,0\n"}});
  EXPECT_NE(expect_input_error("oxford-steps", jump).find("grows by 500 in one row"), std::string::npos);
  const std::string nav = dir_with("nav_huge", {{"log.txt", "1e300 0.7\n"}});
  const std::string n = expect_input_error("navigine-steps", nav);
  EXPECT_NE(n.find("TRUE_STEPS"), std::string::npos) << n;
}

constexpr const char* kIpinLocations =
    "bleID,Lat,Lon,floor\n"
    "\"BLE1\",49.4610000,11.1110000,00\n"
    "\"BLE2\",49.4610000,11.1111000,00\n"
    "\"BLE3\",49.4611000,11.1110000,-2\n";

TEST(Importers, Ipin2023LogfileWithLandmarks) {
  const std::string d = dir_with("ipin", {{"locations.csv", kIpinLocations},
                                          {"trial.txt",
                                           "% ACCE;AppTimestamp(s);SensorTimestamp(s);Acc_X;Acc_Y;Acc_Z;Accuracy\n"
                                           "ACCE;0.10;100.10;0.1;0.2;9.8;3\n"
                                           "GYRO;0.12;100.12;0.01;0.02;0.03;3\n"
                                           "AHRS;0.15;100.15;1;2;3;0;0;0.6;3\n"
                                           "POSI;0.20;1;49.4610000;11.1110000;0;100\n"
                                           "BLE4;0.50;iBeacon;BE:AC:20:23:00:01;-70;0;1;1;UUID\n"
                                           "BLE4;0.60;iBeacon;BE:AC:20:23:00:03;-90;0;1;3;UUID\n"
                                           "WIFI;0.70;0;ssid;mac;2412;-60\n"
                                           "BLE4;1.50;iBeacon;BE:AC:20:23:00:02;-75;0;1;2;UUID\n"
                                           "POSI;2.40;2;49.4610000;11.1111000;0;100\n"
                                           "ACCE;2.50;102.50;0.1;0.2;9.8;3\n"}});
  const auto recs = import_dataset("ipin2023", d);  // the locations file is found beside the log
  ASSERT_EQ(recs.size(), 1u);
  const ImportedRecording& r = recs[0];
  // Floor 0 only: BLE3 (floor -2) is not in the site and its advert is dropped.
  ASSERT_EQ(r.site.beacons.size(), 2u);
  EXPECT_EQ(r.site.find("BLE3"), Site::npos);
  EXPECT_EQ(count(r, EventType::kAdvert), 2);
  EXPECT_EQ(count(r, EventType::kAccel), 2);
  EXPECT_EQ(count(r, EventType::kGyro), 1);
  EXPECT_EQ(count(r, EventType::kTruthPos), 2);
  EXPECT_EQ(count(r, EventType::kScanEnd), 2);  // at 1 s and 2 s
  // 0.0001 degree of longitude at 49.461 degrees north is about 7.23 m east; the landmarks
  // stand on the two beacons.
  const SiteBeacon& b1 = r.site.beacons[r.site.find("BLE1")];
  const SiteBeacon& b2 = r.site.beacons[r.site.find("BLE2")];
  EXPECT_NEAR(b2.x_m - b1.x_m, 7.232, 0.01);
  EXPECT_NEAR(b2.y_m - b1.y_m, 0.0, 1e-9);
  std::vector<const LogEvent*> truth;
  for (const LogEvent& e : r.events) {
    if (e.type == EventType::kTruthPos) truth.push_back(&e);
    if (e.type == EventType::kQuat) {
      EXPECT_NEAR(e.v[0], 0.8, 1e-12);  // w from the unit norm of (0, 0, 0.6)
      EXPECT_EQ(e.v[3], 0.6);
    }
  }
  EXPECT_NEAR(truth[0]->v[0], b1.x_m, 1e-9);
  EXPECT_NEAR(truth[1]->v[0], b2.x_m, 1e-9);
  EXPECT_TRUE(std::is_sorted(r.events.begin(), r.events.end(),
                             [](const LogEvent& a, const LogEvent& b) { return a.t_s < b.t_s; }));
  EXPECT_NE(std::find(r.comments.begin(), r.comments.end(), "floor 0"), r.comments.end());
}

TEST(Importers, Ipin2023ALongSilenceIsOneScanEndNotOnePerSecond) {
  // A timestamp a billion seconds on (a corrupt clock): one scan end for the silence, not a
  // billion.
  const std::string far = dir_with("ipin_far", {{"locations.csv", kIpinLocations},
                                                {"trial.txt",
                                                 "% ACCE;AppTimestamp(s);SensorTimestamp(s);Acc_X;Acc_Y;Acc_Z;Accuracy\n"
                                                 "ACCE;0.10;100.10;0.1;0.2;9.8;3\n"
                                                 "ACCE;1000000000.5;100.20;0.1;0.2;9.8;3\n"}});
  const auto recs = import_dataset("ipin2023", far);
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_LE(count(recs[0], EventType::kScanEnd), 3);
}

TEST(Importers, Ipin2023WithoutLandmarksKeepsEveryBeacon) {
  const std::string d = dir_with("ipin_blind", {{"BLE_Locations.csv", kIpinLocations},
                                                {"blind.txt",
                                                 "ACCE;0.10;100.10;0.1;0.2;9.8;3\n"
                                                 "BLE4;0.50;iBeacon;BE:AC:20:23:00:03;-80;0;1;3;UUID\n"
                                                 "ACCE;1.20;101.20;0.1;0.2;9.8;3\n"}});
  const auto recs = import_dataset("ipin2023", d);
  ASSERT_EQ(recs.size(), 1u);
  EXPECT_EQ(recs[0].site.beacons.size(), 3u);
  EXPECT_EQ(count(recs[0], EventType::kAdvert), 1);
  EXPECT_EQ(recs[0].comments.back(), "floor unknown (no landmark): every beacon kept");
}

TEST(Importers, Ipin2023RefusesMalformedLines) {
  const std::string short_ble = dir_with("ipin_bad1", {{"loc.csv", kIpinLocations},
                                                       {"t.txt",
                                                        "ACCE;0.10;100.10;0.1;0.2;9.8;3\n"
                                                        "BLE4;0.50;iBeacon;BE:AC:20:23:00:01;-70\n"}});
  EXPECT_NE(expect_input_error("ipin2023", short_ble).find("t.txt:2:"), std::string::npos);
  const std::string bad_number = dir_with("ipin_bad2", {{"loc.csv", kIpinLocations},
                                                        {"t.txt", "ACCE;0.10;100.10;0.1;abc;9.8;3\n"}});
  EXPECT_NE(expect_input_error("ipin2023", bad_number).find("t.txt:1:"), std::string::npos);
  const std::string truncated = dir_with("ipin_bad3", {{"loc.csv", kIpinLocations},
                                                       {"t.txt", "ACCE;0.10;100.10;0.1\n"}});
  EXPECT_NE(expect_input_error("ipin2023", truncated).find("t.txt:1:"), std::string::npos);
  // Three levels down from the other cases' folders, so that none of them is in reach.
  const std::string no_locations =
      dir_with("ipin_bad4/a/b/c", {{"t.txt", "ACCE;0.10;100.10;0.1;0.2;9.8;3\n"}});
  EXPECT_NE(expect_input_error("ipin2023", no_locations).find("no BLE locations file"), std::string::npos);
}

TEST(Importers, Ilc2020PathFile) {
  const std::string d = dir_with("ilc", {{"path_1.txt",
                                          "#\tstartTime:1000\n"
                                          "#\tSiteID:x\tFloorId:y\n"
                                          "1000\tTYPE_WAYPOINT\t10.0\t20.0\n"
                                          "1004\tTYPE_ACCELEROMETER\t0.1\t0.2\t9.8\t3\n"
                                          "1004\tTYPE_ACCELEROMETER_UNCALIBRATED\t0.1\t0.2\t9.8\t0\t0\t0\t3\n"
                                          "1006\tTYPE_GYROSCOPE\t0.01\t0.02\t0.03\t3\n"
                                          "1008\tTYPE_ROTATION_VECTOR\t0.0\t0.0\t0.6\t3\n"
                                          "1010\tTYPE_WIFI\tssid\tbssid\t-60\t2412\t1000\n"
                                          "1010\tTYPE_BEACON\tuuid\t1\t2\t-59\t-70\t1.5\tmac\t1000\n"
                                          "3000\tTYPE_WAYPOINT\t12.0\t20.0\n"
                                          "#\tendTime:3000\n"},
                                         {"notes.txt", "not a path file\n"}});
  const auto recs = import_dataset("ilc2020", d);
  ASSERT_EQ(recs.size(), 1u);  // files found by their first line
  const ImportedRecording& r = recs[0];
  EXPECT_TRUE(r.site.beacons.empty());  // the dataset gives no beacon positions
  EXPECT_EQ(count(r, EventType::kAccel), 1);
  EXPECT_EQ(count(r, EventType::kGyro), 1);
  EXPECT_EQ(count(r, EventType::kQuat), 1);
  EXPECT_EQ(count(r, EventType::kAdvert), 0);
  ASSERT_EQ(count(r, EventType::kTruthPos), 2);
  EXPECT_EQ(r.events.front().t_s, 0.0);  // time from the first data line
  EXPECT_NEAR(r.events.back().t_s, 2.0, 1e-12);
  EXPECT_EQ(r.events.back().v[0], 12.0);
  for (const LogEvent& e : r.events) {
    if (e.type == EventType::kQuat) EXPECT_NEAR(e.v[0], 0.8, 1e-12);
  }
  const std::string bad = dir_with("ilc_bad", {{"p.txt",
                                                "#\tstartTime:1000\n"
                                                "1000\tTYPE_WAYPOINT\t10.0\t20.0\n"
                                                "1004\tTYPE_ACCELEROMETER\t0.1\t0.2\n"}});
  EXPECT_NE(expect_input_error("ilc2020", bad).find("p.txt:3:"), std::string::npos);
  const std::string nan = dir_with("ilc_nan", {{"p.txt",
                                                "#\tstartTime:1000\n"
                                                "1000\tTYPE_WAYPOINT\tnan\t20.0\n"}});
  EXPECT_NE(expect_input_error("ilc2020", nan).find("p.txt:2:"), std::string::npos);
}

TEST(Importers, XioFusionLog) {
  const std::string header =
      "Time (s),Gyroscope X (deg/s),Gyroscope Y (deg/s),Gyroscope Z (deg/s),Accelerometer X (g),"
      "Accelerometer Y (g),Accelerometer Z (g),Magnetometer X (uT),Magnetometer Y (uT),Magnetometer Z (uT)\n";
  const std::string d = dir_with("xio", {{"sensor_data.csv", (header + "0,0,0,90,0,0,1,15,0,-41\n"
                                                                        "0.01,0,0,90,0,0,1,15,0,-41\n")
                                                                 .c_str()}});
  const auto recs = import_dataset("xio-fusion", d);
  ASSERT_EQ(recs.size(), 1u);
  ASSERT_EQ(count(recs[0], EventType::kGyro), 2);
  ASSERT_EQ(count(recs[0], EventType::kAccel), 2);
  for (const LogEvent& e : recs[0].events) {
    if (e.type == EventType::kGyro) EXPECT_NEAR(e.v[2], 3.14159265358979 / 2, 1e-9);  // deg/s -> rad/s
    if (e.type == EventType::kAccel) EXPECT_NEAR(e.v[2], 9.80665, 1e-9);              // g -> m/s^2
  }
  const std::string bad = dir_with("xio_bad", {{"s.csv", (header + "0,0,0,90,0,0,1,15,0,-41\n"
                                                                   "0.01,0,0,90,0,0,1\n")
                                                            .c_str()}});
  EXPECT_NE(expect_input_error("xio-fusion", bad).find("s.csv:3:"), std::string::npos);
  const std::string back = dir_with("xio_back", {{"s.csv", (header + "0.5,0,0,90,0,0,1,15,0,-41\n"
                                                                     "0.25,0,0,90,0,0,1,15,0,-41\n")
                                                              .c_str()}});
  EXPECT_NE(expect_input_error("xio-fusion", back).find("time goes backwards"), std::string::npos);
}

TEST(Importers, NgRssDistanceTable) {
  const std::string d = dir_with("ng", {{"RSS_x.csv",
                                         "device,elapsed,rss,mRSS10,mRSS100,dist,label\n"
                                         "phone,1.0,-53,-53.4,-56.2,20,1\n"
                                         "phone,1.2,-60,-55.0,-56.3,150,1\n"}});
  const auto recs = import_dataset("ng-rss-distance", d);
  ASSERT_EQ(recs.size(), 1u);
  ASSERT_EQ(recs[0].csv.size(), 3u);
  EXPECT_EQ(recs[0].csv[0], "beacon_id,distance_m,rssi_dbm");
  EXPECT_EQ(recs[0].csv[1], "phone,0.2,-53");  // centimetres -> metres
  EXPECT_EQ(recs[0].csv[2], "phone,1.5,-60");
  const std::string bad = dir_with("ng_bad", {{"RSS_y.csv",
                                               "device,elapsed,rss,mRSS10,mRSS100,dist,label\n"
                                               "phone,1.0,-53,-53.4,-56.2,0,1\n"}});
  EXPECT_NE(expect_input_error("ng-rss-distance", bad).find("RSS_y.csv:2:"), std::string::npos);
}

}  // namespace
}  // namespace indoorfuse::host

namespace indoorfuse::host {
namespace {

TEST(Importers, IlcFloorPlanBecomesASiteOfWallsThatTheParticlesKeepTo) {
  const std::string dir = test::data_dir() + "/ilc2020-sample/site1/F1/path_data_files";
  INDOORFUSE_REQUIRE_DATA(dir);
  const auto recs = import_dataset("ilc2020", dir);
  ASSERT_EQ(recs.size(), 6u);
  const ImportedRecording& r = recs[0];
  ASSERT_GT(r.site.walls.size(), 500u);  // the outline's and every shop's edges
  ASSERT_TRUE(r.site.bounds.has_value());
  EXPECT_NEAR(r.site.bounds->max_x_m, 239.817, 1e-3);  // floor_info.json's width
  // A site of walls alone is written and read back.
  const Site back = parse_site_text(site_to_json(r.site), "ilc.site.json");
  ASSERT_EQ(back.walls.size(), r.site.walls.size());
  EXPECT_TRUE(back.beacons.empty());
  EXPECT_NEAR(back.walls[7].x2_m, r.site.walls[7].x2_m, 1e-9);
  // best replays the walk on it (no radio: from the truth start), and its particles meet the walls.
  EventLog log;
  log.path = r.source;
  log.events = r.events;
  fusion::LocalizerConfig cfg = fusion::LocalizerConfig::preset(fusion::Mode::kBest);
  cfg.start = fusion::StartPolicy::kKnown;
  cfg.inertial.frame.alignment = orientation::FrameAlignment::kReferenceIsEnu;
  cfg.inertial.frame.forward_yaw_offset_rad = kPi / 2;
  std::uint32_t crossings = 0;
  ReplayOptions ro;
  ro.on_update = [&](const fusion::Localizer& l) { crossings = l.particle_filter().diagnostics().wall_crossings; };
  const ReplayResult with = replay(log, back, cfg, ro);
  EXPECT_GT(with.track.size(), 30u);
  EXPECT_GT(crossings, 0u);
  cfg.pf.site_walls = false;
  crossings = 0;
  const ReplayResult without = replay(log, back, cfg, ro);
  EXPECT_EQ(without.track.size(), with.track.size());
  EXPECT_EQ(crossings, 0u);
}

}  // namespace
}  // namespace indoorfuse::host
