// The tests' files: where they find theirs (the folders ctest names in OMNI_SOURCE_DIR and
// OMNI_SHARE_DIR, omni_add_test; a test run without them fails, REQUIRE, instead of looking
// elsewhere) and where they write theirs.
#pragma once

#include <unistd.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <string>

namespace omni::test {

/// The folder the environment variable `variable` names (REQUIRE: it is set).
inline std::string env_dir(const char* variable) {
  const char* dir = std::getenv(variable);
  REQUIRE(dir != nullptr);
  return dir;
}

/// The source tree and its share/ folder.
inline std::string source_dir() { return env_dir("OMNI_SOURCE_DIR"); }
inline std::string share_dir() { return env_dir("OMNI_SHARE_DIR"); }

/// `rel` below the source tree / below share/.
inline std::string source_path(const std::string& rel) { return source_dir() + "/" + rel; }
inline std::string share_path(const std::string& rel) { return share_dir() + "/" + rel; }

/// An empty folder `prefix` + `name` + "_" + this process's id in the temporary folder (emptied if
/// it was there).
inline std::filesystem::path fresh_dir(const std::string& prefix, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path d = fs::temp_directory_path() / (prefix + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace omni::test
