#include "indoorfuse/host/io/json_reader.hpp"

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {

namespace {

std::size_t line_at(const std::string& text, std::size_t offset) {
  std::size_t line = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) line += text[i] == '\n';
  return line;
}

/// Thrown from the parser's callback at a repeated key.
struct DuplicateKey {
  std::string key;
};

}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  using json = nlohmann::json;
  std::vector<std::set<std::string>> keys;  // one set per open object
  const json::parser_callback_t check = [&keys](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == json::parse_event_t::key && !keys.empty()) {
      const std::string key = parsed.get<std::string>();
      if (!keys.back().insert(key).second) throw DuplicateKey{key};
    }
    return true;
  };
  try {
    return json::parse(text, check);
  } catch (const json::parse_error& e) {
    throw InputError(source, line_at(text, e.byte > 0 ? e.byte - 1 : 0), std::string("malformed JSON: ") + e.what());
  } catch (const json::out_of_range& e) {
    // A number the parser cannot hold ("1e99999"): named with the line of the token it quotes.
    const std::string what = e.what();
    const std::size_t q1 = what.find('\''), q2 = q1 == std::string::npos ? q1 : what.find('\'', q1 + 1);
    const std::size_t at = q2 == std::string::npos ? q2 : text.find(what.substr(q1 + 1, q2 - q1 - 1));
    throw InputError(source, at == std::string::npos ? 0 : line_at(text, at), std::string("malformed JSON: ") + e.what());
  } catch (const DuplicateKey& d) {
    const std::size_t at = text.find("\"" + d.key + "\"");
    const std::size_t again = at == std::string::npos ? at : text.find("\"" + d.key + "\"", at + 1);
    throw InputError(source, again == std::string::npos ? 0 : line_at(text, again),
                     "key \"" + d.key + "\" given twice in one object");
  }
}

nlohmann::json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return parse_json_text(text, path);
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
