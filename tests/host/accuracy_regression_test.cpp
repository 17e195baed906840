// Fast accuracy regression over ../shared/data: fails when any metric gets worse than the
// committed docs/accuracy.json by more than 5 % (an improvement is committed with a new JSON).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "accuracy/accuracy.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

TEST(AccuracyRegression, NoMetricWorseThanCommitted) {
  INDOORFUSE_REQUIRE_DATA(test::data_dir());
  std::ifstream in(std::string(INDOORFUSE_SOURCE_DIR) + "/docs/accuracy.json");
  ASSERT_TRUE(in) << "docs/accuracy.json missing";
  const nlohmann::json committed = nlohmann::json::parse(in);
  std::vector<std::string> missing, failures;
  const nlohmann::json now = rows_to_json(run_accuracy(test::data_dir(), &missing, &failures));
  for (const std::string& m : missing) std::printf("DATA MISSING: %s (not checked)\n", m.c_str());
  EXPECT_TRUE(failures.empty()) << (failures.empty() ? std::string() : failures.front());
  int compared = 0;
  for (const auto& old : committed) {
    for (const auto& cur : now) {
      if (cur["dataset"] != old["dataset"] || cur["metric"] != old["metric"]) continue;
      const double a = old["value"].get<double>(), b = cur["value"].get<double>();
      const double slack = 0.05 * std::fabs(a) + 1e-6;
      if (old["better"] == "lower") {
        EXPECT_LE(b, a + slack) << old["dataset"] << " " << old["metric"];
      } else {
        EXPECT_GE(b, a - slack) << old["dataset"] << " " << old["metric"];
      }
      std::printf("%-26s %-45s committed %.6g now %.6g\n",
                  old["dataset"].get<std::string>().c_str(),
                  old["metric"].get<std::string>().c_str(), a, b);
      ++compared;
    }
  }
  EXPECT_GT(compared, 0);
}

TEST(AccuracyRegression, RowsHaveTheDocumentedKeys) {
  INDOORFUSE_REQUIRE_DATA(test::data_dir());
  const nlohmann::json rows = rows_to_json(run_accuracy(test::data_dir(), nullptr));
  ASSERT_FALSE(rows.empty());
  for (const auto& r : rows) {
    for (const char* k :
         {"dataset", "protocol", "metric", "unit", "value", "peer", "better", "n"}) {
      EXPECT_TRUE(r.contains(k)) << k;
    }
    EXPECT_TRUE(r["better"] == "lower" || r["better"] == "higher");
  }
}

}  // namespace
}  // namespace indoorfuse::host
