#include "indoorfuse/host/io/finite_output.hpp"

#include <cmath>

namespace indoorfuse::host {
namespace {

void walk(const nlohmann::json& j, const std::string& at) {
  if (j.is_number_float()) {
    require_finite(j.get<double>(), at.empty() ? "the value" : at);
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it) walk(it.value(), at + "/" + it.key());
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i) walk(j[i], at + "/" + std::to_string(i));
  }
}

}  // namespace

void require_finite(double v, const std::string& what, std::size_t line) {
  if (!std::isfinite(v)) {
    throw NonFiniteOutput(line, what + " would be written as " + (std::isnan(v) ? "nan" : "inf") +
                                    " (a value out of range for its output)");
  }
}

void require_finite_json(const nlohmann::json& j) { walk(j, ""); }

std::string json_text(const nlohmann::json& j, int indent) {
  require_finite_json(j);
  return j.dump(indent);
}

}  // namespace indoorfuse::host
