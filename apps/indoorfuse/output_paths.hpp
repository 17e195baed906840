// Output paths that would destroy an input, refused before anything is read or written.
#pragma once

#include <string>
#include <vector>

namespace indoorfuse::apps {

struct NamedPath {
  std::string flag;  ///< As the user typed it: "--out", "--log", ...
  std::string path;  ///< Empty: not given, not checked.
};

/// Throws std::invalid_argument when an output names the same file as an input (an existing
/// file compared by identity, so links and ./ spellings count) or two outputs name one file.
void refuse_overwrite(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

}  // namespace indoorfuse::apps
