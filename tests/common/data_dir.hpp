#pragma once
/// \file
/// Real recorded data is found through EAROL_DATA_DIR. Tests that need it
/// call EAROL_REQUIRE_DATA("euroc_mh01") and are skipped, visibly, when it is absent.

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <string>

namespace earol::testing {

/// The data folder, or "" when EAROL_DATA_DIR is unset or the sub-folder is missing.
inline std::string data_dir(const std::string& sub) {
  const char* root = std::getenv("EAROL_DATA_DIR");
  if (!root || !*root) return "";
  const std::filesystem::path p = std::filesystem::path(root) / sub;
  return std::filesystem::exists(p) ? p.string() : "";
}

/// The source tree (set by ctest), for config files and fixtures.
inline std::string source_dir() {
  const char* root = std::getenv("EAROL_SOURCE_DIR");
  return root ? root : EAROL_DEFAULT_SOURCE_DIR;
}

}  // namespace earol::testing

#define EAROL_REQUIRE_DATA(sub, var)                                                      \
  const std::string var = ::earol::testing::data_dir(sub);                                \
  if (var.empty()) {                                                                      \
    GTEST_SKIP() << "real data '" << sub << "' not found: set EAROL_DATA_DIR to shared/data"; \
  }
