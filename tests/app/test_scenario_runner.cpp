// Scenario sessions on the simulated bench phantom, in virtual time: the handle goes through the
// plan and back to the start pose, every frame is accounted for, each sample is taken with the
// robot at its commanded pose, and the session feeds the analysis report, the CSV export and
// the replay.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>

#include "cathnav/app/replay.hpp"
#include "cathnav/app/scenario_runner.hpp"
#include "cathnav/session/analysis.hpp"
#include "cathnav/session/reader.hpp"
#include "session_test_support.hpp"

using namespace cathnav;
using namespace cathnav::app;
using namespace cathnav::app::testing;

namespace {

std::size_t lineCount(const std::string& path) {
  std::ifstream in(path);
  std::size_t n = 0;
  std::string line;
  while (std::getline(in, line)) ++n;
  return n;
}

}  // namespace

class DeflectionScenario : public ::testing::Test {
 protected:
  static constexpr int kReps = 2;
  static constexpr int kStepsPerCycle = 6;  // 45° knob in 15° steps, out and back

  static void SetUpTestSuite() {
    progress_calls_ = 0;  // the suite is set up again on each --gtest_repeat
    dir_ = std::make_unique<ScratchDir>();
    path_ = dir_->file("deflection.cathnav");
    ScenarioRunOptions o;
    o.spec.kind = session::ScenarioKind::Deflection;
    o.spec.profile = session::ScenarioProfile::Linear;
    o.spec.repetitions = kReps;
    o.spec.step = 15.0;
    o.condition = "0-10 mmHg";
    o.pressure_mmHg = 5.0;
    o.session.seed = 7;
    o.session.calibrate_on_plant = true;  // Alg 3.1–3.2 on the plant, as the thesis did before each experiment
    o.session.config_text = shippedConfigText();
    o.session.record_path = path_;
    plant_ = plantFile("bench-phantom.toml");
    result_ = runScenario(configFromText(o.session.config_text), plant_, o, [](const ScenarioProgress& p) {
      ++progress_calls_;
      last_progress_ = p;
    });
  }
  static void TearDownTestSuite() { dir_.reset(); }

  static std::unique_ptr<ScratchDir> dir_;
  static std::string path_;
  static sim::PlantParams plant_;
  static ScenarioResult result_;
  static int progress_calls_;
  static ScenarioProgress last_progress_;
};
std::unique_ptr<ScratchDir> DeflectionScenario::dir_;
std::string DeflectionScenario::path_;
sim::PlantParams DeflectionScenario::plant_;
ScenarioResult DeflectionScenario::result_;
int DeflectionScenario::progress_calls_ = 0;
ScenarioProgress DeflectionScenario::last_progress_;

TEST_F(DeflectionScenario, TheHandleReturnsToTheStartPose) {
  const model::HandlePosition& s = plant_.start_handle;
  EXPECT_TRUE(result_.returned_to_start);
  // One encoder count of each axis (config: 1600 counts per motor turn).
  EXPECT_NEAR(result_.end.travel_mm, s.travel_mm, 10.16 / 1600 + 1e-9);
  EXPECT_NEAR(result_.end.twist_deg, s.twist_deg, 20.0 / 1600 + 1e-9);
  EXPECT_NEAR(result_.end.knob_deg, s.knob_deg, 4.0 / 1600 + 1e-9);
  EXPECT_NEAR(result_.start.knob_deg, s.knob_deg, 4.0 / 1600 + 1e-9);
}

TEST_F(DeflectionScenario, ProgressIsReportedOncePerSample) {
  EXPECT_EQ(result_.samples, static_cast<std::size_t>(kReps * kStepsPerCycle));
  EXPECT_EQ(progress_calls_, kReps * kStepsPerCycle);
  EXPECT_EQ(last_progress_.done, last_progress_.total);
  EXPECT_EQ(last_progress_.repetition, kReps);
  EXPECT_EQ(last_progress_.step, kStepsPerCycle);
}

TEST_F(DeflectionScenario, TheRecordingHasOneFrameAndOneCyclePerControlCycleAndNoGap) {
  const session::SessionReader r(path_);
  const session::SessionSummary sum = r.summary();
  EXPECT_TRUE(sum.clean_close);
  EXPECT_EQ(sum.frame_rows, result_.cycles);
  EXPECT_EQ(sum.distinct_frames, result_.cycles);
  ASSERT_TRUE(sum.first_frame && sum.last_frame);
  EXPECT_EQ(static_cast<std::uint64_t>(*sum.last_frame - *sum.first_frame + 1), result_.cycles);
  EXPECT_EQ(sum.gap_frames, 0u);
  EXPECT_EQ(sum.unaccounted_frames, 0u);
  EXPECT_EQ(r.controlCycles().size(), result_.cycles);
  // 40 Hz: the frames span the virtual time the runner reports.
  EXPECT_NEAR(sum.last_t_s - sum.first_t_s, result_.virtual_time_s, 1e-6);
  EXPECT_NEAR(static_cast<double>(result_.cycles - 1) * 0.025, result_.virtual_time_s, 1e-6);
  EXPECT_EQ(r.metaValue("scenario.kind"), "deflection");
  EXPECT_EQ(r.metaValue("scenario.steps_per_cycle"), "6");
  EXPECT_EQ(r.metaValue("condition"), "0-10 mmHg");
}

TEST_F(DeflectionScenario, EachSampleIsTakenWithTheRobotAtItsCommandedPose) {
  const session::SessionReader r(path_);
  const auto steps = r.scenarioSteps();
  ASSERT_EQ(steps.size(), static_cast<std::size_t>(kReps * kStepsPerCycle));
  std::vector<session::StagePositionRecord> robot;
  for (const auto& p : r.stagePositions()) {
    if (p.source == "robot_state") robot.push_back(p);
  }
  for (std::size_t i = 0; i < steps.size(); ++i) {
    EXPECT_EQ(steps[i].repetition, static_cast<int>(i) / kStepsPerCycle);
    EXPECT_EQ(steps[i].step, static_cast<int>(i) % kStepsPerCycle);
    const int k = steps[i].step;
    const double commanded = plant_.start_handle.knob_deg + 15.0 * (k <= 3 ? k : 6 - k);
    EXPECT_NEAR(steps[i].knob_deg, commanded, 1e-9) << i;
    const auto at = std::find_if(robot.rbegin(), robot.rend(), [&](const auto& p) { return p.t_s <= steps[i].t_s; });
    ASSERT_NE(at, robot.rend());
    EXPECT_NEAR(at->knob_deg, commanded, 0.01) << "sample " << i << " taken before the knob arrived";
  }
}

TEST_F(DeflectionScenario, AnalyzeWritesAReportWithTheScenarioTable) {
  ScratchDir out;
  const std::string dir = out.file("report");
  const session::AnalysisReport rep = session::writeAnalysisReport({path_}, dir);
  ASSERT_EQ(rep.scenarios.size(), 1u);
  EXPECT_EQ(rep.scenarios[0].kind, "deflection");
  EXPECT_EQ(rep.scenarios[0].profile, "linear");
  ASSERT_EQ(rep.scenarios[0].conditions.size(), 1u);
  const session::ConditionAnalysis& c = rep.scenarios[0].conditions[0];
  EXPECT_EQ(c.condition, "0-10 mmHg");
  EXPECT_EQ(c.samples, static_cast<std::size_t>(kReps * kStepsPerCycle));
  EXPECT_EQ(c.repetitions, kReps);
  EXPECT_EQ(c.cycle_points, static_cast<std::size_t>(kStepsPerCycle));
  // The phantom's catheter is not the nominal model (length, load bend): at 5 mmHg the thesis's
  // Table 4.4 has 0.77 ± 0.42 mm; the simulated one must be of that order, well inside 2 mm.
  EXPECT_GT(c.position_error_mm.mean, 0.1);
  EXPECT_LT(c.position_error_mm.mean, 2.0);
  ASSERT_FALSE(rep.files_written.empty());
  EXPECT_EQ(std::filesystem::path(rep.files_written.front()).filename(), "index.html");
  EXPECT_GT(std::filesystem::file_size(rep.files_written.front()), 1000u);
}

TEST_F(DeflectionScenario, ExportWritesOneCsvPerStream) {
  ScratchDir out;
  const std::string dir = out.file("csv");
  const std::vector<std::string> files = session::exportCsv(path_, dir);
  std::set<std::string> names;
  for (const auto& f : files) names.insert(std::filesystem::path(f).filename().string());
  const std::set<std::string> expected = {"meta.csv", "tracker_frames.csv", "tracker_sensors.csv", "gaps.csv",
                                          "control_cycles.csv", "motion_commands.csv", "vxm_replies.csv",
                                          "stage_positions.csv", "navigator_states.csv", "user_actions.csv",
                                          "faults.csv", "scenario_steps.csv", "navigation_runs.csv"};
  EXPECT_EQ(names, expected);
  EXPECT_EQ(lineCount(dir + "/control_cycles.csv"), result_.cycles + 1) << "header + one row per cycle";
  EXPECT_EQ(lineCount(dir + "/tracker_sensors.csv"), 3 * result_.cycles + 1) << "three coils per frame";
  EXPECT_EQ(lineCount(dir + "/scenario_steps.csv"), static_cast<std::size_t>(kReps * kStepsPerCycle + 1));
}

TEST_F(DeflectionScenario, TheScenarioSessionReplaysIdentically) {
  const ReplayReport rep = replaySession(path_);
  EXPECT_TRUE(rep.exact_inputs);
  EXPECT_GT(rep.recorded_moves, static_cast<std::uint64_t>(kReps * kStepsPerCycle) - 1);
  EXPECT_TRUE(rep.identical()) << rep.differing_decisions << " decisions, " << rep.differing_cycle_rows << " rows differ";
}

TEST(ScenarioRunner, APlanOutsideTheRobotRangeIsRefusedBeforeAnythingIsRecorded) {
  ScratchDir dir;
  ScenarioRunOptions o;
  o.spec.kind = session::ScenarioKind::Deflection;
  o.start = model::HandlePosition{127.0, 0.0, 14.0};  // 14° + 45° is past the knob's 45° limit
  o.session.config_text = shippedConfigText();
  o.session.record_path = dir.file("never.cathnav");
  o.session.calibrate_on_plant = false;
  EXPECT_THROW(runScenario(configFromText(o.session.config_text), plantFile("bench-phantom.toml"), o), std::invalid_argument);
  EXPECT_FALSE(std::filesystem::exists(o.session.record_path));
}
