#pragma once
// Helpers the console's widget tests share: the shipped configuration files, a file's text,
// and a temporary directory that removes itself.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <unistd.h>

namespace cathnav::ui::testing {

/// A file of the source tree's config/ directory.
inline std::string sourceConfig(const std::string& rel) {
  return (std::filesystem::path(CATHNAV_SOURCE_DIR) / "config" / rel).string();
}

/// A file's whole text (empty when it cannot be read).
inline std::string fileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A fresh directory under /tmp, removed with everything in it when the object goes.
struct TempDir {
  TempDir() {
    char name[] = "/tmp/cathnav-ui-XXXXXX";
    if (::mkdtemp(name) == nullptr) std::abort();
    path = name;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::filesystem::path path;
};

}  // namespace cathnav::ui::testing
