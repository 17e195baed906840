// A radio map (fingerprint map): each mapped beacon's expected RSSI over the site, on a regular
// grid of nodes, read bilinearly between them.
//
// The particle filter's tight update asks, for every particle and heard beacon, what RSSI the
// beacon should give there. The path-loss model answers from the distance alone
// (ranging/path_loss.hpp); a radio map answers from a survey: where walls, shelves and bodies
// shadow a beacon the survey saw it, the model cannot. A reading whose field (update_rssi's
// beacon_fields) is one of the filter's map takes its expectation from the map (and its sigma
// from the reading: the map's residual spread, set by whoever built the map); every other
// reading keeps the model.
//
// The map is a view of the caller's array (constant data on a microcontroller, a vector built
// from training points on a host: host/eval/radio_map.hpp): fields x rows x cols values, field
// major, then row major. A lookup is a clamp, four loads and three multiply-adds; outside the
// grid the edge nodes' values hold (the map says nothing beyond its survey).
#pragma once

#include <cstddef>
#include <cstdint>

#include "indoorfuse/base/matrix.hpp"
#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/span.hpp"
#include "indoorfuse/base/status.hpp"

namespace indoorfuse::fusion {

struct RadioMap {
  Vec2 origin_m;           ///< The node (0, 0).
  Real cell_m = 0;         ///< Node spacing, both axes (> 0).
  std::uint32_t cols = 0;  ///< Nodes along x (>= 2).
  std::uint32_t rows = 0;  ///< Nodes along y (>= 2).
  std::size_t fields = 0;  ///< Beacons mapped (field f: mean_dbm[f * rows * cols ...]).
  Span<const Real> mean_dbm;

  bool empty() const { return fields == 0; }
  /// kInvalidArgument unless the grid is at least 2 x 2 nodes with a positive finite spacing and
  /// a finite origin, and mean_dbm holds exactly fields x rows x cols finite values.
  [[nodiscard]] Status validate() const;
  /// The expected RSSI of `field` at p [dBm] (field < fields; the caller checks).
  Real expected_dbm(std::size_t field, Vec2 p) const { return lookup(field, p, nullptr); }
  /// The same, and its gradient in p [dB/m] (zero across an axis where p is off the grid).
  Real expected_dbm(std::size_t field, Vec2 p, Vec2* gradient_db_per_m) const {
    return lookup(field, p, gradient_db_per_m);
  }

 private:
  Real lookup(std::size_t field, Vec2 p, Vec2* gradient) const;
};

/// Where a point falls among a map's nodes: the lower-left node's index and the fractions
/// towards the next node on each axis, clamped to the grid (shared by the lookup above and the
/// particle filter's per-particle loop, so the two agree to the bit).
struct RadioMapCell {
  std::uint32_t index = 0;  ///< row * cols + col of the lower-left node.
  Real tx = 0, ty = 0;      ///< In [0, 1].
  bool inside_x = false, inside_y = false;
};

inline RadioMapCell radio_map_cell(const RadioMap& map, Real inv_cell, Real x, Real y) {
  const Real max_x = static_cast<Real>(map.cols - 1), max_y = static_cast<Real>(map.rows - 1);
  Real fx = (x - map.origin_m.x) * inv_cell;
  Real fy = (y - map.origin_m.y) * inv_cell;
  RadioMapCell c;
  c.inside_x = fx > 0 && fx < max_x;
  c.inside_y = fy > 0 && fy < max_y;
  fx = fx > 0 ? (fx < max_x ? fx : max_x) : Real(0);  // NaN-safe: a NaN lands on 0
  fy = fy > 0 ? (fy < max_y ? fy : max_y) : Real(0);
  std::uint32_t ix = static_cast<std::uint32_t>(fx);
  std::uint32_t iy = static_cast<std::uint32_t>(fy);
  ix = ix < map.cols - 2 ? ix : map.cols - 2;
  iy = iy < map.rows - 2 ? iy : map.rows - 2;
  c.tx = fx - static_cast<Real>(ix);
  c.ty = fy - static_cast<Real>(iy);
  c.index = iy * map.cols + ix;
  return c;
}

/// Bilinear value among the four nodes from `f` (one field's nodes) at cell c.
inline Real radio_map_value(const Real* f, std::uint32_t cols, const RadioMapCell& c) {
  const Real a = f[c.index], b = f[c.index + 1];
  const Real d = f[c.index + cols], e = f[c.index + cols + 1];
  const Real lower = a + c.tx * (b - a);
  const Real upper = d + c.tx * (e - d);
  return lower + c.ty * (upper - lower);
}

}  // namespace indoorfuse::fusion
