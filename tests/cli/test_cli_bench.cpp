// `cathnav-cli bench navigation`: the figures file issue 4 specifies, and its refusals.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "cli/cli_runner.hpp"

namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

std::string readAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// The number of the first `"key":` in the text (NaN when there is none). With one controller
/// in the file every flat key occurs once.
double numberOf(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\":(-?[0-9.eE+-]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return NAN;
  return std::stod(m[1]);
}

/// One statistic of a figure object: "figure":{"mean":…,"sd":…,"median":…,"p95":…}.
double statOf(const std::string& json, const std::string& figure, const std::string& stat) {
  const std::regex re("\"" + figure + "\":\\{[^}]*\"" + stat + "\":(-?[0-9.eE+-]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return NAN;
  return std::stod(m[1]);
}

class CliBenchNavigation : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("cathnav_cli_bench_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CliBenchNavigation, TheJsonHoldsTheFiguresIssue4Names) {
  const fs::path out = dir_ / "random.json";
  const auto r = runCli("bench navigation --protocol random --trials 4 --seed 3 --controllers cathnav --json " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("Navigation benchmark, protocol random"));
  const std::string j = readAll(out);
  EXPECT_THAT(j, ::testing::StartsWith("{\"protocol\":\"random\",\"seed\":3,\"controllers\":{\"cathnav\":{\"trials\":4,"));
  const double successes = numberOf(j, "successes");
  EXPECT_GE(successes, 0.0);
  EXPECT_LE(successes, 4.0);
  for (const char* figure : {"final_distance_mm", "duration_s", "final_offset_mm", "motion_floor_mm"}) {
    for (const char* stat : {"mean", "sd", "median", "p95"}) {
      EXPECT_TRUE(std::isfinite(statOf(j, figure, stat))) << figure << "." << stat << " in " << j;
    }
    EXPECT_LE(statOf(j, figure, "median"), statOf(j, figure, "p95") + 1e-9) << figure;
  }
  EXPECT_EQ(numberOf(j, "limit_violations"), 0.0);
  EXPECT_GE(numberOf(j, "max_wall_push_mm"), 0.0);
  EXPECT_EQ(numberOf(j, "wall_trials"), 2.0);  // every other random target is on the wall
  EXPECT_GT(numberOf(j, "max_robot_tip_speed_mm_s"), 0.0);
  EXPECT_GT(numberOf(j, "max_robot_tip_accel_mm_s2"), 0.0);
  EXPECT_GT(numberOf(j, "duration_over_bound_median"), 1.0);  // no controller beats the bound
  // The interior targets' beat-following demand (performance.md, the motion floor).
  EXPECT_EQ(numberOf(j, "interior_trials"), 2.0);
  EXPECT_GT(statOf(j, "follow_beat_accel_mm_s2", "median"), 0.0);
  EXPECT_GT(statOf(j, "follow_beat_speed_mm_s", "median"), 0.0);
}

TEST_F(CliBenchNavigation, TheThesisProtocolHasNoInteriorTargetsAndSaysNothingOfFollowingThem) {
  const fs::path out = dir_ / "thesis.json";
  const auto r = runCli("bench navigation --protocol thesis --trials 3 --controllers cathnav --json " + out.string());
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("Tricuspid Valve Annulus"));
  EXPECT_THAT(r.out, ::testing::Not(HasSubstr("following the beat")));
  const std::string j = readAll(out);
  EXPECT_EQ(numberOf(j, "wall_trials"), 3.0);
  EXPECT_THAT(j, ::testing::Not(HasSubstr("interior_trials")));
}

TEST_F(CliBenchNavigation, BadOptionsAreRefusedWithTheReason) {
  // "2>&1; exit $?" keeps the message (runCli drops stderr) and the command's own exit code.
  const auto protocol = runCli("bench navigation --protocol spiral 2>&1; exit $?");
  EXPECT_EQ(protocol.exit_code, 2);
  EXPECT_THAT(protocol.out, HasSubstr("--protocol must be thesis or random"));
  const auto controller = runCli("bench navigation --controllers cathnav,robot 2>&1; exit $?");
  EXPECT_EQ(controller.exit_code, 2);
  EXPECT_THAT(controller.out, HasSubstr("robot"));
  EXPECT_EQ(runCli("bench navigation --trials 0").exit_code, 2);
  EXPECT_EQ(runCli("bench navigation --calibration guess").exit_code, 2);
  const fs::path out = dir_ / "none.json";
  EXPECT_EQ(runCli("bench navigation --plant /nonexistent.toml --json " + out.string()).exit_code, 2);
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
