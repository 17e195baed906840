#include "indoorfuse/host/io/json_reader.hpp"

#include <cmath>
#include <cstring>
#include <fstream>

#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw InputError(path, 0, std::string("malformed JSON: ") + e.what());
  }
}

std::string first_unknown_key(const nlohmann::json& object, std::initializer_list<const char*> known) {
  if (!object.is_object()) return "";
  for (auto it = object.begin(); it != object.end(); ++it) {
    bool found = false;
    for (const char* k : known) found = found || it.key() == k;
    if (!found) return it.key();
  }
  return "";
}

bool finite_number(const nlohmann::json& v, double* out) {
  if (!v.is_number()) return false;
  const double x = v.get<double>();
  if (!std::isfinite(x)) return false;
  *out = x;
  return true;
}

}  // namespace indoorfuse::host
