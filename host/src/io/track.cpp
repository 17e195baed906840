#include "indoorfuse/host/io/track.hpp"

#include <cstdio>
#include <fstream>

#include "indoorfuse/host/io/csv.hpp"
#include "indoorfuse/host/io/finite_output.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/output_file.hpp"

namespace indoorfuse::host {

void write_track_csv(const std::string& path, const std::vector<TrackPoint>& track,
                     const std::vector<std::string>* room_names) {
  OutputFile file(path);
  write_track_csv(file.stream(), track, room_names);
  file.commit();
}

void write_track_csv(std::ostream& out, const std::vector<TrackPoint>& track,
                     const std::vector<std::string>* room_names) {
  for (const TrackPoint& p : track) {
    const std::string at = " of the track point at t = " + std::to_string(p.t_s) + " s";
    for (const auto& [v, name] : {std::pair{p.t_s, "t_s"}, {p.x_m, "x_m"}, {p.y_m, "y_m"}, {p.cov_xx, "cov_xx_m2"},
                                  {p.cov_xy, "cov_xy_m2"}, {p.cov_yy, "cov_yy_m2"}}) {
      require_finite(v, name + at);
    }
  }
  const bool rooms = room_names != nullptr && !room_names->empty();
  bool floors = false;
  for (const TrackPoint& p : track) floors = floors || p.has_floor;
  out << "t_s,x_m,y_m,status,source,cov_xx_m2,cov_xy_m2,cov_yy_m2" << (rooms ? ",room,room_p" : "")
      << (floors ? ",floor" : "") << "\n";
  char line[256];
  for (const TrackPoint& p : track) {
    std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%s,%s,%.6g,%.6g,%.6g", p.t_s, p.x_m, p.y_m,
                  to_string(p.status), fusion::to_string(p.source), p.cov_xx, p.cov_xy, p.cov_yy);
    out << line;
    if (rooms) {
      const bool known = p.room >= 0 && static_cast<std::size_t>(p.room) < room_names->size();
      std::snprintf(line, sizeof line, ",%.3f", p.room_probability);
      out << "," << quote_field(known ? (*room_names)[static_cast<std::size_t>(p.room)] : std::string()) << line;
    }
    if (floors) out << "," << (p.has_floor ? std::to_string(p.floor) : std::string());
    out << "\n";
  }
}

std::vector<TrackPoint> read_track_csv(const std::string& path) {
  const CsvTable table = read_csv(path, {"t_s", "x_m", "y_m"}, {"status"});
  std::vector<TrackPoint> track;
  for (const CsvRow& row : table.rows) {
    TrackPoint p;
    p.t_s = parse_finite(row.fields[0], path, row.line, "t_s");
    p.x_m = parse_finite(row.fields[1], path, row.line, "x_m");
    p.y_m = parse_finite(row.fields[2], path, row.line, "y_m");
    if (table.present[3] && !row.fields[3].empty()) {
      // The statuses of a position estimate are kept; any other word is a refused fix.
      p.status = Status::kNoData;
      for (Status s : {Status::kOk, Status::kDeadReckoning, Status::kOutsideBounds, Status::kDegenerate}) {
        if (row.fields[3] == to_string(s)) p.status = s;
      }
    }
    track.push_back(p);
  }
  if (track.empty()) throw InputError(path, 0, "no track rows after the header");
  return track;
}

}  // namespace indoorfuse::host
