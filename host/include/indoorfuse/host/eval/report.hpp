// Shared output shapes of the tools: error statistics as JSON and as a table row.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "indoorfuse/base/error_stats.hpp"

namespace indoorfuse::host {

/// {"n", "mean_<unit>", "std_<unit>", "min_<unit>", "max_<unit>", "range_<unit>", "p25_<unit>",
///  "p50_<unit>", "p75_<unit>", "p90_<unit>", "iqr_<unit>"}: the shape of the seed's tables.
/// With include_rmse, also "rmse_<unit>".
nlohmann::json stats_to_json(const ErrorStats& stats, const std::string& unit,
                             bool include_rmse = false);

/// Summarises a copy of values (throws std::invalid_argument on NaN/inf; empty gives n = 0).
ErrorStats summarize(std::vector<Real> values);

/// Column titles and one formatted row for a human-readable statistics table.
std::string stats_table_header();
std::string stats_table_row(const std::string& label, const ErrorStats& stats);

}  // namespace indoorfuse::host
