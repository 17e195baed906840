// Walls a walker cannot cross, with a uniform-grid index so that testing one step costs what
// the walls near it cost, not what the map holds.
//
// The map is a table of segments (a door is a gap between two of them) and a grid over their
// bounding box: cell c lists the segments that touch it (compressed rows: cell_first[c] ..
// cell_first[c + 1] in cell_items). A step from p to q is tested against the segments listed
// in the cells its bounding box covers; with cells larger than a step that is one to four
// cells. The segment test is exact in orientation signs: a step crosses a wall when each
// segment's end points lie strictly on opposite sides of the other's line (touching an end or
// running along a wall is not a crossing).
//
// Memory: the caller owns the segments and both index arrays (constant data on a
// microcontroller, vectors on a host) and they must outlive the map; wall_index_size() gives
// the arrays' sizes and build_wall_index() fills them, in O(cells + segments x cells touched),
// without allocating. No heap, no I/O.
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse::fusion {

struct WallSegment {
  Vec2 a_m;
  Vec2 b_m;
};

/// The grid's geometry: origin (the walls' lower-left corner), cell size and counts.
struct WallGrid {
  Vec2 origin_m;
  Real cell_m = Real(2);
  std::uint32_t cols = 0;
  std::uint32_t rows = 0;
  std::size_t cells() const { return static_cast<std::size_t>(cols) * rows; }
};

/// The grid over `walls` with cells of `cell_m` (> 0) and the index's sizes: `cell_first`
/// needs grid->cells() + 1 entries, `cell_items` *items. kInvalidArgument for a non-positive
/// cell, kNonFiniteInput for a non-finite end point, kCapacityExceeded when the grid would
/// have more than max_cells cells (walls kilometres apart at a small cell).
[[nodiscard]] Status wall_index_size(Span<const WallSegment> walls, Real cell_m, std::size_t max_cells,
                                     WallGrid* grid, std::size_t* items);

/// Fills the index for `grid` (from wall_index_size). The arrays must have the sizes it gave:
/// kCapacityExceeded otherwise.
[[nodiscard]] Status build_wall_index(Span<const WallSegment> walls, const WallGrid& grid,
                                      Span<std::uint32_t> cell_first, Span<std::uint32_t> cell_items);

/// Clearance: for each cell of a fine grid (cells of kClearanceCellM), how far every point of the
/// cell is from the nearest wall, in centimetres, saturated at 255. A move shorter than its start
/// cell's clearance crosses nothing, which one byte load tells; only moves near a wall search
/// the index. Optional (crosses() is exact without it, only slower).
constexpr Real kClearanceCellM = Real(0.25);
struct WallClearance {
  Vec2 origin_m;
  std::uint32_t cols = 0;
  std::uint32_t rows = 0;
  Span<const std::uint8_t> clearance_cm;  ///< cols x rows, row-major.
};

/// The clearance grid's size for an index `grid` (it covers the same box): cols * rows bytes.
void wall_clearance_size(const WallGrid& grid, std::uint32_t* cols, std::uint32_t* rows);

/// True when the open segments p-q and a-b cross (see the file comment).
bool segments_cross(Vec2 p, Vec2 q, Vec2 a, Vec2 b);

class WallMap {
 public:
  /// An empty map: nothing is ever crossed.
  WallMap() = default;
  /// Over caller-owned arrays that build_wall_index() filled (or constant data it wrote).
  WallMap(Span<const WallSegment> walls, const WallGrid& grid, Span<const std::uint32_t> cell_first,
          Span<const std::uint32_t> cell_items);

  bool empty() const { return walls_.size() == 0; }
  std::size_t size() const { return walls_.size(); }
  Span<const WallSegment> walls() const { return walls_; }
  const WallGrid& grid() const { return grid_; }

  /// Fills `out` (wall_clearance_size bytes) with the clearance of this map's cells: each the
  /// distance from the cell's centre to the nearest wall less half the cell's diagonal, floored
  /// at 0 and saturated at 2.55 m. kCapacityExceeded for a wrong size. O(cells x walls near).
  [[nodiscard]] Status build_clearance(Span<std::uint8_t> out) const;
  /// Uses a clearance grid build_clearance() filled for this map (the bytes must outlive it).
  void set_clearance(const WallClearance& clearance) { clearance_ = clearance; }
  const WallClearance& clearance() const { return clearance_; }

  /// Does the straight move from p to q cross a wall?
  bool crosses(Vec2 p, Vec2 q) const { return !clear_of(p, q) && crosses_indexed(p, q); }
  /// The clearance shortcut alone: true when a disc about the move's midpoint, of the
  /// midpoint cell's clearance, covers the move (the clearance exceeds half the move's length):
  /// it crosses nothing. False says nothing. The particle filter's vector test (near_moves in
  /// particle_filter.cpp) is the same rule. Inline: one byte load per move.
  bool clear_of(Vec2 p, Vec2 q) const {
    if (clearance_.cols == 0) return false;
    const Real fx = ((p.x + q.x) * Real(0.5) - clearance_.origin_m.x) * (Real(1) / kClearanceCellM);
    const Real fy = ((p.y + q.y) * Real(0.5) - clearance_.origin_m.y) * (Real(1) / kClearanceCellM);
    if (!(fx >= 0 && fy >= 0 && fx < static_cast<Real>(clearance_.cols) && fy < static_cast<Real>(clearance_.rows))) {
      return false;
    }
    const std::size_t cell =
        static_cast<std::size_t>(static_cast<std::uint32_t>(fy)) * clearance_.cols + static_cast<std::uint32_t>(fx);
    const Real clear_m = static_cast<Real>(clearance_.clearance_cm[cell]) * Real(0.01);
    const Real dx = q.x - p.x, dy = q.y - p.y;
    return (dx * dx + dy * dy) * Real(0.25) < clear_m * clear_m;
  }
  /// The index's answer, without the clearance shortcut.
  bool crosses_indexed(Vec2 p, Vec2 q) const;
  /// The first wall the straight move p -> q crosses: where along it (0 < *fraction < 1) and
  /// the wall's unit direction. False when it crosses none.
  bool first_crossing(Vec2 p, Vec2 q, Real* fraction, Vec2* wall_direction) const;
  /// The move p -> q kept to p's side of the walls: up to the first wall it crosses (margin_m
  /// short of it, on p's side), then the rest of the move slid along that wall while the slide
  /// crosses nothing (a second wall stops it there). What a walker does whose heading says
  /// "through the wall": follow it. The estimate projection of a point estimate (the KF).
  /// `corners` (room for 2, optional) receives the points where the path turned, *n_corners
  /// how many: p, the corners and the result form a path that crosses no wall.
  Vec2 constrain(Vec2 p, Vec2 q, Real margin_m, Vec2* corners = nullptr, int* n_corners = nullptr) const;

 private:
  /// The cell column (or row) of coordinate v along an axis of `count` cells, clamped.
  std::uint32_t cell_of(Real v, Real origin, std::uint32_t count) const;
  /// Calls visit(wall) for each wall indexed in a cell the box of p-q touches (a wall in two
  /// such cells twice) until visit returns false; defined and used in wall_map.cpp.
  template <class Visit>
  void visit_near(Vec2 p, Vec2 q, Visit&& visit) const;

  Span<const WallSegment> walls_;
  WallGrid grid_;
  Span<const std::uint32_t> cell_first_;
  Span<const std::uint32_t> cell_items_;
  Real inv_cell_ = 0;
  WallClearance clearance_;
};

/// A site's walls on a device: fixed arrays for the segments, the index and the clearance, and
/// the map over them, built without heap (the receiver reads the walls from its site image into
/// `walls` and calls build). A site whose index does not fit is refused (kCapacityExceeded: run
/// without walls); one whose clearance does not fit runs without it (exact, only slower).
template <std::size_t Walls, std::size_t Cells, std::size_t Items, std::size_t ClearanceBytes>
struct WallStorage {
  static constexpr Real kCellM = Real(2);  ///< The index's cells, as on the host.
  WallSegment walls[Walls];
  std::uint32_t cell_first[Cells + 1];
  std::uint32_t cell_items[Items];
  std::uint8_t clearance[ClearanceBytes > 0 ? ClearanceBytes : 1];
  WallMap map;
  bool has_clearance = false;

  /// The map over walls[0, n).
  [[nodiscard]] Status build(std::size_t n) {
    map = WallMap();
    has_clearance = false;
    if (n > Walls) return Status::kCapacityExceeded;
    if (n == 0) return Status::kOk;
    const Span<const WallSegment> view(walls, n);
    WallGrid grid;
    std::size_t items = 0;
    const Status sized = wall_index_size(view, kCellM, Cells, &grid, &items);
    if (sized != Status::kOk) return sized;
    if (items > Items) return Status::kCapacityExceeded;
    const Status built = build_wall_index(view, grid, Span<std::uint32_t>(cell_first, grid.cells() + 1),
                                          Span<std::uint32_t>(cell_items, items));
    if (built != Status::kOk) return built;
    map = WallMap(view, grid, Span<const std::uint32_t>(cell_first, grid.cells() + 1),
                  Span<const std::uint32_t>(cell_items, items));
    WallClearance c;
    c.origin_m = grid.origin_m;
    wall_clearance_size(grid, &c.cols, &c.rows);
    const std::size_t bytes = static_cast<std::size_t>(c.cols) * c.rows;
    if (ClearanceBytes > 0 && bytes <= ClearanceBytes &&
        map.build_clearance(Span<std::uint8_t>(clearance, bytes)) == Status::kOk) {
      c.clearance_cm = Span<const std::uint8_t>(clearance, bytes);
      map.set_clearance(c);
      has_clearance = true;
    }
    return Status::kOk;
  }
};

}  // namespace indoorfuse::fusion
