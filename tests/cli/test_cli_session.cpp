// The session commands as a user runs them: record a small scenario, replay it (identical with
// the recorded configuration, different with another), analyse it and export it.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>

#include "cli/cli_runner.hpp"
#include "sanitizer_scale.hpp"

using ::testing::HasSubstr;

namespace {

// One repetition in the sanitizer trees (the recording, replay and export paths are the same;
// the CLI runs unoptimised there), two in the release tree.
constexpr int kReps = cathnav::test_scale::kSanitizedBuild ? 1 : 2;

long jsonInteger(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\":(-?[0-9]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return -1;
  return std::stol(m[1]);
}

class CliSession : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "cathnav-cli-session-XXXXXX").string();
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
    session_ = (dir_ / "twist.cathnav").string();
    const std::string src = CATHNAV_SOURCE_DIR;
    scenario_ = runCli("scenario twist --profile sinusoidal --reps " + std::to_string(kReps) + " --step 90 --calibration config --seed 5 --record " +
                       session_ + " --plant " + src + "/config/plant/default.toml --json");
  }
  static void TearDownTestSuite() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  static std::filesystem::path dir_;
  static std::string session_;
  static CliResult scenario_;
};
std::filesystem::path CliSession::dir_;
std::string CliSession::session_;
CliResult CliSession::scenario_;

}  // namespace

TEST_F(CliSession, ScenarioRecordsTheSamplesAndReturnsToTheStart) {
  ASSERT_EQ(scenario_.exit_code, 0) << scenario_.out;
  // 360° in 90° steps: 4 steps out, 4 back; kReps repetitions.
  EXPECT_EQ(jsonInteger(scenario_.out, "steps_per_cycle"), 8);
  EXPECT_EQ(jsonInteger(scenario_.out, "samples"), 8 * kReps);
  EXPECT_THAT(scenario_.out, HasSubstr("\"returned_to_start\":true"));
  EXPECT_TRUE(std::filesystem::exists(session_));
}

TEST_F(CliSession, ReplayWithTheRecordedConfigurationIsIdentical) {
  ASSERT_EQ(scenario_.exit_code, 0);
  const auto r = runCli("replay " + session_ + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("\"identical\":true"));
  EXPECT_THAT(r.out, HasSubstr("\"exact_inputs\":true"));
  EXPECT_EQ(jsonInteger(r.out, "differing_cycles"), 0);
  EXPECT_EQ(jsonInteger(r.out, "cycles"), jsonInteger(scenario_.out, "frames"));
}

TEST_F(CliSession, ReplayWithAnotherConfigurationReportsTheDifferences) {
  ASSERT_EQ(scenario_.exit_code, 0);
  // The twist axis limited to ±100°: every set point past it is clamped by the navigator.
  std::ifstream in(std::string(CATHNAV_SOURCE_DIR) + "/config/cathnav.toml");
  std::ostringstream text;
  text << in.rdbuf();
  std::string cfg = text.str();
  const std::string from = "min = -540.0               # manufacturer's twist limit\nmax = 540.0";
  const auto at = cfg.find(from);
  ASSERT_NE(at, std::string::npos);
  cfg.replace(at, from.size(), "min = -100.0\nmax = 100.0");
  const std::string other = (dir_ / "other.toml").string();
  std::ofstream(other) << cfg;
  const auto r = runCli("replay " + session_ + " --config " + other + " --json");
  ASSERT_EQ(r.exit_code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("\"identical\":false"));
  EXPECT_GT(jsonInteger(r.out, "differing_cycles"), 0);
  EXPECT_THAT(r.out, HasSubstr("\"first_difference\":{\"t_s\":"));
  const auto text_out = runCli("replay " + session_ + " --config " + other);
  EXPECT_THAT(text_out.out, HasSubstr("first difference at t = "));
  EXPECT_THAT(text_out.out, HasSubstr("DIFFERENT"));
}

TEST_F(CliSession, AnalyzeWritesTheReportAndExportWritesTheCsvFiles) {
  ASSERT_EQ(scenario_.exit_code, 0);
  const std::string report = (dir_ / "report").string();
  const auto a = runCli("analyze " + session_ + " --report " + report);
  ASSERT_EQ(a.exit_code, 0) << a.out;
  EXPECT_THAT(a.out, HasSubstr("twist sinusoidal"));
  EXPECT_TRUE(std::filesystem::exists(report + "/index.html"));
  const std::string csv = (dir_ / "csv").string();
  const auto e = runCli("export " + session_ + " --out " + csv);
  ASSERT_EQ(e.exit_code, 0) << e.out;
  EXPECT_THAT(e.out, HasSubstr("Exported 13 CSV files"));
  EXPECT_TRUE(std::filesystem::exists(csv + "/scenario_steps.csv"));
}

TEST(CliSessionErrors, BadArgumentsAreUsageErrors) {
  EXPECT_EQ(runCli("scenario spin --record /tmp/x.cathnav").exit_code, 2);
  EXPECT_EQ(runCli("scenario twist --profile square --record /tmp/x.cathnav").exit_code, 2);
  EXPECT_EQ(runCli("scenario twist --reps 0 --record /tmp/x.cathnav").exit_code, 2);
  EXPECT_EQ(runCli("replay").exit_code, 2);
  EXPECT_EQ(runCli("export /nonexistent.cathnav").exit_code, 2) << "--out is required";
  EXPECT_EQ(runCli("replay /nonexistent/session.cathnav").exit_code, 1);
}
