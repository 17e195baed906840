// Tracks: the engine's estimates as rows, and the track CSV that `run --out` writes and `eval`
// reads.
#pragma once

#include <ostream>
#include <string>
#include <vector>

#include "indoorfuse/base/status.hpp"
#include "indoorfuse/fusion/localizer.hpp"

namespace indoorfuse::host {

struct TrackPoint {
  double t_s = 0;
  double x_m = 0;
  double y_m = 0;
  double cov_xx = 0, cov_xy = 0, cov_yy = 0;
  Status status = Status::kOk;
  fusion::EstimateSource source = fusion::EstimateSource::kNone;
  int room = -1;  ///< Index into Site::rooms, -1 outside every room (or a site without rooms).
  double room_probability = 0;
  bool has_floor = false;  ///< The barometric floor (a log with pressure events).
  int floor = 0;
};

/// Track CSV: `t_s,x_m,y_m,status,source,cov_xx_m2,cov_xy_m2,cov_yy_m2`, and `room,room_p` (the
/// published room's name, empty outside every room, and its probability) when `room_names`
/// (the site's rooms, by index) is given and not empty, and `floor` (the barometric floor, empty
/// before the first pressure reading) when any point has one. Written whole or not at all
/// (io/output_file.hpp).
void write_track_csv(const std::string& path, const std::vector<TrackPoint>& track,
                     const std::vector<std::string>* room_names = nullptr);
void write_track_csv(std::ostream& out, const std::vector<TrackPoint>& track,
                     const std::vector<std::string>* room_names = nullptr);
/// Reads `t_s,x_m,y_m` and, optionally, `status` (rows whose status is not a position estimate's
/// are kept with status no_data and not scored).
std::vector<TrackPoint> read_track_csv(const std::string& path);

}  // namespace indoorfuse::host
