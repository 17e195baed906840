// Path-loss fit on the Ng et al. RSS-distance tables.
#include "accuracy_protocols.hpp"
#include "indoorfuse/fusion/inertial_front_end.hpp"
#include "indoorfuse/host/eval/beacon_fits.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "indoorfuse/fusion/localizer.hpp"
#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/import/importers.hpp"
#include "indoorfuse/host/eval/imu_calibration.hpp"
#include "indoorfuse/host/io/imu_logs.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/runtime/replay.hpp"
#include "indoorfuse/host/eval/report.hpp"
#include "indoorfuse/host/eval/step_counting.hpp"
#include "indoorfuse/orientation/mahony_ahrs.hpp"
#include "indoorfuse/ranging/path_loss_fit.hpp"
#include "indoorfuse/steps/step_detector.hpp"
#include "indoorfuse/steps/weinberg_calibration.hpp"
#include "indoorfuse/trilateration/trilaterator.hpp"

namespace indoorfuse::host::detail {

void ng_protocol(const std::string& dir, std::vector<AccuracyRow>* rows) {
  std::vector<ranging::RssiDistanceSample> samples;
  for (const ImportedRecording& r : import_dataset("ng-rss-distance", dir)) {
    for (std::size_t i = 1; i < r.csv.size(); ++i) {
      const auto c1 = r.csv[i].find(','), c2 = r.csv[i].find(',', c1 + 1);
      samples.push_back({static_cast<Real>(std::stod(r.csv[i].substr(c1 + 1, c2 - c1 - 1))),
                         static_cast<Real>(std::stod(r.csv[i].substr(c2 + 1)))});
    }
  }
  ranging::PathLossFit fit;
  if (ranging::fit_joint(Span<const ranging::RssiDistanceSample>(samples.data(), samples.size()),
                         &fit) != Status::kOk)
    return;
  const int n = static_cast<int>(fit.n);
  char protocol[160];
  std::snprintf(protocol, sizeof protocol,
                "joint log-distance fit of all readings: gamma %.3f, RSSI(1 m) %.2f dBm",
                static_cast<double>(fit.model.exponent),
                static_cast<double>(fit.model.rssi_at_1m_dbm));
  rows->push_back({"ng-ble-rss-distance", protocol, "residual sigma", "dB",
                   static_cast<double>(fit.model.shadowing_sigma_db), std::nullopt, "lower", n});
  rows->push_back({"ng-ble-rss-distance", protocol, "exponent standard error", "",
                   static_cast<double>(fit.exponent_stderr), std::nullopt, "lower", n});
}

}  // namespace indoorfuse::host::detail
