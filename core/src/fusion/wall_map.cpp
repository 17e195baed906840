#include "indoorfuse/fusion/wall_map.hpp"

#include <cmath>

namespace indoorfuse::fusion {
namespace {

Real cross(Vec2 o, Vec2 a, Vec2 b) { return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x); }

Real min2(Real a, Real b) { return a < b ? a : b; }
Real max2(Real a, Real b) { return a > b ? a : b; }

/// The cell range [c0, c1] x [r0, r1] a box covers, clamped to the grid.
struct CellRange {
  std::uint32_t c0, c1, r0, r1;
};

std::uint32_t clamp_cell(Real v, Real origin, Real inv_cell, std::uint32_t count) {
  const Real f = (v - origin) * inv_cell;
  if (!(f > 0)) return 0;  // also a NaN
  if (f >= static_cast<Real>(count)) return count - 1;
  return static_cast<std::uint32_t>(f);
}

CellRange range_of(Vec2 p, Vec2 q, const WallGrid& g, Real inv_cell) {
  return {clamp_cell(min2(p.x, q.x), g.origin_m.x, inv_cell, g.cols),
          clamp_cell(max2(p.x, q.x), g.origin_m.x, inv_cell, g.cols),
          clamp_cell(min2(p.y, q.y), g.origin_m.y, inv_cell, g.rows),
          clamp_cell(max2(p.y, q.y), g.origin_m.y, inv_cell, g.rows)};
}

}  // namespace

bool segments_cross(Vec2 p, Vec2 q, Vec2 a, Vec2 b) {
  // All four sides, then one decision: the operands are bools combined bitwise, so no branch
  // depends on the geometry (a particle filter asks this of thousands of moves per step).
  const Real d1 = cross(a, b, p);
  const Real d2 = cross(a, b, q);
  const Real d3 = cross(p, q, a);
  const Real d4 = cross(p, q, b);
  const bool pq_split = ((d1 > 0) & (d2 < 0)) | ((d1 < 0) & (d2 > 0));
  const bool ab_split = ((d3 > 0) & (d4 < 0)) | ((d3 < 0) & (d4 > 0));
  return pq_split & ab_split;
}

Status wall_index_size(Span<const WallSegment> walls, Real cell_m, std::size_t max_cells,
                       WallGrid* grid, std::size_t* items) {
  if (!(cell_m > 0) || !is_finite(cell_m)) return Status::kInvalidArgument;
  WallGrid g;
  g.cell_m = cell_m;
  *items = 0;
  if (walls.size() == 0) {
    *grid = g;
    return Status::kOk;
  }
  Vec2 lo = walls[0].a_m, hi = walls[0].a_m;
  for (const WallSegment& w : walls) {
    if (!is_finite(w.a_m.x) || !is_finite(w.a_m.y) || !is_finite(w.b_m.x) || !is_finite(w.b_m.y)) {
      return Status::kNonFiniteInput;
    }
    lo = {min2(lo.x, min2(w.a_m.x, w.b_m.x)), min2(lo.y, min2(w.a_m.y, w.b_m.y))};
    hi = {max2(hi.x, max2(w.a_m.x, w.b_m.x)), max2(hi.y, max2(w.a_m.y, w.b_m.y))};
  }
  const Real span_cols = (hi.x - lo.x) / cell_m + 1;
  const Real span_rows = (hi.y - lo.y) / cell_m + 1;
  if (!(span_cols * span_rows <= static_cast<Real>(max_cells))) return Status::kCapacityExceeded;
  g.origin_m = lo;
  g.cols = static_cast<std::uint32_t>(span_cols);
  g.rows = static_cast<std::uint32_t>(span_rows);
  if (g.cols == 0) g.cols = 1;
  if (g.rows == 0) g.rows = 1;
  const Real inv = Real(1) / cell_m;
  for (const WallSegment& w : walls) {
    const CellRange r = range_of(w.a_m, w.b_m, g, inv);
    *items += static_cast<std::size_t>(r.c1 - r.c0 + 1) * (r.r1 - r.r0 + 1);
  }
  *grid = g;
  return Status::kOk;
}

Status build_wall_index(Span<const WallSegment> walls, const WallGrid& grid,
                        Span<std::uint32_t> cell_first, Span<std::uint32_t> cell_items) {
  if (!(grid.cell_m > 0)) return Status::kInvalidArgument;
  const std::size_t cells = grid.cells();
  if (cell_first.size() != cells + 1) return Status::kCapacityExceeded;
  const Real inv = Real(1) / grid.cell_m;
  // Counting pass: cell_first[c + 1] holds cell c's count, then the prefix sum makes it the
  // end of cell c's run (and the start of c + 1's).
  for (std::size_t c = 0; c <= cells; ++c) cell_first[c] = 0;
  std::size_t total = 0;
  for (const WallSegment& w : walls) {
    const CellRange r = range_of(w.a_m, w.b_m, grid, inv);
    for (std::uint32_t row = r.r0; row <= r.r1; ++row) {
      for (std::uint32_t col = r.c0; col <= r.c1; ++col) {
        ++cell_first[static_cast<std::size_t>(row) * grid.cols + col + 1];
        ++total;
      }
    }
  }
  if (total != cell_items.size()) return Status::kCapacityExceeded;
  for (std::size_t c = 0; c < cells; ++c) cell_first[c + 1] += cell_first[c];
  // Filling pass: each cell's cursor starts at its run's start; afterwards cursor c is the
  // start of run c + 1, so shifting back restores the starts.
  for (std::uint32_t k = 0; k < walls.size(); ++k) {
    const CellRange r = range_of(walls[k].a_m, walls[k].b_m, grid, inv);
    for (std::uint32_t row = r.r0; row <= r.r1; ++row) {
      for (std::uint32_t col = r.c0; col <= r.c1; ++col) {
        cell_items[cell_first[static_cast<std::size_t>(row) * grid.cols + col]++] = k;
      }
    }
  }
  for (std::size_t c = cells; c > 0; --c) cell_first[c] = cell_first[c - 1];
  cell_first[0] = 0;
  return Status::kOk;
}

WallMap::WallMap(Span<const WallSegment> walls, const WallGrid& grid,
                 Span<const std::uint32_t> cell_first, Span<const std::uint32_t> cell_items)
    : walls_(walls), grid_(grid), cell_first_(cell_first), cell_items_(cell_items) {
  // An index that does not match its grid is no index: the map then holds nothing.
  if (!(grid.cell_m > 0) || cell_first.size() != grid.cells() + 1 || walls.size() == 0) {
    walls_ = {};
    return;
  }
  inv_cell_ = Real(1) / grid.cell_m;
}

std::uint32_t WallMap::cell_of(Real v, Real origin, std::uint32_t count) const {
  return clamp_cell(v, origin, inv_cell_, count);
}

void wall_clearance_size(const WallGrid& grid, std::uint32_t* cols, std::uint32_t* rows) {
  const Real per = grid.cell_m / kClearanceCellM;
  *cols = static_cast<std::uint32_t>(static_cast<Real>(grid.cols) * per + Real(0.5));
  *rows = static_cast<std::uint32_t>(static_cast<Real>(grid.rows) * per + Real(0.5));
}

namespace {

/// Distance from c to the segment a-b.
Real distance_to_segment(Vec2 c, Vec2 a, Vec2 b) {
  const Real ux = b.x - a.x, uy = b.y - a.y;
  const Real len2 = ux * ux + uy * uy;
  Real t = len2 > 0 ? ((c.x - a.x) * ux + (c.y - a.y) * uy) / len2 : Real(0);
  t = t < 0 ? Real(0) : (t > 1 ? Real(1) : t);
  const Real dx = a.x + t * ux - c.x, dy = a.y + t * uy - c.y;
  return std::sqrt(dx * dx + dy * dy);
}

}  // namespace

Status WallMap::build_clearance(Span<std::uint8_t> out) const {
  std::uint32_t cols = 0, rows = 0;
  wall_clearance_size(grid_, &cols, &rows);
  if (out.size() != static_cast<std::size_t>(cols) * rows) return Status::kCapacityExceeded;
  // The particle filter computes cell numbers in Real (exact below 2^24).
  if (static_cast<std::uint64_t>(cols) * rows >= (std::uint64_t{1} << 24))
    return Status::kCapacityExceeded;
  constexpr Real kSaturation = Real(2.55);
  const Real half_diagonal = kClearanceCellM * Real(0.70710678);
  const Real reach = kSaturation + half_diagonal;
  for (std::uint32_t r = 0; r < rows; ++r) {
    for (std::uint32_t c = 0; c < cols; ++c) {
      const Vec2 centre{grid_.origin_m.x + (static_cast<Real>(c) + Real(0.5)) * kClearanceCellM,
                        grid_.origin_m.y + (static_cast<Real>(r) + Real(0.5)) * kClearanceCellM};
      // The walls in the index cells within reach of the centre.
      const std::uint32_t c0 = cell_of(centre.x - reach, grid_.origin_m.x, grid_.cols);
      const std::uint32_t c1 = cell_of(centre.x + reach, grid_.origin_m.x, grid_.cols);
      const std::uint32_t r0 = cell_of(centre.y - reach, grid_.origin_m.y, grid_.rows);
      const std::uint32_t r1 = cell_of(centre.y + reach, grid_.origin_m.y, grid_.rows);
      Real nearest = reach;
      for (std::uint32_t gr = r0; gr <= r1; ++gr) {
        for (std::uint32_t gc = c0; gc <= c1; ++gc) {
          const std::size_t cell = static_cast<std::size_t>(gr) * grid_.cols + gc;
          for (std::uint32_t k = cell_first_[cell]; k < cell_first_[cell + 1]; ++k) {
            const WallSegment& w = walls_[cell_items_[k]];
            const Real d = distance_to_segment(centre, w.a_m, w.b_m);
            if (d < nearest) nearest = d;
          }
        }
      }
      Real clear_cm = (nearest - half_diagonal) * Real(100);
      clear_cm = clear_cm < 0 ? Real(0) : (clear_cm > Real(255) ? Real(255) : clear_cm);
      out[static_cast<std::size_t>(r) * cols + c] =
          static_cast<std::uint8_t>(clear_cm);  // floor: a safe side
    }
  }
  return Status::kOk;
}

template <class Visit>
void WallMap::visit_near(Vec2 p, Vec2 q, Visit&& visit) const {
  if (walls_.size() == 0) return;
  // A move whose box lies wholly beside the grid meets no wall.
  const Real x_hi = grid_.origin_m.x + static_cast<Real>(grid_.cols) * grid_.cell_m;
  const Real y_hi = grid_.origin_m.y + static_cast<Real>(grid_.rows) * grid_.cell_m;
  if (max2(p.x, q.x) < grid_.origin_m.x || min2(p.x, q.x) > x_hi ||
      max2(p.y, q.y) < grid_.origin_m.y || min2(p.y, q.y) > y_hi) {
    return;
  }
  const std::uint32_t c0 = cell_of(min2(p.x, q.x), grid_.origin_m.x, grid_.cols);
  const std::uint32_t c1 = cell_of(max2(p.x, q.x), grid_.origin_m.x, grid_.cols);
  const std::uint32_t r0 = cell_of(min2(p.y, q.y), grid_.origin_m.y, grid_.rows);
  const std::uint32_t r1 = cell_of(max2(p.y, q.y), grid_.origin_m.y, grid_.rows);
  for (std::uint32_t row = r0; row <= r1; ++row) {
    const std::size_t base = static_cast<std::size_t>(row) * grid_.cols;
    for (std::uint32_t col = c0; col <= c1; ++col) {
      const std::uint32_t end = cell_first_[base + col + 1];
      for (std::uint32_t k = cell_first_[base + col]; k < end; ++k) {
        if (!visit(walls_[cell_items_[k]])) return;
      }
    }
  }
}

bool WallMap::first_crossing(Vec2 p, Vec2 q, Real* fraction, Vec2* wall_direction) const {
  bool found = false;
  Real best = 2;
  visit_near(p, q, [&](const WallSegment& w) {
    if (!segments_cross(p, q, w.a_m, w.b_m)) return true;
    // Where along p -> q: the signed distances of p and q from the wall's line.
    const Real d1 = cross(w.a_m, w.b_m, p), d2 = cross(w.a_m, w.b_m, q);
    const Real f = d1 / (d1 - d2);
    if (f < best) {
      best = f;
      const Vec2 d = w.b_m - w.a_m;
      *wall_direction = d * (Real(1) / std::sqrt(d.x * d.x + d.y * d.y));
      found = true;
    }
    return true;
  });
  if (found) *fraction = best;
  return found;
}

Vec2 WallMap::constrain(Vec2 p, Vec2 q, Real margin_m, Vec2* corners, int* n_corners) const {
  Vec2 from = p, to = q;
  int turned = 0;
  Vec2 result = q;
  bool done = false;
  for (int wall = 0; wall < 2 && !done; ++wall) {
    Real f = 0;
    Vec2 along;
    if (!first_crossing(from, to, &f, &along)) {
      result = to;
      done = true;
      break;
    }
    const Vec2 move = to - from;
    const Vec2 hit = from + move * f;
    // Back to from's side of the wall by the margin (along the wall's normal), but not behind
    // where the move started.
    Vec2 normal{-along.y, along.x};
    const Vec2 back = from - hit;
    if (normal.x * back.x + normal.y * back.y < 0) normal = normal * Real(-1);
    const Real room = std::fabs(normal.x * back.x + normal.y * back.y);
    Vec2 stop = hit + normal * (margin_m < room ? margin_m : room);
    if (crosses(from, stop)) {
      // Another wall within the margin (a corner): back along the move instead, which is clear.
      const Real len = std::sqrt(move.x * move.x + move.y * move.y) * f;
      stop = len > margin_m ? hit - move * (margin_m / (len / f)) : from;
    }
    const Vec2 rest = to - hit;
    const Real slide = rest.x * along.x + rest.y * along.y;
    if (corners != nullptr) corners[turned] = stop;
    ++turned;
    from = stop;
    to = stop + along * slide;
  }
  if (!done) result = crosses(from, to) ? from : to;
  if (n_corners != nullptr) *n_corners = turned;
  return result;
}

bool WallMap::crosses_indexed(Vec2 p, Vec2 q) const {
  bool crossed = false;
  visit_near(p, q, [&](const WallSegment& w) {
    crossed = segments_cross(p, q, w.a_m, w.b_m);
    return !crossed;
  });
  return crossed;
}

}  // namespace indoorfuse::fusion
