// Rooms: which room a position is in, from a raster of the site's room polygons, and a published
// room that does not flap at a wall.
//
// RoomGrid: one byte per cell (kRoomCellM), the index of the room whose polygon holds the cell's
// centre (the first listed when polygons overlap), kNoRoom outside every room. A lookup is one
// multiply-add and a load, so the particle filter can weigh every particle by room at each
// estimate. rasterise_rooms() fills the caller's bytes from polygons (even-odd rule), without
// heap: on a host at load time, or once at boot on a receiver.
//
// RoomTracker: the room published with each estimate. The estimate's room probabilities (the
// particle mass in each room, or 1 for the room of a point estimate) change the published room
// only when another room's probability exceeds the published one's by switch_margin and is at
// least min_probability: a cloud straddling a wall (0.55 / 0.45 one step, 0.45 / 0.55 the next)
// does not flap. The first room is published when one holds min_probability.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse::fusion {

constexpr std::uint8_t kNoRoom = 0xFF;
constexpr std::size_t kMaxRooms = 254;
constexpr Real kRoomCellM = Real(0.25);

/// A room's outline: vertices in order (closed implicitly), in the caller's array.
struct RoomPolygon {
  Span<const Vec2> vertices;
  std::int32_t floor = 0;
};

struct RoomGrid {
  Vec2 origin_m;
  std::uint32_t cols = 0;
  std::uint32_t rows = 0;
  Span<const std::uint8_t> room;  ///< cols x rows, row-major.
  std::size_t rooms = 0;          ///< Rooms rasterised (indices 0 .. rooms - 1).
  /// The floor this raster is of (a multi-floor site has one raster per floor, same box).
  std::int32_t floor = 0;

  bool empty() const { return rooms == 0; }
  /// The room at p, or kNoRoom (also off the grid).
  std::uint8_t at(Vec2 p) const {
    const Real fx = (p.x - origin_m.x) * (Real(1) / kRoomCellM);
    const Real fy = (p.y - origin_m.y) * (Real(1) / kRoomCellM);
    if (!(fx >= 0 && fy >= 0 && fx < static_cast<Real>(cols) && fy < static_cast<Real>(rows))) return kNoRoom;
    return room[static_cast<std::size_t>(static_cast<std::uint32_t>(fy)) * cols + static_cast<std::uint32_t>(fx)];
  }
};

/// The centre of the raster cell nearest to p that lies in a room, within max_m of p: p itself
/// when p is in a room; false when no room cell is that near. Searches the square of cells
/// within max_m (at most (2 max_m / kRoomCellM + 1)^2 byte loads).
bool nearest_room_point(const RoomGrid& grid, Vec2 p, Real max_m, Vec2* q);

/// The raster's box over `rooms` (their vertices' extent): origin, cols and rows.
/// kInvalidArgument for no rooms, more than kMaxRooms or a polygon with fewer than 3 vertices;
/// kNonFiniteInput; kCapacityExceeded above max_cells cells.
[[nodiscard]] Status room_grid_size(Span<const RoomPolygon> rooms, std::size_t max_cells, RoomGrid* grid);

/// Fills `cells` (grid.cols x grid.rows bytes) and sets grid->room and grid->rooms. With
/// `only_floor`, only that floor's rooms are drawn (each keeps its index in `rooms`, so the
/// rasters of a multi-floor site share one numbering) and grid->floor is set to it.
[[nodiscard]] Status rasterise_rooms(Span<const RoomPolygon> rooms, Span<std::uint8_t> cells, RoomGrid* grid,
                                     const std::int32_t* only_floor = nullptr);

/// The raster of `floor` among `n` rasters (one per floor, or a single one for every floor).
inline const RoomGrid* room_grid_of(const RoomGrid* grids, std::size_t n, std::int32_t floor) {
  if (grids == nullptr || n == 0) return nullptr;
  if (n == 1) return grids;
  for (std::size_t k = 0; k < n; ++k) {
    if (grids[k].floor == floor) return &grids[k];
  }
  return nullptr;
}

struct RoomTrackerConfig {
  Real switch_margin = Real(0.2);    ///< Another room must lead the published one by this much.
  Real min_probability = Real(0.5);  ///< ... and hold at least this share.
  [[nodiscard]] Status validate() const;
};

class RoomTracker {
 public:
  explicit RoomTracker(const RoomTrackerConfig& config = {}) : config_(config) {}

  /// One estimate's room probabilities (`probability[r]` for rooms 0 .. n - 1; the rest of the
  /// mass is outside every room, which competes as "no room" once a room was published). Returns
  /// the published room (kNoRoom: outside every room, or no room has held min_probability yet).
  std::uint8_t update(const Real* probability, std::size_t n);
  std::uint8_t room() const { return room_; }
  /// The published room's probability at the last update (for kNoRoom: the mass outside rooms).
  Real probability() const { return probability_; }
  /// Changes of the published room so far.
  std::uint32_t changes() const { return changes_; }
  void reset() { *this = RoomTracker(config_); }

 private:
  RoomTrackerConfig config_;
  std::uint8_t room_ = kNoRoom;
  Real probability_ = 0;
  std::uint32_t changes_ = 0;
  bool started_ = false;
};

}  // namespace indoorfuse::fusion
