#pragma once
// The config tests' shared helpers: the shipped config/cathnav.toml as text, and loading an
// edited copy of it from memory.
#include <fstream>
#include <sstream>
#include <string>

#include "cathnav/config/app_config.hpp"

namespace cathnav::config::test_support {

/// config/cathnav.toml of the source tree, as text.
inline std::string shippedText() {
  std::ifstream in(std::string(CATHNAV_SOURCE_DIR) + "/config/cathnav.toml");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Loads `text` as if it were a file named edited.toml.
inline AppConfig load(const std::string& text) {
  auto r = TomlReader::fromString(text, "edited.toml");
  return appConfigFromToml(r);
}

/// The ConfigError that loading `text` gives, or "<no error>".
inline std::string loadError(const std::string& text) {
  try {
    load(text);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "<no error>";
}

}  // namespace cathnav::config::test_support
