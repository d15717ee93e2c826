#include "cathnav/devices/serial_ports.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <string_view>
#include <system_error>
#include <tuple>

namespace cathnav::devices {

namespace {
namespace fs = std::filesystem;

/// ttyUSB10 sorts after ttyUSB9: (kind, number); names without a trailing number sort first.
std::tuple<int, long, std::string> portOrder(const std::string& name) {
  static constexpr std::string_view kinds[] = {"ttyUSB", "ttyACM", "ttyS"};
  int kind = 0;
  for (; kind < 3; ++kind) {
    if (name.rfind(kinds[kind], 0) == 0) break;
  }
  const std::string digits = name.substr(kind < 3 ? kinds[kind].size() : 0);
  long number = -1;
  if (!digits.empty() && std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
    number = std::stol(digits);
  }
  return {kind, number, name};
}
}  // namespace

std::vector<std::string> listSerialPorts(const std::string& dev_root) {
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path by_id = fs::path(dev_root) / "serial" / "by-id";
  std::vector<std::string> stable;
  for (fs::directory_iterator it(by_id, ec), end; !ec && it != end; it.increment(ec)) {
    stable.push_back(it->path().string());
  }
  std::sort(stable.begin(), stable.end());
  out.insert(out.end(), stable.begin(), stable.end());

  std::vector<std::string> nodes;
  ec.clear();
  for (fs::directory_iterator it(dev_root, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const bool serial = name.rfind("ttyUSB", 0) == 0 || name.rfind("ttyACM", 0) == 0 ||
                        (name.rfind("ttyS", 0) == 0 && name.size() > 4);
    if (serial) nodes.push_back(name);
  }
  std::sort(nodes.begin(), nodes.end(), [](const std::string& a, const std::string& b) { return portOrder(a) < portOrder(b); });
  for (const auto& n : nodes) out.push_back((fs::path(dev_root) / n).string());
  return out;
}

}  // namespace cathnav::devices
