// What every strict JSON reader of the host shares (the site file, scenarios, the engine
// config): reading a file with its parse error as InputError, finite numbers, and refusing keys
// the reader does not know (a typo would otherwise keep a default without a word).
#pragma once

#include <initializer_list>
#include <nlohmann/json.hpp>
#include <string>

namespace indoorfuse::host {

/// A JSON file; InputError when it cannot be opened or parsed (with the line), or when an object
/// repeats a key (nlohmann would keep the last one without a word).
nlohmann::json read_json_file(const std::string& path);

/// The same for JSON text from `source` (for messages).
nlohmann::json parse_json_text(const std::string& text, const std::string& source);

/// The first key of `object` that is not in `known`, or "" when every key is known.
std::string first_unknown_key(const nlohmann::json& object, std::initializer_list<const char*> known);

/// v as a finite double; false for anything else (a string, null, NaN from an extension).
bool finite_number(const nlohmann::json& v, double* out);

}  // namespace indoorfuse::host
