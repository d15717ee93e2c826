// The hardware connection dialog: prefilled from what the command line, the configuration and
// the last choice gave, OK only for a usable set of ports, and the reason in words otherwise.
#include <QComboBox>
#include <QTest>

#include <gtest/gtest.h>

#include "cathnav/ui/connection_dialog.hpp"

namespace cathnav::ui {
namespace {

TEST(HardwarePortsProblem, NamesWhatIsMissingOrWrong) {
  EXPECT_TRUE(hardwarePortsProblem({"/dev/ttyUSB0", "/dev/ttyUSB1", ""}).isEmpty());
  EXPECT_TRUE(hardwarePortsProblem({"/dev/ttyUSB0", "/dev/ttyUSB1", "/dev/ttyACM0"}).isEmpty());
  EXPECT_TRUE(hardwarePortsProblem({"", "/dev/ttyUSB1", ""}).contains("Aurora"));
  EXPECT_TRUE(hardwarePortsProblem({"/dev/ttyUSB0", "", ""}).contains("VXM"));
  EXPECT_TRUE(hardwarePortsProblem({"ttyUSB0", "/dev/ttyUSB1", ""}).contains("not an absolute device path"));
  EXPECT_TRUE(hardwarePortsProblem({"/dev/ttyUSB0", "/dev/ttyUSB0", ""}).contains("share"));
  EXPECT_TRUE(hardwarePortsProblem({"/dev/ttyUSB0", "/dev/ttyUSB1", "/dev/ttyUSB1"}).contains("encoder"));
}

TEST(ConnectionDialog, ListsThePortsFoundAndEnablesConnectOnlyForAUsableChoice) {
  const std::vector<std::string> found = {"/dev/serial/by-id/usb-NDI-if00", "/dev/ttyUSB0", "/dev/ttyUSB1"};
  ConnectionDialog d(found, {"/dev/ttyUSB0", "", ""});
  EXPECT_EQ(d.auroraBox()->count(), 3);
  EXPECT_EQ(d.encoderBox()->count(), 4);  // "none" first
  EXPECT_EQ(d.auroraBox()->currentText(), "/dev/ttyUSB0");
  EXPECT_FALSE(d.okEnabled());
  EXPECT_TRUE(d.problemText().contains("VXM"));

  d.vxmBox()->setCurrentIndex(1);  // /dev/ttyUSB0 again: the same device as the Aurora
  EXPECT_FALSE(d.okEnabled());
  EXPECT_TRUE(d.problemText().contains("share"));

  d.vxmBox()->setCurrentIndex(2);
  EXPECT_TRUE(d.okEnabled());
  EXPECT_TRUE(d.problemText().isEmpty());

  // A port that is not plugged in yet can be typed.
  d.encoderBox()->setFocus();
  d.encoderBox()->setCurrentText(QString());
  QTest::keyClicks(d.encoderBox(), "/dev/ttyACM3");
  EXPECT_TRUE(d.okEnabled());
  const HardwarePorts p = d.ports();
  EXPECT_EQ(p.aurora, "/dev/ttyUSB0");
  EXPECT_EQ(p.vxm, "/dev/ttyUSB1");
  EXPECT_EQ(p.encoder, "/dev/ttyACM3");
}

TEST(ConnectionDialog, WithNoPortFoundThePathsCanStillBeTyped) {
  ConnectionDialog d({}, {});
  EXPECT_EQ(d.auroraBox()->count(), 0);
  EXPECT_FALSE(d.okEnabled());
  d.auroraBox()->setCurrentText("/dev/ttyUSB4");
  d.vxmBox()->setCurrentText("/dev/ttyUSB5");
  EXPECT_TRUE(d.okEnabled());
}

}  // namespace
}  // namespace cathnav::ui
