// The accuracy benchmark on the public datasets (`indoorfuse bench accuracy`): fixed protocols,
// one row per metric, beside the peers' figures where there are some.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::host {

struct AccuracyRow {
  std::string dataset;
  std::string protocol;
  std::string metric;
  std::string unit;
  double value = 0;
  std::optional<double> peer;
  std::string better;  ///< "lower" or "higher"
  int n = 0;           ///< What the figure was computed over.
};

/// Runs every protocol whose dataset folder exists under `data_dir`; `missing` lists those
/// that do not. A dataset whose files are malformed does not stop the others: with `failures`
/// given, each such dataset adds "folder: file:line: reason" there and the run goes on;
/// without it the first InputError propagates.
/// With `skipped` given, every file a protocol's import passed over is added there as
/// "folder: file: why" (SkippedFiles), so that no file is left out silently.
/// With `best` given, every protocol runs that config wherever it runs the `best` preset (an
/// ablation on real data, `bench accuracy --best-config`), and each row's protocol ends with
/// " [best: " + best_label + "]", so that no such row is taken for the project's.
std::vector<AccuracyRow> run_accuracy(const std::string& data_dir, std::vector<std::string>* missing,
                                      std::vector<std::string>* failures = nullptr,
                                      std::vector<std::string>* skipped = nullptr,
                                      const fusion::LocalizerConfig* best = nullptr,
                                      const std::string& best_label = "");

/// The folders under `data_dir` that no protocol scores, each as "folder: why" (the importer
/// that recognises it, if one does, or that none does), so that nothing is skipped silently.
std::vector<std::string> unscored_folders(const std::string& data_dir);

nlohmann::json rows_to_json(const std::vector<AccuracyRow>& rows);
std::string rows_to_markdown(const std::vector<AccuracyRow>& rows);

}  // namespace indoorfuse::host
