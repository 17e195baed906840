#include "indoorfuse/host/eval/report.hpp"

#include <cstdio>
#include <stdexcept>

namespace indoorfuse::host {

nlohmann::json stats_to_json(const ErrorStats& s, const std::string& unit, bool include_rmse) {
  const std::string u = "_" + unit;
  nlohmann::json j;
  j["n"] = s.n;
  j["mean" + u] = s.mean;
  j["std" + u] = s.std;
  j["min" + u] = s.min;
  j["max" + u] = s.max;
  j["range" + u] = s.range;
  j["p25" + u] = s.p25;
  j["p50" + u] = s.p50;
  j["p75" + u] = s.p75;
  j["p90" + u] = s.p90;
  j["iqr" + u] = s.iqr;
  if (include_rmse) j["rmse" + u] = s.rmse;
  return j;
}

ErrorStats summarize(std::vector<Real> values) {
  ErrorStats stats;
  if (values.empty()) return stats;
  const Status st = summarize_in_place(Span<Real>(values.data(), values.size()), &stats);
  if (st != Status::kOk) throw std::invalid_argument("non-finite value in statistics input");
  return stats;
}

std::string stats_table_header() {
  char buf[200];
  std::snprintf(buf, sizeof buf, "%-22s %6s %8s %8s %8s %8s %8s %8s %8s %8s %8s", "", "n", "mean",
                "std", "min", "max", "p25", "p50", "p75", "p90", "iqr");
  return buf;
}

std::string stats_table_row(const std::string& label, const ErrorStats& s) {
  char buf[240];
  std::snprintf(buf, sizeof buf, "%-22s %6zu %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f %8.3f",
                label.c_str(), s.n, static_cast<double>(s.mean), static_cast<double>(s.std),
                static_cast<double>(s.min), static_cast<double>(s.max), static_cast<double>(s.p25),
                static_cast<double>(s.p50), static_cast<double>(s.p75), static_cast<double>(s.p90),
                static_cast<double>(s.iqr));
  return buf;
}

}  // namespace indoorfuse::host
