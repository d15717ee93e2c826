// The console's plain-C++ parts: counters, fault advice, and the calibration session with its
// save into the configuration.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "cathnav/config/app_config.hpp"
#include "cathnav/ui/calibration_session.hpp"
#include "cathnav/ui/console_perf.hpp"
#include "cathnav/ui/fault_advice.hpp"
#include "ui_test_support.hpp"

namespace cathnav::ui {
namespace {

namespace fs = std::filesystem;

// ---- counters ---------------------------------------------------------------------------------

TEST(RateMeter, CountsTheEventsOfTheLastSecond) {
  RateMeter m(1.0);
  for (int k = 0; k <= 40; ++k) m.mark(0.025 * k);
  EXPECT_DOUBLE_EQ(m.rate(1.0), 40.0);  // events in (0, 1]: k = 1 … 40
  EXPECT_DOUBLE_EQ(m.rate(1.5), 20.0);
  EXPECT_DOUBLE_EQ(m.rate(3.0), 0.0);
  EXPECT_EQ(m.total(), 41u);
}

TEST(PerfLog, CsvRowHasOneFieldPerHeaderColumn) {
  ConsolePerf p;
  p.render_rate_hz = 39.5;
  p.latency_p99_ms = 0.42;
  auto fields = [](const std::string& s) { return std::count(s.begin(), s.end(), ',') + 1; };
  EXPECT_EQ(fields(perfCsvHeader()), fields(perfCsvRow(12.0, p)));
  EXPECT_NE(perfLogLine(p).find("p99 0.42 ms"), std::string::npos);
}

// ---- advice -----------------------------------------------------------------------------------

TEST(FaultAdvice, BeforeConnectTheOnlyAdviceIsToConnect) {
  const auto a = adviseOperator({}, false);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].level, AdviceLevel::Info);
  EXPECT_NE(a[0].action.find("Connect"), std::string::npos);
}

TEST(FaultAdvice, NormalOperationNeedsNoAdvice) {
  app::AppSnapshot s;
  s.robot.device = devices::DeviceState::Active;
  s.robot.homed = true;
  s.tracker.device = devices::DeviceState::Active;
  s.control.safety = app::SafetyState::Normal;
  EXPECT_TRUE(adviseOperator(s, true).empty());
}

TEST(FaultAdvice, ARobotFaultSaysAcknowledgeThenHomeAndComesFirst) {
  app::AppSnapshot s;
  s.robot.device = devices::DeviceState::Active;
  s.tracker.device = devices::DeviceState::Active;
  s.control.safety = app::SafetyState::Fault;
  s.control.safety_reason = "following error on knob";
  s.control.robot_needs_homing = true;
  s.tracker.down = true;
  s.tracker.health.last_error = "line closed";
  const auto a = adviseOperator(s, true);
  ASSERT_GE(a.size(), 2u);
  EXPECT_EQ(a[0].level, AdviceLevel::Fault);
  EXPECT_NE(a[0].what.find("following error"), std::string::npos);
  EXPECT_NE(a[0].action.find("Home"), std::string::npos);
  EXPECT_NE(a[1].action.find("Reset tracker"), std::string::npos);
}

TEST(FaultAdvice, ATrackerDownFaultIsOneLineWithTheTrackersRemedy) {
  app::AppSnapshot s;
  s.robot.device = devices::DeviceState::Active;
  s.robot.homed = true;
  s.control.safety = app::SafetyState::Fault;
  s.control.safety_reason = "tracker down after repeated errors";
  s.control.fault_code = app::EventCode::TrackerDown;
  s.tracker.down = true;
  const auto a = adviseOperator(s, true);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_NE(a[0].action.find("Reset tracker, then Acknowledge"), std::string::npos);
}

TEST(FaultAdvice, APauseSaysItResumesByItself) {
  app::AppSnapshot s;
  s.robot.device = devices::DeviceState::Active;
  s.robot.homed = true;
  s.control.safety = app::SafetyState::Paused;
  s.control.safety_reason = "paused: no fresh tracker frame for 150 ms";
  const auto a = adviseOperator(s, true);
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].level, AdviceLevel::Warning);
  EXPECT_NE(a[0].action.find("by itself"), std::string::npos);
}

// ---- calibration --------------------------------------------------------------------------

app::PoseFrame frameWith(std::uint32_t n, const model::SensorPose& s1, const model::SensorPose& s2,
                         const std::optional<Eigen::Vector3d>& s3) {
  app::PoseFrame f;
  f.frame_number = n;
  auto set = [&](app::SensorRole r, const model::SensorPose& p) {
    f.sensor(r).status = app::SensorStatus::Ok;
    f.sensor(r).pose = p;
  };
  set(app::SensorRole::Base, s1);
  set(app::SensorRole::Tip, s2);
  if (s3) {
    model::SensorPose p3;
    p3.position_mm = *s3;
    set(app::SensorRole::Reference, p3);
  }
  return f;
}

TEST(CalibrationSession, Algorithms31And32ConvergeToTheMountOffsets) {
  model::StudentTStoppingRule rule;
  rule.precision_mm = 0.05;
  rule.max_samples = 500;
  model::SensorMountGeometry g;  // l_S 8, r_S 0.4, r_C 1.17
  CalibrationSession cal(rule, g);
  const Eigen::Matrix3d R2 = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  model::SensorPose s1, s2;
  s1.position_mm = {0.0, 0.0, -200.0};
  s2.position_mm = {0.0, 0.0, -150.0};
  s2.orientation = Eigen::Quaterniond(R2);
  const Eigen::Vector3d v6_true(0.0, -1.65, 9.0);

  cal.begin(CalibrationStep::BaseTipOffsets);
  std::uint32_t n = 0;
  for (int i = 0; i < 200 && !cal.finished(CalibrationStep::BaseTipOffsets); ++i) {
    // A small, deterministic wobble of the coils' orientation (±0.1°).
    const double w = 0.0017 * std::sin(1.3 * i);
    model::SensorPose a = s1, b = s2;
    a.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(w, Eigen::Vector3d::UnitY()));
    b.orientation = Eigen::Quaterniond(R2 * Eigen::AngleAxisd(-w, Eigen::Vector3d::UnitY()));
    EXPECT_TRUE(cal.addFrame(frameWith(++n, a, b, std::nullopt)));
  }
  ASSERT_TRUE(cal.finished(CalibrationStep::BaseTipOffsets));
  EXPECT_TRUE(cal.baseCriterion().met);
  EXPECT_FALSE(cal.addFrame(frameWith(n, s1, s2, std::nullopt)));  // the same frame twice is one sample

  cal.begin(CalibrationStep::TipVector);
  for (int i = 0; i < 500 && !cal.finished(CalibrationStep::TipVector); ++i) {
    const Eigen::Vector3d noise(0.02 * std::sin(0.7 * i), 0.02 * std::cos(1.1 * i), 0.02 * std::sin(2.3 * i));
    cal.addFrame(frameWith(++n, s1, s2, s2.position_mm + R2 * v6_true + noise));
  }
  ASSERT_TRUE(cal.finished(CalibrationStep::TipVector));
  const CriterionView c6 = cal.v6Criterion();
  EXPECT_TRUE(c6.met);
  EXPECT_LT(c6.half_width.maxCoeff(), 0.05);

  const model::CalibrationVectors v = cal.result();
  const double b = -(g.coil_radius_mm + g.shaft_radius_mm);
  // S1 has identity orientation up to the wobble: ^S b = (b, 0, 0), v1 = (0, 0, l/2) + b (3.1).
  // The wobble tilts ^S b by at most |b|·0.0017 ≈ 0.0027 mm, which bounds the error of the mean.
  const double wobble_mm = std::abs(b) * 0.0017;
  EXPECT_NEAR(v.v1_sensor.x(), b, wobble_mm);
  EXPECT_NEAR(v.v1_sensor.z(), g.coil_length_mm / 2.0, wobble_mm);
  const Eigen::Vector3d b2 = R2.transpose() * Eigen::Vector3d(b, 0.0, 0.0);
  EXPECT_LT((v.v4_sensor - (b2 + Eigen::Vector3d(0.0, 0.0, -g.coil_length_mm / 2.0))).norm(), wobble_mm);
  EXPECT_LT((v.v6_sensor - v6_true).norm(), 0.02);
}

TEST(CalibrationSession, ResultWithoutSamplesIsAClearError) {
  CalibrationSession cal({}, {});
  EXPECT_THROW(cal.result(), std::logic_error);
}

fs::path tempCopyOfShippedConfig(const fs::path& dir, const std::string& name) {
  const fs::path p = dir / name;
  fs::copy_file(fs::path(CATHNAV_SOURCE_DIR) / "config" / "cathnav.toml", p, fs::copy_options::overwrite_existing);
  return p;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(SaveCalibration, RewritesTheThreeVectorsAndKeepsEverythingElse) {
  const cathnav::ui::testing::TempDir dir;  // a fresh one: no file of an earlier run can stand in for this one's
  const fs::path p = tempCopyOfShippedConfig(dir.path, "save_ok.toml");
  const std::string before = slurp(p);
  model::CalibrationVectors v;
  v.v1_sensor = {0.1, -1.6, 4.2};
  v.v4_sensor = {-0.2, -1.7, -3.9};
  v.v6_sensor = {0.05, -1.62, 9.1};
  saveCalibrationToConfig(p.string(), v);
  const config::AppConfig cfg = config::loadAppConfig(p.string());
  EXPECT_LT((cfg.calibration.v1_mm - v.v1_sensor).norm(), 1e-4);
  EXPECT_LT((cfg.calibration.v4_mm - v.v4_sensor).norm(), 1e-4);
  EXPECT_LT((cfg.calibration.v6_mm - v.v6_sensor).norm(), 1e-4);
  const std::string after = slurp(p);
  EXPECT_NE(after.find("# sensor-frame vectors"), std::string::npos);  // the table's comment survives
  EXPECT_EQ(std::count(after.begin(), after.end(), '\n'), std::count(before.begin(), before.end(), '\n'));
}

TEST(SaveCalibration, AFileWithoutTheVectorsIsRefusedAndLeftAlone) {
  const cathnav::ui::testing::TempDir dir;
  const fs::path p = dir.path / "no_calibration.toml";
  {
    std::ofstream out(p);
    out << "schema_version = 1\n[catheter]\nbending_length_mm = 50.0\n";
  }
  const std::string before = slurp(p);
  EXPECT_THROW(saveCalibrationToConfig(p.string(), {}), std::runtime_error);
  EXPECT_EQ(slurp(p), before);
  EXPECT_THROW(saveCalibrationToConfig((p.parent_path() / "missing.toml").string(), {}), std::runtime_error);
}

}  // namespace
}  // namespace cathnav::ui
