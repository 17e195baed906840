#include "indoorfuse/host/importers.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include "indoorfuse/host/imu_logs.hpp"
#include "indoorfuse/host/input_error.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

std::string dir_with(const std::string& name, std::initializer_list<std::pair<const char*, const char*>> files) {
  const std::string d = ::testing::TempDir() + "indoorfuse_import_" + name;
  std::filesystem::create_directories(d);
  for (const auto& [f, text] : files) std::ofstream(d + "/" + f) << text;
  return d;
}

TEST(Importers, NavigineBleFromItsDescription) {
  // Files named freely: the importer recognises them by content.
  const std::string d = dir_with("nav", {{"tx.txt", "(1,2,AAAA) 0.0 0.0 BEACON\n(1,3,AAAA) 4.0 0.0 BEACON\n"},
                                         {"m.log", "1000 (1,2,AAAA) -60 BEACON\n1500 (1,3,AAAA) -65 BEACON\n"
                                                   "1700 (9,9,ZZZZ) -70 BEACON\n2600 (1,2,AAAA) -61 BEACON\n"},
                                         {"truth.log", "1.0 2.0 0.5 0 0\n1.5 2.0 1.6 0 0\n"}});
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
  EXPECT_EQ(truth, 2);
  EXPECT_EQ(recs[0].events.front().t_s, 0.0);  // time counted from the first measurement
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
  const std::string d = ::testing::TempDir() + "indoorfuse_import_oxopt/Pixel_X_Hard_InHand_1";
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

}  // namespace
}  // namespace indoorfuse::host
