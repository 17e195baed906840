// Helpers shared by the tests: precision-aware tolerances and the shared data folder.
#pragma once

#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "indoorfuse/base/real.hpp"

namespace indoorfuse::test {

/// Relative tolerance that scales with the build's precision: about 1e-4 in float, 1e-10 in
/// double.
inline double tol(double float_tol, double double_tol) {
  return sizeof(Real) == sizeof(float) ? float_tol : double_tol;
}

/// The public datasets: $INDOORFUSE_DATA_DIR, else ../shared/data beside the checkout.
inline std::string data_dir() {
  if (const char* env = std::getenv("INDOORFUSE_DATA_DIR")) return env;
  return INDOORFUSE_DEFAULT_DATA_DIR;
}

inline bool path_exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

/// A scratch folder of this test process's own, removed when the process exits. ctest runs
/// the tests in parallel, one process per test: files under a shared name (TempDir() plus a
/// fixed name) were written by one test while another read them.
inline std::string temp_dir() {
  struct Scratch {
    std::string path;
    Scratch() : path(std::filesystem::temp_directory_path().string() + "/indoorfuse_test_" + std::to_string(::getpid()) + "/") {
      std::filesystem::create_directories(path);
    }
    ~Scratch() {
      std::error_code ignored;
      std::filesystem::remove_all(path, ignored);
    }
  };
  static const Scratch scratch;
  return scratch.path;
}

/// CI=true in the environment.
inline bool on_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

}  // namespace indoorfuse::test

/// Skips loudly when the shared data is missing; under CI=true (a CI machine, which has the
/// data beside the clone) a missing dataset fails instead, so a CI run never passes on skips.
#define INDOORFUSE_REQUIRE_DATA(path)                                                              \
  do {                                                                                             \
    if (!::indoorfuse::test::path_exists(path)) {                                                  \
      if (::indoorfuse::test::on_ci()) {                                                           \
        FAIL() << "DATA MISSING under CI=true: " << (path);                                        \
      }                                                                                            \
      GTEST_SKIP() << "DATA MISSING: " << (path)                                                   \
                   << " not found; set INDOORFUSE_DATA_DIR to the shared data folder";             \
    }                                                                                              \
  } while (0)
