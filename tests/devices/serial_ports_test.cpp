// listSerialPorts on a made-up /dev: stable by-id names first, then device nodes by kind and
// number; other nodes and a missing directory list nothing.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cathnav/devices/serial_ports.hpp"

namespace fs = std::filesystem;

namespace {

struct FakeDev {
  FakeDev() {
    std::string tmpl = (fs::temp_directory_path() / "cathnav-dev-XXXXXX").string();
    if (::mkdtemp(tmpl.data()) != nullptr) root = tmpl;
  }
  ~FakeDev() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
  void node(const std::string& name) const { std::ofstream(root / name) << ""; }
  fs::path root;
};

TEST(SerialPorts, ByIdNamesComeFirstThenNodesByKindAndNumber) {
  FakeDev dev;
  ASSERT_FALSE(dev.root.empty());
  for (const char* n : {"ttyUSB10", "ttyUSB2", "ttyACM0", "ttyS0", "tty", "tty1", "null", "ttyUSB0"}) dev.node(n);
  fs::create_directories(dev.root / "serial" / "by-id");
  fs::create_symlink(dev.root / "ttyUSB2", dev.root / "serial" / "by-id" / "usb-Velmex_VXM-if00-port0");
  fs::create_symlink(dev.root / "ttyUSB0", dev.root / "serial" / "by-id" / "usb-NDI_Aurora_SCU-if00-port0");
  const std::string r = dev.root.string();
  const std::vector<std::string> expected = {
      r + "/serial/by-id/usb-NDI_Aurora_SCU-if00-port0", r + "/serial/by-id/usb-Velmex_VXM-if00-port0",
      r + "/ttyUSB0", r + "/ttyUSB2", r + "/ttyUSB10", r + "/ttyACM0", r + "/ttyS0"};
  EXPECT_EQ(cathnav::devices::listSerialPorts(r), expected);
}

TEST(SerialPorts, AMissingDirectoryListsNothing) {
  EXPECT_TRUE(cathnav::devices::listSerialPorts("/nonexistent/cathnav-dev").empty());
}

}  // namespace
