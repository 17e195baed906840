#include "indoorfuse/fusion/radio_map.hpp"

namespace indoorfuse::fusion {

Status RadioMap::validate() const {
  if (!is_finite(origin_m.x) || !is_finite(origin_m.y) || !is_finite(cell_m) || !(cell_m > 0)) {
    return Status::kInvalidArgument;
  }
  if (cols < 2 || rows < 2 || fields == 0) return Status::kInvalidArgument;
  const std::size_t nodes = static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
  if (nodes / static_cast<std::size_t>(rows) != static_cast<std::size_t>(cols) ||
      mean_dbm.size() / nodes != fields || mean_dbm.size() % nodes != 0 ||
      mean_dbm.size() != fields * nodes) {
    return Status::kInvalidArgument;
  }
  for (Real v : mean_dbm) {
    if (!is_finite(v)) return Status::kNonFiniteInput;
  }
  return Status::kOk;
}

Real RadioMap::lookup(std::size_t field, Vec2 p, Vec2* gradient) const {
  const Real inv_cell = Real(1) / cell_m;
  const RadioMapCell c = radio_map_cell(*this, inv_cell, p.x, p.y);
  const Real* const f =
      mean_dbm.data() + field * static_cast<std::size_t>(cols) * static_cast<std::size_t>(rows);
  if (gradient != nullptr) {
    const Real a = f[c.index], b = f[c.index + 1];
    const Real d = f[c.index + cols], e = f[c.index + cols + 1];
    const Real dfdx = (b - a) + c.ty * ((e - d) - (b - a));
    const Real dfdy = (d - a) + c.tx * ((e - d) - (b - a));
    gradient->x = c.inside_x ? dfdx * inv_cell : Real(0);
    gradient->y = c.inside_y ? dfdy * inv_cell : Real(0);
  }
  return radio_map_value(f, cols, c);
}

}  // namespace indoorfuse::fusion
