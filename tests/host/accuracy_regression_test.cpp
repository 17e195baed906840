// Fast accuracy regression over ../shared/data: fails when any metric gets worse than the
// committed docs/accuracy.json by more than 5 % (percentages: 0.5 points), or when a committed
// row of a dataset that is present no longer comes out (an improvement is committed with a new
// JSON; a row made worse with its reason in docs/accuracy-changes.md).
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "accuracy/accuracy.hpp"
#include "test_support.hpp"

namespace indoorfuse::host {
namespace {

/// What the gate refuses, one message per violation: a committed row worse than its slack
/// (5 % of the value; half a point of a percentage), or a committed row of a dataset that is
/// here that no longer comes out (a protocol that returns nothing).
std::vector<std::string> gate_violations(const nlohmann::json& committed, const nlohmann::json& now,
                                         const std::vector<std::string>& missing_datasets, int* compared) {
  std::vector<std::string> out;
  *compared = 0;
  for (const auto& old : committed) {
    bool present = false;
    for (const auto& cur : now) {
      if (cur["dataset"] != old["dataset"] || cur["metric"] != old["metric"]) continue;
      present = true;
      ++*compared;
      const double a = old["value"].get<double>(), b = cur["value"].get<double>();
      const double slack = (old["unit"] == "%" ? 0.5 : 0.05 * std::fabs(a)) + 1e-6;
      const bool worse = old["better"] == "lower" ? b > a + slack : b < a - slack;
      std::printf("%-26s %-45s committed %.6g now %.6g\n", old["dataset"].get<std::string>().c_str(),
                  old["metric"].get<std::string>().c_str(), a, b);
      if (worse) {
        out.push_back("worse: " + old["dataset"].get<std::string>() + " / " + old["metric"].get<std::string>() + ": " +
                      std::to_string(a) + " -> " + std::to_string(b));
      }
    }
    bool dataset_missing = false;
    for (const std::string& m : missing_datasets) dataset_missing = dataset_missing || old["dataset"] == m;
    if (!present && !dataset_missing) {
      out.push_back("vanished: " + old["dataset"].get<std::string>() + " / " + old["metric"].get<std::string>());
    }
  }
  return out;
}

nlohmann::json row(const char* dataset, const char* metric, double value, const char* unit, const char* better) {
  return {{"dataset", dataset}, {"metric", metric}, {"value", value}, {"unit", unit}, {"better", better}};
}

TEST(AccuracyRegression, TheGateHasNoHoles) {
  const nlohmann::json committed = {row("d", "error", 1.0, "m", "lower"), row("d", "accuracy", 99.6, "%", "higher"),
                                    row("gone", "error", 2.0, "m", "lower")};
  int n = 0;
  // Within slack: 4 % worse, a percentage 0.4 points down; "gone" is a dataset that is absent.
  EXPECT_TRUE(gate_violations(committed, {row("d", "error", 1.04, "m", "lower"), row("d", "accuracy", 99.2, "%", "higher")},
                              {"gone"}, &n)
                  .empty());
  EXPECT_EQ(n, 2);
  // 6 % worse; a percentage 0.6 points down (relative 0.6 %, which a 5 % rule let through).
  EXPECT_EQ(gate_violations(committed, {row("d", "error", 1.06, "m", "lower"), row("d", "accuracy", 99.0, "%", "higher")},
                            {"gone"}, &n)
                .size(),
            2u);
  // A row of a present dataset that no longer comes out.
  const std::vector<std::string> v =
      gate_violations(committed, nlohmann::json::array({row("d", "error", 1.0, "m", "lower")}), {"gone"}, &n);
  ASSERT_EQ(v.size(), 1u);
  EXPECT_NE(v[0].find("vanished: d / accuracy"), std::string::npos);
}

TEST(AccuracyRegression, NoMetricWorseThanCommitted) {
  INDOORFUSE_REQUIRE_DATA(test::data_dir());
  std::ifstream in(std::string(INDOORFUSE_SOURCE_DIR) + "/docs/accuracy.json");
  ASSERT_TRUE(in) << "docs/accuracy.json missing";
  const nlohmann::json committed = nlohmann::json::parse(in);
  std::vector<std::string> missing, failures;
  const nlohmann::json now = rows_to_json(run_accuracy(test::data_dir(), &missing, &failures));
  for (const std::string& m : missing) std::printf("DATA MISSING: %s (not checked)\n", m.c_str());
  if (test::on_ci()) EXPECT_TRUE(missing.empty()) << "a dataset is missing under CI=true";
  EXPECT_TRUE(failures.empty()) << (failures.empty() ? std::string() : failures.front());
  int compared = 0;
  for (const std::string& v : gate_violations(committed, now, missing, &compared)) ADD_FAILURE() << v;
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
