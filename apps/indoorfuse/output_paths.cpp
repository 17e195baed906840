#include "output_paths.hpp"

#include <filesystem>
#include <stdexcept>

namespace indoorfuse::apps {
namespace {

namespace fs = std::filesystem;

bool same_file(const std::string& a, const std::string& b) {
  std::error_code ec;
  if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
  return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
}

}  // namespace

void refuse_overwrite(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (std::size_t o = 0; o < outputs.size(); ++o) {
    if (outputs[o].path.empty()) continue;
    for (const NamedPath& in : inputs) {
      if (!in.path.empty() && same_file(outputs[o].path, in.path)) {
        throw std::invalid_argument(outputs[o].flag + " " + outputs[o].path + " is the " + in.flag +
                                    " input: refused, it would be overwritten");
      }
    }
    for (std::size_t p = o + 1; p < outputs.size(); ++p) {
      if (!outputs[p].path.empty() && same_file(outputs[o].path, outputs[p].path)) {
        throw std::invalid_argument(outputs[o].flag + " and " + outputs[p].flag + " name the same file " +
                                    outputs[o].path + ": refused");
      }
    }
  }
}

}  // namespace indoorfuse::apps
