// Host-side error for bad input files: always names the file, the line (when there is one) and
// what was expected. Tools print what() and exit with status 2.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace indoorfuse::host {

class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, std::size_t line, const std::string& reason)
      : std::runtime_error(file + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " +
                           reason) {}
};

}  // namespace indoorfuse::host
