// Building a radio map (fusion::RadioMap) from surveyed training points.
//
// Each mapped beacon's field is its path-loss model plus a kernel-smoothed correction from the
// survey: with r_k the training readings' residuals against the model and w_k a Gaussian kernel
// of bandwidth h about each reading's position,
//   mu(x) = PL(x) + sum_k w_k(x) r_k / (lambda + sum_k w_k(x)),
// so the map follows the survey where it is dense and falls back to the model where the survey
// did not go (lambda, the prior weight, counts in readings). It is the posterior mean of a
// residual field with a kernel prior, in its simplest form (Nadaraya-Watson with shrinkage).
// The model is the site's calibration when the beacon has one, else fitted on the training
// readings (fit_beacons).
//
// h and lambda, when not given, are chosen on the training points alone: the pair with the
// lowest leave-one-cell-out error of the readings (readings binned on the map's cells first, so
// repeated readings at one spot leave together), over a fixed grid of candidates. Each field's
// sigma is that same held-out error's RMS (at least 1 dB): what the likelihood should expect
// of a reading away from the survey's own spots. Decision 0020.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/fusion/radio_map.hpp"
#include "indoorfuse/host/io/event_log.hpp"
#include "indoorfuse/host/io/site.hpp"
#include "indoorfuse/ranging/path_loss.hpp"

namespace indoorfuse::host {

/// One reading of a survey: where, which beacon (its index in the site), what RSSI.
struct TrainingReading {
  double x_m = 0;
  double y_m = 0;
  std::size_t beacon = 0;
  double rssi_dbm = 0;
};

struct RadioMapOptions {
  double cell_m = 0.5;                 ///< Node spacing (also the cross-validation's bins).
  std::optional<double> bandwidth_m;   ///< h; none: chosen by cross-validation.
  std::optional<double> prior_weight;  ///< lambda; none: chosen by cross-validation.
  std::size_t min_readings = 3;        ///< A beacon with fewer readings is not mapped.
  std::size_t max_nodes = std::size_t{1} << 22;  ///< Refused beyond (per field).
};

/// A built map and the arrays its view points into. Movable (the view moves with its vector),
/// not copyable.
struct BuiltRadioMap {
  fusion::RadioMap map;
  std::vector<Real> nodes;
  /// Per site beacon: its field, or -1 (not mapped: too few readings).
  std::vector<std::int32_t> field_of_beacon;
  /// Per field: the site beacon, its sigma (dB) and the model the map corrects.
  std::vector<std::size_t> beacon_of_field;
  std::vector<double> sigma_db;
  std::vector<ranging::PathLossModel> prior;
  double bandwidth_m = 0;
  double prior_weight = 0;
  double cv_rmse_db = 0;  ///< The chosen pair's held-out RMS error over every reading.
  std::size_t readings = 0;

  BuiltRadioMap() = default;
  BuiltRadioMap(const BuiltRadioMap&) = delete;
  BuiltRadioMap& operator=(const BuiltRadioMap&) = delete;
  BuiltRadioMap(BuiltRadioMap&&) = default;
  BuiltRadioMap& operator=(BuiltRadioMap&&) = default;
};

/// The map over [lo, hi] (nodes every cell_m from lo, at least 2 x 2). `beacons`: every site
/// beacon's position; `models`: its calibration, or none (fitted on the readings). Throws
/// std::invalid_argument for a box that is empty or too large, readings that are not finite or
/// name a beacon beyond the table, or no beacon with min_readings readings.
BuiltRadioMap build_radio_map(const std::vector<Vec2>& beacons,
                              const std::vector<std::optional<ranging::PathLossModel>>& models,
                              const std::vector<TrainingReading>& readings, Vec2 lo, Vec2 hi,
                              const RadioMapOptions& options);

/// A survey from a recording with truth (any importer's or the simulator's event log): each
/// advert of a site beacon at the truth position interpolated to its time. Adverts before the
/// first or after the last truth_pos, or between two more than `max_gap_s` apart (nobody knows
/// where the receiver was), are left out; so are adverts of beacons the site does not have
/// (counted in unknown_beacon).
struct SurveyFromLog {
  std::vector<SiteSurveyPoint> points;
  std::size_t unknown_beacon = 0;  ///< Adverts of ids the site has not.
  std::size_t without_truth = 0;   ///< Adverts outside the truth's span or in a gap.
};
SurveyFromLog survey_from_log(const EventLog& log, const Site& site, double max_gap_s = 2.0);

}  // namespace indoorfuse::host
