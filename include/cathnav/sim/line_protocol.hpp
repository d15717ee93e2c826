#pragma once
// The small ASCII line protocol CathNav defines for devices that have no serial protocol of
// their own on Linux (the US Digital USB1 encoder interface, a 3D input device): one command
// per line, one reply per line, each reply ending in `*HH` (XOR of every byte before the `*`,
// two uppercase hex digits) and LF, like NMEA. Specified in docs/emulators.md.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace cathnav::sim::lineproto {

/// Longest command line an emulator keeps; the rest of a longer line is dropped.
inline constexpr std::size_t kMaxLine = 128;

/// The whitespace-separated words of a command line.
inline std::vector<std::string> words(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> w;
  for (std::string s; in >> s;) w.push_back(s);
  return w;
}

inline std::uint8_t checksum(std::string_view body) {
  std::uint8_t x = 0;
  for (unsigned char c : body) x = static_cast<std::uint8_t>(x ^ c);
  return x;
}

/// body + "*HH\n"; `corrupt` gives a wrong checksum (fault injection).
inline std::string frame(std::string_view body, bool corrupt = false) {
  static const char* hex = "0123456789ABCDEF";
  const std::uint8_t c = static_cast<std::uint8_t>(checksum(body) ^ (corrupt ? 0x01 : 0x00));
  std::string s(body);
  s += '*';
  s += hex[c >> 4];
  s += hex[c & 0xF];
  s += '\n';
  return s;
}

/// The body of a framed line (without `*HH` and line end) if its checksum is right.
inline std::optional<std::string> unframe(std::string_view line) {
  while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.remove_suffix(1);
  if (line.size() < 3 || line[line.size() - 3] != '*') return std::nullopt;
  const std::string_view body = line.substr(0, line.size() - 3);
  const std::string expected = frame(body).substr(body.size() + 1, 2);
  if (line.substr(line.size() - 2) != expected) return std::nullopt;
  return std::string(body);
}

}  // namespace cathnav::sim::lineproto
