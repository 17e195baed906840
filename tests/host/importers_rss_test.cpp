// The RSS-only dataset importers (kolakowski, position-annotated, uji-ble): small files made
// from the formats' descriptions, malformed input, and the public files when present.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "accuracy/accuracy.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

std::string tree(const std::string& name,
                 std::initializer_list<std::pair<const char*, const char*>> files) {
  const std::string d = indoorfuse::test::temp_dir() + "rss_" + name;
  std::filesystem::remove_all(d);
  for (const auto& [f, text] : files) {
    const std::filesystem::path p = std::filesystem::path(d) / f;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
  }
  return d;
}

int count(const ImportedRecording& r, EventType t) {
  int n = 0;
  for (const LogEvent& e : r.events) n += e.type == t;
  return n;
}

std::string error_of(const std::string& format, const std::string& path) {
  try {
    (void)import_dataset(format, path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(RssImporters, KolakowskiTablesByHeader) {
  const std::string d =
      tree("kol", {{"anchors.csv", "id,x,y,z\n1,0,0,2\n2,5,0,2\n3,0,5,2\n"},
                   {"layout.csv", "x,y\n0,0\n6,0\n6,6\n,\n0,6\n"},
                   {"calibration/a_df.csv",
                    ",ts,x,heading,y,rssi_1,rssi_2,rssi_3\n"
                    "0,1.0e+18,1.0,0.0,2.0,-60.5,,-70\n"
                    "1,1.0000000005e+18,1.5,0.0,2.0,-61,-65,\n"},
                   {"tests/walk_df.csv", ",ts,rssi_1,rssi_2,rssi_3\n0,2.0e+18,-50,-51,-52\n"}});
  const auto recs = import_dataset("kolakowski", d);
  ASSERT_EQ(recs.size(), 2u);
  const ImportedRecording& cal = recs[0];
  ASSERT_EQ(cal.site.beacons.size(), 3u);
  EXPECT_EQ(*cal.site.beacons[0].z_m, 2.0);
  ASSERT_TRUE(cal.site.bounds.has_value());
  EXPECT_EQ(cal.site.bounds->max_x_m, 6.0);
  EXPECT_EQ(count(cal, EventType::kAdvert), 4);  // empty cells: not received
  EXPECT_EQ(count(cal, EventType::kTruthPos), 2);
  for (const LogEvent& e : cal.events) {
    if (e.type == EventType::kTruthPos && e.t_s > 0.4) {
      EXPECT_DOUBLE_EQ(e.t_s, 0.5);  // ns -> s, from the first row
      EXPECT_DOUBLE_EQ(e.v[0], 1.5);
      EXPECT_DOUBLE_EQ(e.v[1], 2.0);
    }
  }
  EXPECT_NE(std::find(cal.comments.begin(), cal.comments.end(), "part calibration"),
            cal.comments.end());
  EXPECT_EQ(count(recs[1], EventType::kTruthPos), 0);  // a table without positions
  EXPECT_EQ(count(recs[1], EventType::kAdvert), 3);
}

TEST(RssImporters, KolakowskiRunsBesideTheirMerge) {
  // calib1 and calib2 one by one and merged: the merge stands for both.
  const std::string d = tree(
      "kol_merge", {{"anchors.csv", "id,x,y,z\n1,0,0,2\n"},
                    {"calibration/calib1_df.csv", ",ts,x,y,rssi_1\n0,1e18,0,0,-60\n"},
                    {"calibration/calib2_df.csv", ",ts,x,y,rssi_1\n0,2e18,1,0,-61\n"},
                    {"calibration/all_df.csv", ",ts,x,y,rssi_1\n0,1e18,0,0,-60\n1,2e18,1,0,-61\n"},
                    {"tests/robot_df.csv", ",ts,x,y,rssi_1\n0,3e18,2,0,-62\n"}});
  const auto recs = import_dataset("kolakowski", d);
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].name, "all_df");
  EXPECT_EQ(recs[1].name, "robot_df");
}

TEST(RssImporters, KolakowskiRefusesBadInput) {
  const std::string unknown =
      tree("kol_unknown", {{"anchors.csv", "id,x,y,z\n1,0,0,2\n"},
                           {"c/x_df.csv", ",ts,x,y,rssi_1,rssi_9\n0,1e18,0,0,-60,-61\n"}});
  EXPECT_NE(error_of("kolakowski", unknown).find("x_df.csv:1: column rssi_9"), std::string::npos)
      << error_of("kolakowski", unknown);
  const std::string bad =
      tree("kol_bad", {{"anchors.csv", "id,x,y,z\n1,0,0,2\n"},
                       {"c/x_df.csv", ",ts,x,y,rssi_1\n0,1e18,0,0,-60\n1,1e18,0,zero,-60\n"}});
  EXPECT_NE(error_of("kolakowski", bad).find("x_df.csv:3:"), std::string::npos)
      << error_of("kolakowski", bad);
  const std::string truncated =
      tree("kol_trunc", {{"anchors.csv", "id,x,y,z\n1,0,0,2\n"},
                         {"c/x_df.csv", ",ts,x,y,rssi_1\n0,1e18,0,0,-60\n1,2e18,0\n"}});
  EXPECT_NE(error_of("kolakowski", truncated).find("x_df.csv:3:"), std::string::npos);
  const std::string no_anchors = tree("kol_none", {{"c/x_df.csv", ",ts,rssi_1\n0,1e18,-60\n"}});
  EXPECT_NE(error_of("kolakowski", no_anchors).find("no anchor table"), std::string::npos);
}

constexpr const char* kDev =
    "Dongles:{\"aa\": [[0.0, 0.0, 2.3], 1, \"sensor1\"], \"bb\": [[10.0, 0.0, 2.3], 2, "
    "\"sensor2\"], "
    "\"cc\": [[0.0, 10.0, 1.2], 3, \"sensor3\"]}\nBeacons:{\"ee\": [[], 4, \"beacon1\"]}\n";

TEST(RssImporters, PositionAnnotatedTracksAndStaticSets) {
  const std::string d =
      tree("pa", {{"cnf/x.dev", kDev},
                  {"cnf/x.par", "{\"limits\": [0.0, 0.0, 12.0, 11.0]}"},
                  {"trk/walk_all_sensors.mbd",
                   "100.0,aa,ee,-60,1.0,2.0,1.8,1,0,0,0,1,0,0,0,1\n100.5,bb,ee,-70,1.0,2.0,1.8,1,0,"
                   "0,0,1,0,0,0,1\n"
                   "101.2,cc,ee,-65,1.5,2.0,1.8,1,0,0,0,1,0,0,0,1\n"},
                  {"hst/set_1/sensor1_5.00_4.00_1.85.mbd", "50.0,aa,ee,-61\n51.0,aa,ee,-62\n"},
                  {"hst/set_1/sensor2_5.00_4.00_1.85.mbd", "50.5,bb,ee,-71\n"},
                  {"hst/set_1/sensor3_7.00_4.00_1.85.mbd", "60.0,cc,ee,-66\n"}});
  const auto recs = import_dataset("position-annotated", d);
  ASSERT_EQ(recs.size(), 3u);  // two static positions, one track
  for (const auto& r : recs) {
    ASSERT_EQ(r.site.beacons.size(), 3u);
    ASSERT_TRUE(r.site.bounds.has_value());
    EXPECT_EQ(r.site.bounds->max_y_m, 11.0);
  }
  const ImportedRecording* track = nullptr;
  const ImportedRecording* merged = nullptr;
  for (const auto& r : recs) {
    if (r.name == "walk_all_sensors") track = &r;
    if (r.name == "hst_set_1_5_4_1.85") merged = &r;
  }
  ASSERT_NE(track, nullptr);
  ASSERT_NE(merged, nullptr) << recs[0].name << " " << recs[1].name << " " << recs[2].name;
  EXPECT_EQ(count(*track, EventType::kAdvert), 3);
  EXPECT_EQ(count(*track, EventType::kTruthPos), 2);  // repeated positions once
  EXPECT_EQ(count(*merged, EventType::kAdvert), 3);   // both receivers of that position
  EXPECT_EQ(merged->events.front().t_s, 0.0);
  EXPECT_NE(
      std::find(merged->comments.begin(), merged->comments.end(), "static_position_m 5 4 1.85"),
      merged->comments.end());
  for (const LogEvent& e : track->events) {
    if (e.type == EventType::kAdvert && e.t_s > 1.0) EXPECT_EQ(e.beacon_id, "sensor3");
  }
}

TEST(RssImporters, PositionAnnotatedFullLayout) {
  // The public tree has each track twice (receiver-wise parts in a folder, their merge beside
  // it) and static sets in two folders with the same set names: one recording each.
  const char* l1 = "100.0,aa,ee,-60,1.0,2.0,1.8,1,0,0,0,1,0,0,0,1\n";
  const char* l2 = "100.5,bb,ee,-70,1.0,2.0,1.8,1,0,0,0,1,0,0,0,1\n";
  const std::string both = std::string(l1) + l2;
  const std::string d =
      tree("pa_full",
           {{"cnf/x.dev", kDev},
            {"trk/walk_all_sensors.mbd", both.c_str()},
            {"trk/walk/sensor1_0.00_0.00_0.00.mbd", l1},
            {"trk/walk/sensor2_0.00_0.00_0.00.mbd", l2},
            {"trk/other/sensor1_0.00_0.00_0.00.mbd", "200.0,aa,ee,-61,3,3,1.8,1,0,0,0,1,0,0,0,1\n"},
            {"hst/set_1/sensor1_5.00_4.00_1.85.mbd", "50.0,aa,ee,-61\n"},
            {"fpt/set_1/sensor1_5.00_4.00_1.85.mbd", "70.0,aa,ee,-63\n"}});
  const auto recs = import_dataset("position-annotated", d);
  std::vector<std::string> names;
  for (const auto& r : recs) names.push_back(r.name);
  std::sort(names.begin(), names.end());
  const std::vector<std::string> expected = {"fpt_set_1_5_4_1.85", "hst_set_1_5_4_1.85", "other",
                                             "walk_all_sensors"};
  EXPECT_EQ(names, expected);
  for (const auto& r : recs) {
    if (r.name == "walk_all_sensors") EXPECT_EQ(count(r, EventType::kAdvert), 2);
  }
}

TEST(RssImporters, PositionAnnotatedRefusesBadInput) {
  const std::string unknown_rx = tree(
      "pa_rx", {{"cnf/x.dev", kDev}, {"trk/t.mbd", "1.0,zz,ee,-60,1,2,1.8,1,0,0,0,1,0,0,0,1\n"}});
  EXPECT_NE(error_of("position-annotated", unknown_rx).find("t.mbd:1: receiver zz"),
            std::string::npos)
      << error_of("position-annotated", unknown_rx);
  const std::string short_line = tree(
      "pa_short",
      {{"cnf/x.dev", kDev}, {"trk/t.mbd", "1.0,aa,ee,-60,1,2,1.8,1,0,0,0,1,0,0,0,1\n2.0,aa,ee\n"}});
  EXPECT_NE(error_of("position-annotated", short_line).find("t.mbd:2:"), std::string::npos);
  const std::string bad_name =
      tree("pa_name", {{"cnf/x.dev", kDev}, {"hst/s/sensor1_here.mbd", "1.0,aa,ee,-60\n"}});
  EXPECT_NE(error_of("position-annotated", bad_name).find("_<x>_<y>_<z>"), std::string::npos);
  const std::string bad_dev = tree(
      "pa_dev",
      {{"cnf/x.dev", "Dongles:{\"aa\": [[0, 0], 1, \"s\"]}\n"}, {"trk/t.mbd", "1.0,aa,ee,-60\n"}});
  EXPECT_NE(error_of("position-annotated", bad_dev).find("x.dev:1:"), std::string::npos);
}

TEST(RssImporters, UjiZonesPhonesCampaigns) {
  const std::string d =
      tree("uji", {{"data/dep/lib.csv", "id,x,y\n1,0,0\n2,4,0\n3,0,4\n"},
                   {"data/rss/lib_rss.csv", "-70,100,-80\n100,100,100\n-60,-65,-75\n"},
                   {"data/rss/lib_crd.csv", "1,1\n2,2\n3,1\n"},
                   {"data/rss/lib_ids.csv", "12200101\n12200102\n32300101\n"}});
  const auto recs = import_dataset("uji-ble", d);
  ASSERT_EQ(recs.size(), 2u);
  EXPECT_EQ(recs[0].name, "lib_samsung-a5_campaign2");
  EXPECT_EQ(count(recs[0], EventType::kAdvert), 2);  // 100 = not detected
  EXPECT_EQ(count(recs[0], EventType::kTruthPos), 2);
  EXPECT_EQ(count(recs[0], EventType::kScanEnd), 2);
  EXPECT_EQ(recs[1].name, "lib_samsung-s6_campaign3");
  EXPECT_EQ(count(recs[1], EventType::kAdvert), 3);
  const std::string missing = tree("uji_missing", {{"data/rss/lib_rss.csv", "-70,100,-80\n"}});
  EXPECT_NE(error_of("uji-ble", missing).find("beside it"), std::string::npos);
  const std::string ragged =
      tree("uji_ragged", {{"data/dep/lib.csv", "id,x,y\n1,0,0\n2,4,0\n3,0,4\n"},
                          {"data/rss/lib_rss.csv", "-70,100,-80\n-70,100\n"},
                          {"data/rss/lib_crd.csv", "1,1\n2,2\n"},
                          {"data/rss/lib_ids.csv", "12200101\n12200102\n"}});
  EXPECT_NE(error_of("uji-ble", ragged).find("lib_rss.csv:2:"), std::string::npos)
      << error_of("uji-ble", ragged);
}

TEST(RssImporters, PublicFiles) {
  const std::string kol = test::data_dir() + "/kolakowski-ble-rss-flat";
  const std::string pa = test::data_dir() + "/position-annotated-ble-rssi";
  const std::string uji = test::data_dir() + "/uji-ble-rss";
  INDOORFUSE_REQUIRE_DATA(kol);
  INDOORFUSE_REQUIRE_DATA(pa);
  INDOORFUSE_REQUIRE_DATA(uji);
  const auto k = import_dataset("kolakowski", kol);
  ASSERT_EQ(k.size(), 1u);
  EXPECT_EQ(k[0].site.beacons.size(), 6u);
  EXPECT_EQ(count(k[0], EventType::kTruthPos), 4104);  // the README's calibration points
  const auto p = import_dataset("position-annotated", pa);
  EXPECT_EQ(p.size(), 8u);  // 4 tracks + 4 static positions
  for (const auto& r : p) EXPECT_EQ(r.site.beacons.size(), 12u);
  const auto u = import_dataset("uji-ble", uji);
  EXPECT_EQ(u.size(), 6u);  // 3 phones x 2 campaigns
  int fingerprints = 0;
  for (const auto& r : u) fingerprints += count(r, EventType::kTruthPos);
  EXPECT_EQ(fingerprints, 2100);
}

TEST(RssProtocols, EstimatorsBeatTheirFallbacksOnRealData) {
  // Beyond the regression against docs/accuracy.json: on both datasets the filters must improve
  // on the single-window Gauss-Newton fix they are fed, and Gauss-Newton on linear LSQ.
  INDOORFUSE_REQUIRE_DATA(test::data_dir() + "/kolakowski-ble-rss-flat");
  std::map<std::string, double> v;
  for (const AccuracyRow& r : run_accuracy(test::data_dir(), nullptr))
    v[r.dataset + "|" + r.metric] = r.value;
  // A row that is missing fails (and its NaN fails every comparison), never reads as 0.
  auto row = [&v](const std::string& key) {
    const auto it = v.find(key);
    if (it == v.end()) ADD_FAILURE() << "no row " << key;
    return it == v.end() ? std::nan("") : it->second;
  };
  for (const std::string ds :
       {"kolakowski-ble-rss-flat|track (1 s windows)", "position-annotated-ble-rssi|tracks"}) {
    const double lsq = row(ds + ", LSQ mean error"), gn = row(ds + ", Gauss-Newton mean error");
    const double kf = row(ds + ", RSSI-only KF mean error"), pf = row(ds + ", RSSI-only PF mean error");
    ASSERT_GT(lsq, 0) << ds;
    EXPECT_LT(gn, lsq) << ds;
    EXPECT_LT(kf, gn) << ds;
    EXPECT_LT(pf, gn) << ds;
    EXPECT_LT(row(ds + ", engine (best, no IMU) mean error"), gn) << ds;  // the shipped engine too
  }
}

TEST(RssTable, WideAndLongTablesWithABeaconList) {
  const std::string d = tree("table", {{"beacons.csv", "beacon_id,x_m,y_m,rssi_at_1m_dbm,path_loss_exponent\n"
                                                       "A,0,0,-59,2\n\"B,2\",8,0,-60,2.1\nC,0,8,-59,2\n"},
                                      {"wide.csv", "# not_heard -105\npoint,x_m,y_m,A,\"B,2\",C\n"
                                                   "p1,1,1,-62,-78,-77\np2,4,4,-71,-71,-105\np3,6,2,-76,-64,\n"},
                                      {"long.csv", "t_s,beacon_id,rssi_dbm,x_m,y_m\n0.5,A,-62,1,1\n"
                                                   "0.5,C,-77,1,1\n0.5,Z,-70,1,1\n1.5,A,100,,\n1.5,C,-80,,\n"}});
  const std::vector<ImportedRecording> recs = import_dataset("rss-table", d);
  ASSERT_EQ(recs.size(), 2u);  // sorted: long, wide
  const ImportedRecording& lg = recs[0];
  const ImportedRecording& wd = recs[1];
  ASSERT_EQ(wd.site.beacons.size(), 3u);
  EXPECT_EQ(wd.site.beacons[1].id, "B,2");
  EXPECT_EQ(*wd.site.beacons[1].path_loss_exponent, 2.1);
  EXPECT_EQ(count(wd, EventType::kAdvert), 7);  // -105 and the empty cell are not heard
  EXPECT_EQ(count(wd, EventType::kScanEnd), 3);
  EXPECT_EQ(count(wd, EventType::kTruthPos), 3);
  EXPECT_EQ(wd.events.back().t_s, 2.0);  // points 1 s apart
  // Long form: rows of one time together; Z is not in the list (left out, named); 100 = not heard.
  EXPECT_EQ(count(lg, EventType::kAdvert), 3);
  EXPECT_EQ(count(lg, EventType::kScanEnd), 2);
  EXPECT_EQ(count(lg, EventType::kTruthPos), 1);
  bool named = false;
  for (const std::string& c : lg.comments) named = named || c.find("left out: Z") != std::string::npos;
  EXPECT_TRUE(named);
  // Refusals with file:line.
  const std::string back = tree("table_back", {{"t.csv", "t_s,A\n2,-60\n1,-61\n"}});
  EXPECT_NE(error_of("rss-table", back).find("t.csv:3: t_s goes backwards"), std::string::npos) << error_of("rss-table", back);
  const std::string bad = tree("table_bad", {{"t.csv", "t_s,A\n1,loud\n"}});
  EXPECT_NE(error_of("rss-table", bad).find("t.csv:2:"), std::string::npos) << error_of("rss-table", bad);
  const std::string none = tree("table_none", {{"x.csv", "a,b\n1,2\n"}});
  EXPECT_NE(error_of("rss-table", none).find("no RSS table"), std::string::npos);
}

}  // namespace
}  // namespace indoorfuse::host
