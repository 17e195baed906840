#include "indoorfuse/host/eval/crlb.hpp"

#include <algorithm>
#include <cmath>

namespace indoorfuse::host {

double rssi_position_crlb_m(const std::vector<CrlbAnchorTerm>& terms) {
  double jxx = 0, jxy = 0, jyy = 0;
  for (const CrlbAnchorTerm& t : terms) {
    const double d = std::max(0.1, t.slant_m);
    const double b = 10.0 * t.exponent / std::log(10.0) / t.sigma_db;
    const double gx = t.dx_m / (d * d), gy = t.dy_m / (d * d);
    jxx += t.readings * b * b * gx * gx;
    jxy += t.readings * b * b * gx * gy;
    jyy += t.readings * b * b * gy * gy;
  }
  const double det = jxx * jyy - jxy * jxy;
  if (!(det > 1e-12 * (jxx + jyy) * (jxx + jyy))) return -1;
  return std::sqrt((jxx + jyy) / det);
}

}  // namespace indoorfuse::host
