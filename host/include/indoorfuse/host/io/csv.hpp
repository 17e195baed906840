// Strict CSV reading for the tools' input files.
//
// A file has a header line naming its columns, then one record per line. Blank lines and lines
// starting with '#' are skipped. Fields are separated by commas with optional surrounding
// spaces; quoting is not supported (no indoorfuse format needs it). Every problem is reported
// as an InputError with file:line and what was expected.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace indoorfuse::host {

struct CsvRow {
  std::size_t line = 0;             ///< 1-based line number in the file.
  std::vector<std::string> fields;  ///< Trimmed fields, in the order of the required columns.
};

struct CsvTable {
  std::string path;
  std::vector<CsvRow> rows;
  std::vector<bool> present;  ///< Per requested column (required, then optional): in the header?
};

/// Reads `path`, whose header must contain every column in `required` (in any order; extra
/// columns are ignored). Each row's fields are returned in the order of `required`.
/// Throws InputError on a missing file, an empty file, a missing column, a duplicate column or
/// a row with the wrong number of fields.
/// Optional columns follow the required ones in each row; a missing optional column gives
/// empty fields and present[i] == false.
CsvTable read_csv(const std::string& path, const std::vector<std::string>& required,
                  const std::vector<std::string>& optional = {});

/// More fields than any indoorfuse input has in one line (a wide RSSI table has a few hundred).
inline constexpr std::size_t kMaxFieldsPerLine = 65536;

/// The fields of one line split at `sep`, each trimmed of spaces, tabs and '\r'; a trailing
/// separator gives a trailing empty field. A field that starts with '"' is quoted as RFC 4180
/// says: separators inside it are text and '""' is one quote; the quotes are removed. A quoted
/// field left open sets *unterminated (when given) and runs to the end of the line.
/// Splitting stops after `max_fields` fields: a line with more gives max_fields + 1, the last
/// one the rest of the line unsplit, so a hostile line costs its length, not a string per
/// separator (callers that expect N fields pass N and refuse a longer result).
std::vector<std::string> split_fields(std::string_view line, char sep = ',', bool* unterminated = nullptr,
                                      std::size_t max_fields = kMaxFieldsPerLine);

/// split_fields without allocating per field: the fields as views, written to out[0..k) (room
/// for max_fields + 1), k returned. A bare field views `line`; a quoted one views *scratch
/// (cleared and reused: the views live until the next call with the same scratch). For readers
/// of long logs, where a string per field was most of the reading time.
std::size_t split_fields_into(std::string_view line, std::string_view* out, std::size_t max_fields,
                              std::string* scratch, bool* unterminated = nullptr, char sep = ',');

/// `line` split at every `sep` with no trimming and no quoting (the layout of the datasets
/// whose fields are bare: tab- or semicolon-separated sensor lines); a trailing separator
/// gives no trailing empty field. At most `max_fields` + 1 fields, as split_fields.
std::vector<std::string> split_plain(std::string_view line, char sep, std::size_t max_fields);

/// `field` as one CSV field: unchanged when it needs no quoting, else in double quotes with
/// each '"' doubled (it holds the separator, a quote, or leading/trailing blanks).
std::string quote_field(const std::string& field, char sep = ',');

/// A headerless table of numbers (comma separated, blank lines skipped): one vector per line,
/// every line as long as the first. Throws InputError with file:line otherwise.
std::vector<std::vector<double>> read_number_table(const std::string& path);

/// Parses a finite decimal number; throws InputError naming `column` otherwise.
double parse_finite(std::string_view text, const std::string& path, std::size_t line,
                    const std::string& column);

}  // namespace indoorfuse::host
