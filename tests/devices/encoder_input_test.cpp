// Specification of the encoder helpers (counter unwrapping, counts → handle units) and of
// the 3-D input normalization.
#include <gtest/gtest.h>

#include <filesystem>

#include <cstdlib>

#include "cathnav/devices/encoder.hpp"
#include "cathnav/devices/input3d.hpp"

using namespace cathnav;
using namespace cathnav::devices;

TEST(CounterUnwrapper, Keeps64BitCountsAcrossTheTwentyFourBitWrapInBothDirections) {
  CounterUnwrapper u(24);
  EXPECT_EQ(u.update(0xFFFFF0), 0);  // first read defines zero
  EXPECT_EQ(u.update(0x000010), 32);  // forward through the wrap
  EXPECT_EQ(u.update(0xFFFFE0), -16);  // back through it
  for (int i = 0; i < 100; ++i) u.update(static_cast<std::uint32_t>((0xFFFFE0 + 0x100000u * (i + 1)) & 0xFFFFFF));
  EXPECT_EQ(u.value(), -16 + 100 * 0x100000);
  u.reset(5);
  EXPECT_EQ(u.update(123), 5);
  EXPECT_THROW(CounterUnwrapper(1), std::invalid_argument);
}

TEST(EncoderConversion, QuadratureCountsBecomeHandleUnitsThroughTheGearing) {
  model::AxisParams twist{0, 2, 400.0, 5.0, -540.0, 540.0, 50.0, 2, 1600.0, false};  // 72:1, 400 lines × 4
  EXPECT_NEAR(encoderCountsToUnits(twist, 1600), 5.0, 1e-12);     // one motor turn
  EXPECT_NEAR(encoderCountsToUnits(twist, 1), 0.003125, 1e-15);  // a quarter step
  twist.sign_inverted = true;
  EXPECT_NEAR(encoderCountsToUnits(twist, 1600), -5.0, 1e-12);
  model::AxisParams no_encoder = twist;
  no_encoder.encoder_counts_per_rev = 0;
  EXPECT_THROW(encoderCountsToUnits(no_encoder, 1), std::invalid_argument);
}

TEST(EncoderConversion, HandlePositionPicksEachAxisFromItsChannel) {
  model::RobotParams robot;
  robot.axis(model::Axis::Travel) = {0, 1, 400.0, 10.16, 0.0, 254.0, 25.4, 2, 1600.0, false};
  robot.axis(model::Axis::Twist) = {0, 2, 400.0, 20.0, -540.0, 540.0, 100.0, 2, 1600.0, false};
  robot.axis(model::Axis::Knob) = {1, 3, 400.0, 4.0, -45.0, 45.0, 20.0, 2, 1600.0, false};
  EncoderSample s;
  s.counts = {1600, 800, -400, 99};
  const auto h = encoderPosition(s, robot, {3, 0, 2});
  EXPECT_NEAR(h.travel_mm, 99 / 1600.0 * 10.16, 1e-12);
  EXPECT_NEAR(h.twist_deg, 20.0, 1e-12);
  EXPECT_NEAR(h.knob_deg, -1.0, 1e-12);
  EXPECT_THROW(encoderPosition(s, robot, {4, 0, 2}), std::out_of_range);
}

TEST(SpaceNavigatorAxis, DeadBandReadsZeroAndFullScaleClampsToOne) {
  EXPECT_EQ(normalizeSpaceNavigatorAxis(0), 0.0);
  EXPECT_EQ(normalizeSpaceNavigatorAxis(10), 0.0);
  EXPECT_EQ(normalizeSpaceNavigatorAxis(-10), 0.0);
  EXPECT_NEAR(normalizeSpaceNavigatorAxis(180), 0.5, 1e-12);
  EXPECT_NEAR(normalizeSpaceNavigatorAxis(-180), -0.5, 1e-12);
  EXPECT_EQ(normalizeSpaceNavigatorAxis(350), 1.0);
  EXPECT_EQ(normalizeSpaceNavigatorAxis(-5000), -1.0);
  EXPECT_THROW(normalizeSpaceNavigatorAxis(1, 10, 10), std::invalid_argument);
}

TEST(SpaceNavigatorInput, WithoutLibspnavOpeningIsAClearErrorNotACrash) {
  SteadyClock clock;
  if (spaceNavigatorAvailable()) {
    // Built with libspnav: without spacenavd (libspnav 1.0 connects to /var/run/spnav.sock)
    // spnav_open fails, which must also be a clear error.
    if (std::filesystem::exists("/var/run/spnav.sock")) GTEST_SKIP() << "spacenavd is running on this machine";
    try {
      openSpaceNavigator(clock);
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("spacenavd"), std::string::npos) << e.what();
    }
  } else {
    try {
      openSpaceNavigator(clock);
      FAIL();
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("libspnav"), std::string::npos);
    }
  }
}
