#include "indoorfuse/host/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {
namespace {

std::string_view trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}


bool skippable(const std::string& line) {
  const std::string_view t = trim(line);
  return t.empty() || t[0] == '#';
}

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

}  // namespace

namespace {

/// The one RFC 4180 splitter: calls emit(view) for each field in order. A bare field's view
/// points into `line`; a quoted field is unquoted into *scratch (which the caller reserved to
/// line.size(), enough for every unquoted field of the line, so earlier views stay valid).
template <typename Emit>
void split_each(std::string_view line, char sep, bool* unterminated, std::size_t max_fields,
                std::string* scratch, Emit&& emit) {
  if (unterminated) *unterminated = false;
  if (line.empty()) return;
  std::size_t i = 0;
  std::size_t count = 0;
  const std::size_t n = line.size();
  while (true) {
    if (count == max_fields) {  // one more field holds the rest: the caller refuses it
      emit(trim(line.substr(i)));
      return;
    }
    ++count;
    while (i < n && (line[i] == ' ' || line[i] == '\t')) ++i;
    if (i < n && line[i] == '"') {
      const std::size_t from = scratch->size();
      bool closed = false;
      for (++i; i < n; ++i) {
        if (line[i] != '"') {
          scratch->push_back(line[i]);
        } else if (i + 1 < n && line[i + 1] == '"') {
          scratch->push_back('"');
          ++i;
        } else {
          closed = true;
          ++i;
          break;
        }
      }
      if (!closed && unterminated) *unterminated = true;
      // Anything between the closing quote and the separator is kept, trimmed.
      const std::size_t end = line.find(sep, i);
      scratch->append(trim(line.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i)));
      emit(std::string_view(scratch->data() + from, scratch->size() - from));
      if (end == std::string_view::npos) return;
      i = end + 1;
    } else {
      // A bare field: a byte loop (fields are short; a library search per field costs more
      // than it finds), trimmed at the end as trim() does.
      std::size_t end = i;
      while (end < n && line[end] != sep) ++end;
      std::size_t first = i;
      std::size_t last = end;
      while (last > first && (line[last - 1] == ' ' || line[last - 1] == '\t' || line[last - 1] == '\r')) --last;
      while (first < last && (line[first] == ' ' || line[first] == '\t' || line[first] == '\r')) ++first;
      emit(line.substr(first, last - first));
      if (end == n) return;
      i = end + 1;
    }
  }
}

}  // namespace

std::vector<std::string> split_fields(std::string_view line, char sep, bool* unterminated,
                                      std::size_t max_fields) {
  std::vector<std::string> out;
  std::string scratch;
  scratch.reserve(line.size());
  split_each(line, sep, unterminated, max_fields, &scratch,
             [&out](std::string_view f) { out.emplace_back(f); });
  return out;
}

std::size_t split_fields_into(std::string_view line, std::string_view* out, std::size_t max_fields,
                              std::string* scratch, bool* unterminated, char sep) {
  scratch->clear();
  if (scratch->capacity() < line.size()) scratch->reserve(line.size());
  std::size_t count = 0;
  split_each(line, sep, unterminated, max_fields, scratch, [&](std::string_view f) { out[count++] = f; });
  return count;
}

std::vector<std::string> split_plain(std::string_view line, char sep, std::size_t max_fields) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    if (out.size() == max_fields) {
      out.emplace_back(line.substr(i));
      break;
    }
    const std::size_t end = line.find(sep, i);
    out.emplace_back(line.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i));
    if (end == std::string_view::npos) break;
    i = end + 1;
  }
  return out;
}

std::string quote_field(const std::string& field, char sep) {
  const bool needs = field.find(sep) != std::string::npos || field.find('"') != std::string::npos ||
                     (!field.empty() && (field.front() == ' ' || field.front() == '\t' ||
                                         field.back() == ' ' || field.back() == '\t' ||
                                         field.back() == '\r'));
  if (!needs) return field;
  std::string out = "\"";
  for (char c : field) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

CsvTable read_csv(const std::string& path, const std::vector<std::string>& required,
                  const std::vector<std::string>& optional) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");

  CsvTable table;
  table.path = path;
  std::string line;
  std::size_t line_no = 0;
  std::vector<std::string> header;
  while (std::getline(in, line)) {
    ++line_no;
    if (skippable(line)) continue;
    header = split_fields(line);
    break;
  }
  if (header.empty()) {
    throw InputError(path, line_no, "empty file: expected a header line '" + join(required) + "'");
  }
  std::vector<std::size_t> index;
  std::vector<std::string> wanted = required;
  wanted.insert(wanted.end(), optional.begin(), optional.end());
  for (std::size_t w = 0; w < wanted.size(); ++w) {
    const std::string& name = wanted[w];
    std::size_t found = header.size();
    for (std::size_t i = 0; i < header.size(); ++i) {
      if (header[i] != name) continue;
      if (found != header.size()) {
        throw InputError(path, line_no, "duplicate column '" + name + "'");
      }
      found = i;
    }
    if (found == header.size() && w < required.size()) {
      throw InputError(path, line_no,
                       "missing column '" + name + "' (expected header '" + join(required) + "')");
    }
    table.present.push_back(found != header.size());
    index.push_back(found);
  }
  while (std::getline(in, line)) {
    ++line_no;
    if (skippable(line)) continue;
    bool unterminated = false;
    const std::vector<std::string> fields = split_fields(line, ',', &unterminated, header.size());
    if (unterminated) throw InputError(path, line_no, "a quoted field has no closing '\"'");
    if (fields.size() != header.size()) {
      throw InputError(path, line_no,
                       "expected " + std::to_string(header.size()) + " fields, found " +
                           (fields.size() > header.size() ? "more" : std::to_string(fields.size())));
    }
    CsvRow row;
    row.line = line_no;
    for (std::size_t i : index) row.fields.push_back(i < fields.size() ? fields[i] : std::string());
    table.rows.push_back(std::move(row));
  }
  return table;
}

double parse_finite(std::string_view text, const std::string& path, std::size_t line,
                    const std::string& column) {
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (!text.empty() && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw InputError(path, line,
                     "column '" + column + "': expected a number, found '" + std::string(text) + "'");
  }
  if (!std::isfinite(value)) {
    throw InputError(path, line,
                     "column '" + column + "': expected a finite number, found '" + std::string(text) + "'");
  }
  return value;
}

std::vector<std::vector<double>> read_number_table(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, 0, "cannot open file");
  std::vector<std::vector<double>> rows;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::vector<double> row;
    std::string field;
    std::istringstream fields(line);
    while (std::getline(fields, field, ',')) {
      const auto a = field.find_first_not_of(" \t\r");
      const auto b = field.find_last_not_of(" \t\r");
      row.push_back(parse_finite(a == std::string::npos ? std::string() : field.substr(a, b - a + 1), path, n,
                                 "field " + std::to_string(row.size() + 1)));
    }
    if (!rows.empty() && row.size() != rows.front().size()) {
      throw InputError(path, n, "expected " + std::to_string(rows.front().size()) + " fields like the first line");
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace indoorfuse::host
