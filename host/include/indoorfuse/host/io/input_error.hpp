// Host-side error for bad input files: always names the file, the line (when there is one) and
// what was expected. Tools print what() and exit with status 2.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace indoorfuse::host {

class InputError : public std::runtime_error {
 public:
  /// The reason often quotes the offending text: its control characters are shown as \xNN,
  /// so that a line of binary garbage gives one readable line on the terminal.
  InputError(const std::string& file, std::size_t line, const std::string& reason)
      : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           printable(reason)) {}

 private:
  static std::string printable(const std::string& text) {
    static const char kHex[] = "0123456789abcdef";
    std::string out;
    out.reserve(text.size());
    for (const char c : text) {
      const auto u = static_cast<unsigned char>(c);
      if (u < 0x20 || u == 0x7f) {
        out += "\\x";
        out += kHex[u >> 4];
        out += kHex[u & 15];
      } else {
        out += c;
      }
    }
    return out;
  }
};

}  // namespace indoorfuse::host
