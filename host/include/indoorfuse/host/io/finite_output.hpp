// The last check before anything is written: no output of indoorfuse holds NaN or infinity.
//
// A value can be finite in its input and not in its output: a reading of 1e308 g becomes
// infinity in m/s^2; extreme but finite scenario values drive a simulation to overflow. The
// writers refuse such a value instead of printing "inf" or "nan" (or, in JSON, a silent null)
// and exiting 0; the refusal says where the value came from.
#pragma once

#include <cstddef>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

namespace indoorfuse::host {

/// A value that was about to be written is not finite. `line` is the input line it came
/// from, 0 when unknown; `what()` names the field.
class NonFiniteOutput : public std::runtime_error {
 public:
  NonFiniteOutput(std::size_t line, const std::string& what) : std::runtime_error(what), line_(line) {}
  std::size_t line() const { return line_; }

 private:
  std::size_t line_;
};

/// Throws NonFiniteOutput naming `what` when `v` is NaN or infinite.
void require_finite(double v, const std::string& what, std::size_t line = 0);

/// Throws NonFiniteOutput naming the JSON path of the first non-finite number in `j`
/// (nlohmann would write it as null).
void require_finite_json(const nlohmann::json& j);

/// `j` as text (`indent` as nlohmann's dump), after require_finite_json.
std::string json_text(const nlohmann::json& j, int indent = 2);

}  // namespace indoorfuse::host
