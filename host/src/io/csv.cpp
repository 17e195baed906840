#include "indoorfuse/host/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "indoorfuse/host/io/input_error.hpp"

namespace indoorfuse::host {
namespace {

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::string_view trim(std::string_view s) {
  const auto begin = s.find_first_not_of(" \t\r");
  if (begin == std::string_view::npos) return {};
  const auto end = s.find_last_not_of(" \t\r");
  return s.substr(begin, end - begin + 1);
}

// Eight bytes at a time (the splitter's separator search and the number parser's digit runs):
// a word is read with memcpy, byte k of the word being the k-th character, which is how a
// little-endian machine loads it; elsewhere the byte loops below do the work alone.
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
constexpr bool kWordAtATime = true;
#else
constexpr bool kWordAtATime = false;
#endif
constexpr std::uint64_t kOnes = 0x0101010101010101ULL;
constexpr std::uint64_t kHighs = 0x8080808080808080ULL;

std::uint64_t load_word(const char* p) {
  std::uint64_t w;
  std::memcpy(&w, p, sizeof w);
  return w;
}

/// The index of the first `c` in s[from, n), n when there is none. (x - 1) & ~x has the high
/// bit of a byte set where the byte of x is 0, exactly at the lowest such byte (a borrow only
/// runs upwards from it), so the lowest flagged byte of w ^ cccccccc is the first match.
std::size_t find_byte(const char* s, std::size_t from, std::size_t n, char c) {
  std::size_t i = from;
  if (kWordAtATime) {
    const std::uint64_t pattern = kOnes * static_cast<unsigned char>(c);
    for (; i + 8 <= n; i += 8) {
      const std::uint64_t x = load_word(s + i) ^ pattern;
      const std::uint64_t hit = (x - kOnes) & ~x & kHighs;
      if (hit != 0) return i + static_cast<std::size_t>(__builtin_ctzll(hit)) / 8;
    }
  }
  for (; i < n; ++i) {
    if (s[i] == c) return i;
  }
  return n;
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
      scratch->append(
          trim(line.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i)));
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
      while (last > first &&
             (line[last - 1] == ' ' || line[last - 1] == '\t' || line[last - 1] == '\r'))
        --last;
      while (first < last && (line[first] == ' ' || line[first] == '\t' || line[first] == '\r'))
        ++first;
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
  if (sep != '"' && find_byte(line.data(), 0, line.size(), '"') == line.size()) {
    // No quote anywhere (a machine-written log's every line): every field is bare, so the
    // fields are the stretches between separators, found a word at a time, trimmed as
    // split_each trims them.
    if (unterminated) *unterminated = false;
    if (line.empty()) return 0;
    std::size_t count = 0;
    std::size_t i = 0;
    const std::size_t n = line.size();
    while (true) {
      if (count == max_fields) {
        out[count++] = trim(line.substr(i));
        return count;
      }
      const std::size_t end = find_byte(line.data(), i, n, sep);
      std::string_view field = line.substr(i, end - i);
      if (!field.empty() && (is_blank(field.front()) || is_blank(field.back())))
        field = trim(field);
      out[count++] = field;
      if (end == n) return count;
      i = end + 1;
    }
  }
  scratch->clear();
  if (scratch->capacity() < line.size()) scratch->reserve(line.size());
  std::size_t count = 0;
  split_each(line, sep, unterminated, max_fields, scratch,
             [&](std::string_view f) { out[count++] = f; });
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
    out.emplace_back(
        line.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i));
    if (end == std::string_view::npos) break;
    i = end + 1;
  }
  return out;
}

std::string quote_field(const std::string& field, char sep) {
  const bool needs =
      field.find(sep) != std::string::npos || field.find('"') != std::string::npos ||
      (!field.empty() && (field.front() == ' ' || field.front() == '\t' || field.back() == ' ' ||
                          field.back() == '\t' || field.back() == '\r'));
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
      throw InputError(
          path, line_no,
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

namespace {

/// Exact powers of ten as doubles (10^22 is the largest that is exact).
constexpr double kPow10[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
                             1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

/// The digits at p (at most up to end) appended to *m: eight at a time while eight bytes are
/// all digits, then one at a time. Returns the end of the run; *count grows by its length.
/// Eight digits d0..d7 (d0 first, so the word's lowest byte) fold pairwise: 10 d0 + d1 in each
/// 16-bit lane, then 100 p0 + p1 in each 32-bit lane, then 10^4 q0 + q1, no lane overflowing.
inline const char* append_digits(const char* p, const char* end, std::uint64_t* m_io,
                                 int* count_io) {
  std::uint64_t m = *m_io;  // locals: stores through the pointers could alias the characters
  int count = *count_io;
  if (kWordAtATime) {
    while (end - p >= 8 && count <= 11) {  // 19 digits fit in 64 bits
      const std::uint64_t w = load_word(p);
      // Every byte a digit: its high nibble 3 and, with 6 added, still 3 (0x30-0x39 only).
      if (((w & (kOnes * 0xF0)) | (((w + kOnes * 0x06) & (kOnes * 0xF0)) >> 4)) != kOnes * 0x33)
        break;
      const std::uint64_t d = w - kOnes * '0';
      std::uint64_t v = (d * 10 + (d >> 8)) & 0x00FF00FF00FF00FFULL;
      v = (v * 100 + (v >> 16)) & 0x0000FFFF0000FFFFULL;
      v = (v * 10000 + (v >> 32)) & 0xFFFFFFFFULL;
      m = m * 100000000ULL + v;
      count += 8;
      p += 8;
    }
  }
  for (; p < end && count < 19; ++p, ++count) {
    const unsigned digit = static_cast<unsigned>(*p - '0');
    if (digit >= 10u) break;
    m = m * 10 + digit;
  }
  *m_io = m;
  *count_io = count;
  return p;
}

/// The common case of a log's numbers, "-12.345678" (no exponent, the digits as an integer
/// m <= 2^53), without the general parser: m and k decimals give m / 10^k with both operands
/// exact, so the one division rounds correctly and the result is the double std::from_chars
/// gives (Clinger's fast path). Anything else returns false and takes the general parser.
bool parse_plain_decimal(const char* p, const char* end, double* out) {
  bool negative = false;
  if (p < end && (*p == '-' || *p == '+')) negative = *p++ == '-';
  std::uint64_t m = 0;
  int digits = 0;
  const char* q = append_digits(p, end, &m, &digits);
  const int int_digits = digits;
  int decimals = 0;
  if (q < end && *q == '.') {
    q = append_digits(q + 1, end, &m, &digits);
    decimals = digits - int_digits;
  }
  if (q != end || digits == 0 || digits >= 19 || decimals > 22 || m > (1ULL << 53)) return false;
  const double v = static_cast<double>(m) / kPow10[decimals];
  *out = negative ? -v : v;
  return true;
}

}  // namespace

double parse_finite(std::string_view text, const std::string& path, std::size_t line,
                    const std::string& column) {
  double value = 0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (parse_plain_decimal(begin, end, &value)) return value;
  if (!text.empty() && *begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (text.empty() || ec != std::errc() || ptr != end) {
    throw InputError(
        path, line,
        "column '" + column + "': expected a number, found '" + std::string(text) + "'");
  }
  if (!std::isfinite(value)) {
    throw InputError(
        path, line,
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
      row.push_back(
          parse_finite(a == std::string::npos ? std::string() : field.substr(a, b - a + 1), path, n,
                       "field " + std::to_string(row.size() + 1)));
    }
    if (!rows.empty() && row.size() != rows.front().size()) {
      throw InputError(
          path, n,
          "expected " + std::to_string(rows.front().size()) + " fields like the first line");
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace indoorfuse::host
