// Shared by the libFuzzer harnesses: the input as a file (the readers take paths), and what
// counts as a clear refusal. Anything else that escapes (another exception, a sanitizer report,
// a crash, a timeout, an allocation beyond -rss_limit_mb) is a finding.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace indoorfuse::fuzz {

/// A per-process scratch file holding the input.
inline std::string as_file(const std::uint8_t* data, std::size_t size, const char* suffix) {
  static const std::string dir = [] {
    const char* t = std::getenv("TMPDIR");
    return std::string(t ? t : "/tmp");
  }();
  const std::string path = dir + "/indoorfuse-fuzz-" + std::to_string(getpid()) + suffix;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f) __builtin_trap();
  if (size > 0 && std::fwrite(data, 1, size, f) != size) __builtin_trap();
  std::fclose(f);
  return path;
}

}  // namespace indoorfuse::fuzz
