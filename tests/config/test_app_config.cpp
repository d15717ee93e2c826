#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "cathnav/config/app_config.hpp"
#include "config/config_test_support.hpp"

using namespace cathnav;
using ::testing::HasSubstr;

namespace {
using config::test_support::loadError;
using config::test_support::shippedText;
int lineOf(const std::string& text, const std::string& needle) {
  const auto pos = text.find(needle);
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<long>(pos), '\n'));
}
}  // namespace

TEST(AppConfig, ShippedDefaultsLoadWithThesisValues) {
  const auto c = config::loadAppConfig(std::string(CATHNAV_SOURCE_DIR) + "/config/cathnav.toml");
  EXPECT_DOUBLE_EQ(c.catheter.bending_length_mm, 50.0);
  EXPECT_DOUBLE_EQ(c.catheter.tip_length_mm, 5.0);
  const auto& twist = c.robot.axis(model::Axis::Twist);
  const auto& knob = c.robot.axis(model::Axis::Knob);
  const auto& travel = c.robot.axis(model::Axis::Travel);
  EXPECT_DOUBLE_EQ(twist.min_units, -540.0);
  EXPECT_DOUBLE_EQ(twist.max_units, 540.0);
  EXPECT_DOUBLE_EQ(knob.min_units, -45.0);
  EXPECT_DOUBLE_EQ(knob.max_units, 45.0);
  // 254 mm stage; the software range keeps clear of both limit switches (handle 0 = − switch).
  EXPECT_GT(travel.min_units, 0.0);
  EXPECT_LT(travel.max_units, 254.0);
  EXPECT_GT(travel.max_units - travel.min_units, 250.0);
  // Table 3.2 resolutions: 0.0254 mm, 0.05°, 0.01° per step.
  EXPECT_NEAR(travel.unitsPerStep(), 0.0254, 1e-12);
  EXPECT_NEAR(twist.unitsPerStep(), 0.05, 1e-12);
  EXPECT_NEAR(knob.unitsPerStep(), 0.01, 1e-12);
  EXPECT_EQ(c.controller.filter_window, 15);
}

TEST(AppConfig, MissingKeyStopsLoading) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("tip_length_mm = 5.0[^\n]*\n"), "");
  const auto msg = loadError(text);
  EXPECT_THAT(msg, HasSubstr("edited.toml"));
  EXPECT_THAT(msg, HasSubstr("'catheter.tip_length_mm'"));
  EXPECT_THAT(msg, HasSubstr("missing"));
}

TEST(AppConfig, TypoKeyStopsLoadingWithItsLine) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("epsilon_p_mm ="), "epsilon_pmm =");
  const auto msg = loadError(text);
  // The renamed key is first reported missing: the typo'd one cannot be silently ignored.
  EXPECT_THAT(msg, HasSubstr("epsilon_p"));
  // With the right key present as well, the extra key itself is reported with its line.
  auto text2 = shippedText() + "\n[extra]\ntask_gian = 0.3\n";
  const auto msg2 = loadError(text2);
  EXPECT_THAT(msg2, HasSubstr("'extra.task_gian'"));
  EXPECT_THAT(msg2, HasSubstr("edited.toml:" + std::to_string(lineOf(text2, "task_gian"))));
}

TEST(AppConfig, WrongTypeStopsLoadingWithItsLine) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("task_gain = 0.5"), "task_gain = \"half\"");
  const auto msg = loadError(text);
  EXPECT_THAT(msg, HasSubstr("'controller.task_gain'"));
  EXPECT_THAT(msg, HasSubstr("edited.toml:" + std::to_string(lineOf(text, "task_gain = \"half\""))));
  EXPECT_THAT(msg, HasSubstr("expected a number"));
}

TEST(AppConfig, TwistLimitBeyondManufacturerRangeIsRejected) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("max = 540.0"), "max = 720.0");
  const auto msg = loadError(text);
  EXPECT_THAT(msg, HasSubstr("'robot.twist.max'"));
  EXPECT_THAT(msg, HasSubstr("out of range"));
}

TEST(AppConfig, KnobLimitBeyondRangeIsRejected) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("min = -45.0"), "min = -60.0");
  EXPECT_THAT(loadError(text), HasSubstr("'robot.knob.min'"));
}

TEST(AppConfig, SpeedBeyondTheVxmIsRejected) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("max_speed = 67.0"), "max_speed = 300.0");
  EXPECT_THAT(loadError(text), HasSubstr("6000 steps/s"));
}

TEST(AppConfig, MotorOnTheWrongUnitIsRejected) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("vxm_motor = 3"), "vxm_motor = 2");
  EXPECT_THAT(loadError(text), HasSubstr("'robot.knob.vxm_motor'"));
}

TEST(AppConfig, UnsupportedBaudIsRejected) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("vxm_baud = 9600"), "vxm_baud = 14400");
  EXPECT_THAT(loadError(text), HasSubstr("9600, 19200 or 38400"));
}

TEST(AppConfig, WrongSchemaVersionIsRejected) {
  auto text = shippedText();
  text = std::regex_replace(text, std::regex("schema_version = 1"), "schema_version = 2");
  EXPECT_THAT(loadError(text), HasSubstr("version 2"));
}

TEST(AppConfig, MissingFileIsAClearError) {
  EXPECT_THROW(config::loadAppConfig("/nonexistent/cathnav.toml"), config::ConfigError);
}

TEST(AppConfig, KnobHysteresisIsAKnownModelAndExcludesTheOnlineIdentification) {
  auto text = shippedText();
  ASSERT_THAT(text, HasSubstr("knob_hysteresis = \"play\""));
  EXPECT_THAT(loadError(std::regex_replace(text, std::regex("knob_hysteresis = \"play\""), "knob_hysteresis = \"springs\"")),
              HasSubstr("'controller.cathnav.knob_hysteresis'"));
  // The identification fits the reversal lines of (2.21): with the play model it is refused, with
  // the reversal lines it loads.
  const std::string identifying = std::regex_replace(text, std::regex("identify_online = false"), "identify_online = true");
  EXPECT_THAT(loadError(identifying), HasSubstr("'controller.cathnav.identify_online'"));
  const std::string lines = std::regex_replace(identifying, std::regex("knob_hysteresis = \"play\""), "knob_hysteresis = \"reversal_lines\"");
  // The k3 identification of the play model (on in the shipped file) is refused with the reversal lines.
  ASSERT_THAT(text, HasSubstr("identify_knob_play = true"));
  EXPECT_THAT(loadError(lines), HasSubstr("'controller.cathnav.identify_knob_play'"));
  const std::string no_play_id = std::regex_replace(lines, std::regex("identify_knob_play = true"), "identify_knob_play = false");
  // The dead-zone search runs inside the play identifier: without it, a search is refused.
  ASSERT_THAT(text, HasSubstr("knob_dead_zone_search_deg = 6.0"));
  EXPECT_THAT(loadError(no_play_id), HasSubstr("'controller.cathnav.knob_dead_zone_search_deg'"));
  EXPECT_EQ(loadError(std::regex_replace(no_play_id, std::regex("knob_dead_zone_search_deg = 6.0"), "knob_dead_zone_search_deg = 0.0")),
            "<no error>");
  EXPECT_THAT(loadError(std::regex_replace(text, std::regex("knob_dead_zone_search_deg = 6.0"), "knob_dead_zone_search_deg = -1.0")),
              HasSubstr("'controller.cathnav.knob_dead_zone_search_deg'"));
  EXPECT_THAT(loadError(std::regex_replace(text, std::regex("knob_cam_ratio = 0.5"), "knob_cam_ratio = 12.0")),
              HasSubstr("'controller.cathnav.knob_cam_ratio'"));
  // In range, but with k3 = 0 the band would grow as fast as the knob: r_cam(1 − k3)/2 ≥ 1.
  const std::string slack = std::regex_replace(text, std::regex("knob_k3 = 0.85"), "knob_k3 = 0.0");
  EXPECT_THAT(loadError(std::regex_replace(slack, std::regex("knob_cam_ratio = 0.5"), "knob_cam_ratio = 2.5")),
              HasSubstr("must be < 1"));
}
