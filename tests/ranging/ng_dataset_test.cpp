// The joint path-loss fit on a real RSSI-vs-distance sweep nobody here recorded
// (../shared/data/ng-ble-rss-distance, Ng et al. 2021), checked against numpy.polyfit.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "test_support.hpp"

namespace indoorfuse::ranging {
namespace {

std::string run(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[256];
  while (pipe && fgets(buf, sizeof buf, pipe.get())) out += buf;
  return out;
}

TEST(NgDataset, JointFitMatchesNumpyPolyfit) {
  const std::string path = test::data_dir() + "/ng-ble-rss-distance/HandHand/RSS_humanHH.csv";
  INDOORFUSE_REQUIRE_DATA(path);
  const host::CsvTable table = host::read_csv(path, {"dist", "rss"});
  std::vector<RssiDistanceSample> samples;
  for (const host::CsvRow& row : table.rows) {
    const double d_cm = host::parse_finite(row.fields[0], path, row.line, "dist");
    const double rss = host::parse_finite(row.fields[1], path, row.line, "rss");
    samples.push_back({static_cast<Real>(d_cm / 100.0), static_cast<Real>(rss)});
  }
  ASSERT_GT(samples.size(), 19000u);
  PathLossFit fit;
  ASSERT_EQ(fit_joint(Span<const RssiDistanceSample>(samples.data(), samples.size()), &fit),
            Status::kOk);

  const std::string oracle =
      std::string(INDOORFUSE_SOURCE_DIR) + "/tests/oracles/pathloss_polyfit.py";
  const std::string out = run("/usr/bin/python3 " + oracle + " '" + path + "' dist rss 0.01");
  double gamma = 0, p0 = 0, sigma = 0;
  ASSERT_EQ(std::sscanf(out.c_str(), "%lf %lf %lf", &gamma, &p0, &sigma), 3)
      << "oracle failed (needs Debian python3-numpy): '" << out << "'";
  EXPECT_NEAR(fit.model.exponent, gamma, 1e-4 * gamma + 1e-5);
  EXPECT_NEAR(fit.model.rssi_at_1m_dbm, p0, 1e-3);
  EXPECT_NEAR(fit.model.shadowing_sigma_db, sigma, 1e-3);
  // Physical sanity of this sweep: RSSI falls with distance, a few dB of shadowing.
  EXPECT_GT(fit.model.exponent, 0.5);
  EXPECT_LT(fit.model.exponent, 4.0);
  std::printf("ng-ble-rss-distance: gamma %.4f, RSSI(1 m) %.2f dBm, sigma %.2f dB, n %zu\n",
              static_cast<double>(fit.model.exponent),
              static_cast<double>(fit.model.rssi_at_1m_dbm),
              static_cast<double>(fit.model.shadowing_sigma_db), fit.n);
}

}  // namespace
}  // namespace indoorfuse::ranging
