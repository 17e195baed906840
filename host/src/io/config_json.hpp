// JSON helpers of the config reader and its field table (private to host/src/io/).
#pragma once

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <nlohmann/json.hpp>
#include <string>

#include "indoorfuse/base/real.hpp"
#include "indoorfuse/base/vec3.hpp"
#include "indoorfuse/host/io/input_error.hpp"
#include "indoorfuse/host/io/json_reader.hpp"

namespace indoorfuse::host::config_json {

using nlohmann::json;

/// The shortest decimal that reads back as the same Real: a float 1.2 is written 1.2, not
/// 1.2000000476837158.
inline json real_json(Real v) {
  if (!std::isfinite(static_cast<double>(v))) return json(nullptr);
  char buf[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, static_cast<double>(v));
    if (static_cast<Real>(std::strtod(buf, nullptr)) == v) break;
  }
  return json(std::strtod(buf, nullptr));
}

/// Throws the InputError that names `where` (section.key).
[[noreturn]] inline void fail(const std::string& source, const std::string& where, const std::string& why) {
  throw InputError(source, 0, "config " + (where.empty() ? std::string("root") : where) + ": " + why);
}

inline double number(const json& v, const std::string& source, const std::string& where) {
  double x = 0;
  if (!finite_number(v, &x)) fail(source, where, "must be a finite number");
  return x;
}

inline Vec3 vec3_of(const json& v, const std::string& source, const std::string& where) {
  if (!v.is_array() || v.size() != 3) fail(source, where, "must be an array of three numbers");
  return {static_cast<Real>(number(v[0], source, where)), static_cast<Real>(number(v[1], source, where)),
          static_cast<Real>(number(v[2], source, where))};
}

inline json vec3_json(const Vec3& v) { return {real_json(v.x), real_json(v.y), real_json(v.z)}; }

inline void matrix3_of(const json& m, const std::string& source, const std::string& where, Real (*out)[3]) {
  if (!m.is_array() || m.size() != 3) fail(source, where, "must be three rows of three numbers");
  for (std::size_t i = 0; i < 3; ++i) {
    if (!m[i].is_array() || m[i].size() != 3) fail(source, where, "must be three rows of three numbers");
    for (std::size_t k = 0; k < 3; ++k) out[i][k] = static_cast<Real>(number(m[i][k], source, where));
  }
}

inline json matrix3_json(const Real (*m)[3]) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({real_json(m[i][0]), real_json(m[i][1]), real_json(m[i][2])});
  return rows;
}

}  // namespace indoorfuse::host::config_json
