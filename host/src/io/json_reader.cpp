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

/// A SAX pass that only watches keys: it refuses the first key repeated within one object.
/// (nlohmann's parser callback could do the same while building the document, but it scans the
/// enclosing array at every object's end, which makes an array of n objects cost O(n^2): a site
/// of 160,000 beacons took 10 s. Two linear passes cost less.)
class DuplicateKeyCheck : public nlohmann::json_sax<nlohmann::json> {
 public:
  bool null() override { return true; }
  bool boolean(bool) override { return true; }
  bool number_integer(number_integer_t) override { return true; }
  bool number_unsigned(number_unsigned_t) override { return true; }
  bool number_float(number_float_t, const string_t&) override { return true; }
  bool string(string_t&) override { return true; }
  bool binary(binary_t&) override { return true; }
  bool start_object(std::size_t) override {
    keys_.emplace_back();
    return true;
  }
  bool key(string_t& k) override {
    if (!keys_.empty() && !keys_.back().insert(k).second) throw DuplicateKey{k};
    return true;
  }
  bool end_object() override {
    if (!keys_.empty()) keys_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override { return true; }
  bool end_array() override { return true; }
  // A syntax error stops this pass; the document pass below reports it with its position.
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception&) override { return false; }

 private:
  std::vector<std::set<std::string>> keys_;  // one set per open object
};

}  // namespace

nlohmann::json parse_json_text(const std::string& text, const std::string& source) {
  using json = nlohmann::json;
  try {
    DuplicateKeyCheck check;
    json::sax_parse(text, &check);
    return json::parse(text);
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
