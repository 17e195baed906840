#include "indoorfuse/fusion/room_map.hpp"

#include <cmath>

namespace indoorfuse::fusion {
namespace {

/// Even-odd rule: does the horizontal ray from p cross the polygon's edges an odd number of times?
bool inside(Vec2 p, Span<const Vec2> v) {
  bool in = false;
  for (std::size_t i = 0, j = v.size() - 1; i < v.size(); j = i++) {
    if ((v[i].y > p.y) != (v[j].y > p.y) && p.x < (v[j].x - v[i].x) * (p.y - v[i].y) / (v[j].y - v[i].y) + v[i].x) {
      in = !in;
    }
  }
  return in;
}

}  // namespace

Status room_grid_size(Span<const RoomPolygon> rooms, std::size_t max_cells, RoomGrid* grid) {
  if (rooms.size() == 0 || rooms.size() > kMaxRooms) return Status::kInvalidArgument;
  Vec2 lo{0, 0}, hi{0, 0};
  bool first = true;
  for (const RoomPolygon& r : rooms) {
    if (r.vertices.size() < 3) return Status::kInvalidArgument;
    for (const Vec2& v : r.vertices) {
      if (!is_finite(v.x) || !is_finite(v.y)) return Status::kNonFiniteInput;
      if (first) {
        lo = hi = v;
        first = false;
      }
      lo = {v.x < lo.x ? v.x : lo.x, v.y < lo.y ? v.y : lo.y};
      hi = {v.x > hi.x ? v.x : hi.x, v.y > hi.y ? v.y : hi.y};
    }
  }
  const Real cols = (hi.x - lo.x) / kRoomCellM + 1, rows = (hi.y - lo.y) / kRoomCellM + 1;
  if (!(cols * rows <= static_cast<Real>(max_cells))) return Status::kCapacityExceeded;
  RoomGrid g;
  g.origin_m = lo;
  g.cols = static_cast<std::uint32_t>(cols);
  g.rows = static_cast<std::uint32_t>(rows);
  *grid = g;
  return Status::kOk;
}

Status rasterise_rooms(Span<const RoomPolygon> rooms, Span<std::uint8_t> cells, RoomGrid* grid,
                       const std::int32_t* only_floor) {
  if (rooms.size() == 0 || rooms.size() > kMaxRooms) return Status::kInvalidArgument;
  if (cells.size() != static_cast<std::size_t>(grid->cols) * grid->rows) return Status::kCapacityExceeded;
  for (std::uint32_t r = 0; r < grid->rows; ++r) {
    for (std::uint32_t c = 0; c < grid->cols; ++c) {
      const Vec2 centre{grid->origin_m.x + (static_cast<Real>(c) + Real(0.5)) * kRoomCellM,
                        grid->origin_m.y + (static_cast<Real>(r) + Real(0.5)) * kRoomCellM};
      std::uint8_t id = kNoRoom;
      for (std::size_t k = 0; k < rooms.size() && id == kNoRoom; ++k) {
        if (only_floor != nullptr && rooms[k].floor != *only_floor) continue;
        if (inside(centre, rooms[k].vertices)) id = static_cast<std::uint8_t>(k);
      }
      cells[static_cast<std::size_t>(r) * grid->cols + c] = id;
    }
  }
  grid->room = Span<const std::uint8_t>(cells.data(), cells.size());
  grid->rooms = rooms.size();
  if (only_floor != nullptr) grid->floor = *only_floor;
  return Status::kOk;
}

Status RoomTrackerConfig::validate() const {
  if (!is_finite(switch_margin) || !(switch_margin >= 0) || !(switch_margin < 1)) return Status::kInvalidConfig;
  if (!is_finite(min_probability) || !(min_probability >= 0) || !(min_probability <= 1)) return Status::kInvalidConfig;
  return Status::kOk;
}

std::uint8_t RoomTracker::update(const Real* probability, std::size_t n) {
  std::size_t best = 0;
  for (std::size_t r = 1; r < n; ++r) {
    if (probability[r] > probability[best]) best = r;
  }
  // Outside every room is a room of its own here, once a room was published: the walker
  // leaving for a corridor is published as no room once that mass leads. Before that, the
  // tracker waits for a room to hold min_probability.
  Real outside = 1;
  for (std::size_t r = 0; r < n; ++r) outside -= probability[r];
  if (!started_) {
    if (n > 0 && probability[best] >= config_.min_probability) {
      room_ = static_cast<std::uint8_t>(best);
      started_ = true;
    }
    probability_ = started_ ? probability[room_] : Real(0);
    return room_;
  }
  const Real current = room_ != kNoRoom && room_ < n ? probability[room_] : outside;
  const bool to_room = n > 0 && probability[best] >= outside;
  const std::uint8_t lead = to_room ? static_cast<std::uint8_t>(best) : kNoRoom;
  const Real lead_p = to_room ? probability[best] : outside;
  if (lead != room_ && lead_p >= config_.min_probability && lead_p > current + config_.switch_margin) {
    ++changes_;
    room_ = lead;
  }
  probability_ = room_ != kNoRoom && room_ < n ? probability[room_] : outside;
  return room_;
}

bool nearest_room_point(const RoomGrid& grid, Vec2 p, Real max_m, Vec2* q) {
  if (grid.empty() || !is_finite(p.x) || !is_finite(p.y) || !(max_m >= 0)) return false;
  if (grid.at(p) != kNoRoom) {
    *q = p;
    return true;
  }
  const Real fx = (p.x - grid.origin_m.x) / kRoomCellM, fy = (p.y - grid.origin_m.y) / kRoomCellM;
  const Real reach = max_m / kRoomCellM;
  // The square of cells within reach of p, clipped to the grid (empty when p is far off it).
  const Real lo_x = std::fmax(Real(0), std::floor(fx - reach)), hi_x = std::fmin(static_cast<Real>(grid.cols) - 1, std::floor(fx + reach));
  const Real lo_y = std::fmax(Real(0), std::floor(fy - reach)), hi_y = std::fmin(static_cast<Real>(grid.rows) - 1, std::floor(fy + reach));
  if (!(lo_x <= hi_x) || !(lo_y <= hi_y)) return false;
  const Real max2 = max_m * max_m;
  Real best = max2;
  bool found = false;
  for (auto row = static_cast<std::uint32_t>(lo_y); row <= static_cast<std::uint32_t>(hi_y); ++row) {
    for (auto col = static_cast<std::uint32_t>(lo_x); col <= static_cast<std::uint32_t>(hi_x); ++col) {
      if (grid.room[static_cast<std::size_t>(row) * grid.cols + col] == kNoRoom) continue;
      const Vec2 c{grid.origin_m.x + (static_cast<Real>(col) + Real(0.5)) * kRoomCellM,
                   grid.origin_m.y + (static_cast<Real>(row) + Real(0.5)) * kRoomCellM};
      const Real d2 = (c.x - p.x) * (c.x - p.x) + (c.y - p.y) * (c.y - p.y);
      if (d2 <= best) {
        best = d2;
        *q = c;
        found = true;
      }
    }
  }
  return found;
}

}  // namespace indoorfuse::fusion
