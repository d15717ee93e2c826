// The [devices] table of config/cathnav.toml: the hardware's serial ports, unset by default.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>
#include <string>

#include "cathnav/config/app_config.hpp"
#include "config/config_test_support.hpp"

using namespace cathnav;
using ::testing::HasSubstr;

namespace {
using config::test_support::load;
using config::test_support::loadError;
using config::test_support::shippedText;
/// The shipped file with its [devices] table replaced by `table` (empty: no table at all).
std::string withDevices(const std::string& table) {
  std::string text = shippedText();
  const auto at = text.find("[devices]");
  EXPECT_NE(at, std::string::npos);
  return text.substr(0, at) + table;
}
}  // namespace

TEST(DevicesConfig, ShippedFileLeavesEveryPortToTheCommandLineOrTheDialog) {
  const auto c = load(shippedText());
  EXPECT_EQ(c.devices.aurora_port, "");
  EXPECT_EQ(c.devices.vxm_port, "");
  EXPECT_EQ(c.devices.encoder_port, "");
}

TEST(DevicesConfig, AFileWithoutTheTableLoadsWithNoPorts) {
  const auto c = load(withDevices(""));
  EXPECT_EQ(c.devices.aurora_port, "");
  EXPECT_EQ(c.devices.vxm_port, "");
}

TEST(DevicesConfig, PortsAreRead) {
  const auto c = load(withDevices(
      "[devices]\naurora_port = \"/dev/serial/by-id/usb-NDI_Aurora-if00\"\nvxm_port = \"/dev/ttyUSB1\"\nencoder_port = \"\"\n"));
  EXPECT_EQ(c.devices.aurora_port, "/dev/serial/by-id/usb-NDI_Aurora-if00");
  EXPECT_EQ(c.devices.vxm_port, "/dev/ttyUSB1");
  EXPECT_EQ(c.devices.encoder_port, "");
}

TEST(DevicesConfig, ARelativePathTheSamePortTwiceAMissingKeyOrAnUnknownKeyIsALoadError) {
  EXPECT_THAT(loadError(withDevices("[devices]\naurora_port = \"ttyUSB0\"\nvxm_port = \"\"\nencoder_port = \"\"\n")),
              HasSubstr("devices.aurora_port"));
  EXPECT_THAT(loadError(withDevices("[devices]\naurora_port = \"/dev/ttyUSB0\"\nvxm_port = \"/dev/ttyUSB0\"\nencoder_port = \"\"\n")),
              HasSubstr("same device"));
  // The encoder may not share a port either: the same rule as the connection dialog's.
  EXPECT_THAT(loadError(withDevices("[devices]\naurora_port = \"/dev/ttyUSB0\"\nvxm_port = \"/dev/ttyUSB1\"\nencoder_port = \"/dev/ttyUSB1\"\n")),
              HasSubstr("'devices.encoder_port': the encoder interface cannot share a port"));
  EXPECT_THAT(loadError(withDevices("[devices]\naurora_port = \"/dev/ttyUSB0\"\nvxm_port = \"\"\n")),
              HasSubstr("devices.encoder_port"));
  EXPECT_THAT(loadError(withDevices("[devices]\naurora_port = \"\"\nvxm_port = \"\"\nencoder_port = \"\"\nvxm_baud = 9600\n")),
              HasSubstr("vxm_baud"));
  EXPECT_THAT(loadError(withDevices("[devices]\naurora_port = 0\nvxm_port = \"\"\nencoder_port = \"\"\n")),
              HasSubstr("devices.aurora_port"));
}
