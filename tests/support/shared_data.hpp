// Where the shared data sets live (../shared beside the clone) and what to do when they are absent:
// a user's clone skips the tests that need them (exit code 77, reported as skipped by ctest); under
// CI=true their absence fails the run.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#ifndef DYNROUTE_SHARED_DIR
#error "DYNROUTE_SHARED_DIR must be defined by the build (tests/CMakeLists.txt)"
#endif

namespace dynroute::testing {

inline std::filesystem::path shared_dir() {
  if (const char* env = std::getenv("DYNROUTE_SHARED_DIR"); env != nullptr && *env != '\0')
    return env;
  return DYNROUTE_SHARED_DIR;
}

inline std::filesystem::path shared_path(const std::string& relative) {
  return shared_dir() / relative;
}

inline bool running_in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string(ci) == "true";
}

// 0: data present, run the tests; 77: skip; 1: fail (CI without data).
inline int shared_data_status(const std::string& probe) {
  const auto path = shared_path(probe);
  if (std::filesystem::exists(path)) return 0;
  if (running_in_ci()) {
    std::cerr << "FAILED: CI=true but the shared data is missing: " << path << "\n";
    return 1;
  }
  std::cerr << "SKIPPED: these tests need the shared data sets (" << path
            << " not found); set DYNROUTE_SHARED_DIR to run them\n";
  return 77;
}

}  // namespace dynroute::testing
