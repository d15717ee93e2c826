#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <utility>

#include "cathnav/control/nav_safety.hpp"
#include "cathnav/control/nav_types.hpp"
#include "nav_test_support.hpp"

using namespace cathnav;
using namespace cathnav::control;
using model::Axis;

TEST(ScheduleAxes, SequentialGivesEveryMovingAxisItsOwnPhaseInOrder) {
  const auto robot = navtest::thesisRobot();
  const model::HandlePosition from{10, 0, 0}, to{12, 30, -5};
  const auto ph = scheduleAxes(robot, from, to, AxisScheduling::Sequential, {Axis::Knob, Axis::Twist, Axis::Travel},
                               {1e-3, 1e-3, 1e-3});
  EXPECT_EQ(ph[static_cast<int>(Axis::Knob)], 0);
  EXPECT_EQ(ph[static_cast<int>(Axis::Twist)], 1);
  EXPECT_EQ(ph[static_cast<int>(Axis::Travel)], 2);
}

TEST(ScheduleAxes, SimultaneousPairsAxesOnDifferentUnitsOnly) {
  const auto robot = navtest::thesisRobot();  // travel, twist on the master; knob on the slave
  const model::HandlePosition from{10, 0, 0}, to{12, 30, -5};
  const auto ph = scheduleAxes(robot, from, to, AxisScheduling::Simultaneous, {Axis::Twist, Axis::Knob, Axis::Travel},
                               {1e-3, 1e-3, 1e-3});
  EXPECT_EQ(ph[static_cast<int>(Axis::Twist)], 0);
  EXPECT_EQ(ph[static_cast<int>(Axis::Knob)], 0);   // slave unit: moves with the twist
  EXPECT_EQ(ph[static_cast<int>(Axis::Travel)], 1); // master unit is busy with the twist
}

TEST(ScheduleAxes, AxesInsideTheDeadbandDoNotMove) {
  const auto robot = navtest::thesisRobot();
  const model::HandlePosition from{10, 0, 0}, to{10.0005, 30, 0};
  const auto ph = scheduleAxes(robot, from, to, AxisScheduling::Simultaneous, {Axis::Travel, Axis::Twist, Axis::Knob},
                               {1e-3, 1e-3, 1e-3});
  EXPECT_EQ(ph[static_cast<int>(Axis::Travel)], -1);
  EXPECT_EQ(ph[static_cast<int>(Axis::Twist)], 0);
  EXPECT_EQ(ph[static_cast<int>(Axis::Knob)], -1);
}

TEST(SafetyClamp, TargetsOutsideTheActuatorRangesAreClampedToThem) {
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  MotionCommand c;
  c.kind = MotionCommand::Kind::Move;
  c.target = {300.0, -900.0, 60.0};
  c.speed_units_s = {10, 10, 10};
  c.phase = {0, 1, 0};
  ClampReport rep;
  const auto out = clampCommand(c, limits, {0.0, 0.0, 0.0}, &rep);
  EXPECT_TRUE(rep.target_clamped);
  EXPECT_DOUBLE_EQ(out.target.travel_mm, 254.0);
  EXPECT_DOUBLE_EQ(out.target.twist_deg, -540.0);
  EXPECT_DOUBLE_EQ(out.target.knob_deg, 45.0);
}

TEST(SafetyClamp, PhaseSpeedsAreScaledTogetherToTheMaximumTipSpeed) {
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  MotionCommand c;
  c.kind = MotionCommand::Kind::Move;
  c.target = {50.0, 90.0, 10.0};
  c.speed_units_s = {67.0, 100.0, 40.0};
  c.phase = {1, 0, 0};  // twist + knob together, then travel
  const TipSensitivity s{1.0, 0.5, 1.0};  // mm per unit
  ClampReport rep;
  const auto out = clampCommand(c, limits, s, &rep);
  EXPECT_TRUE(rep.tip_speed_scaled);
  // Phase 0: 100·0.5 + 40·1 = 90 mm/s → scaled by 20/90; the ratio twist:knob is kept.
  EXPECT_NEAR(out.speed_units_s[1], 100.0 * 20.0 / 90.0, 1e-9);
  EXPECT_NEAR(out.speed_units_s[2], 40.0 * 20.0 / 90.0, 1e-9);
  // Phase 1: travel alone, 67 mm/s → 20 mm/s.
  EXPECT_NEAR(out.speed_units_s[0], 20.0, 1e-9);
  EXPECT_TRUE(commandWithinLimits(out, limits, s));
  EXPECT_FALSE(commandWithinLimits(c, limits, s));
}

TEST(SafetyClamp, NonFiniteTargetsBecomeNoMotionAndBadSpeedsTheSafeMaximum) {
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  MotionCommand c;
  c.kind = MotionCommand::Kind::Move;
  c.target = {std::nan(""), 0, 0};
  ClampReport rep;
  EXPECT_EQ(clampCommand(c, limits, {1, 1, 1}, &rep).kind, MotionCommand::Kind::None);
  EXPECT_TRUE(rep.rejected);
  c.target = {10, 0, 0};
  c.speed_units_s = {std::numeric_limits<double>::infinity(), -3.0, 0.0};
  const auto out = clampCommand(c, limits, {0, 0, 0}, &rep);
  EXPECT_TRUE(rep.speed_clamped);
  EXPECT_DOUBLE_EQ(out.speed_units_s[0], 67.0);
  EXPECT_DOUBLE_EQ(out.speed_units_s[1], 200.0);
  EXPECT_DOUBLE_EQ(out.speed_units_s[2], 40.2);
}

TEST(SafetyClamp, HaltAndNonePassThroughUnchanged) {
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  EXPECT_EQ(clampCommand(MotionCommand::makeHalt(HaltKind::Kill), limits, {1, 1, 1}).kind, MotionCommand::Kind::Halt);
  EXPECT_EQ(clampCommand(MotionCommand::none(), limits, {1, 1, 1}).kind, MotionCommand::Kind::None);
}

TEST(SafetyClamp, RandomCommandsNeverLeaveTheLimitsAfterClamping) {
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> wide(-2000.0, 2000.0);
  std::uniform_int_distribution<int> ph(-1, 2);
  std::uniform_real_distribution<double> sens(0.0, 5.0);
  for (int k = 0; k < 5000; ++k) {
    MotionCommand c;
    c.kind = MotionCommand::Kind::Move;
    c.target = {wide(rng), wide(rng), wide(rng)};
    c.speed_units_s = {wide(rng), wide(rng), wide(rng)};
    c.phase = {ph(rng), ph(rng), ph(rng)};
    const TipSensitivity s{sens(rng), sens(rng), sens(rng)};
    EXPECT_TRUE(commandWithinLimits(clampCommand(c, limits, s), limits, s)) << k;
  }
}

TEST(SafetyClamp, WorkspaceBoundProjectsOntoTheBall) {
  EXPECT_NEAR(clampToWorkspace(Eigen::Vector3d(0, 0, 120), 60.0).z(), 60.0, 1e-12);
  EXPECT_NEAR((clampToWorkspace(Eigen::Vector3d(3, 4, 0), 60.0) - Eigen::Vector3d(3, 4, 0)).norm(), 0.0, 1e-15);
  EXPECT_EQ(clampToWorkspace(Eigen::Vector3d(std::nan(""), 0, 0), 60.0).norm(), 0.0);
}

TEST(SafetyClamp, ConservativeSensitivityScalesWithReachAndSlopes) {
  const auto s = conservativeTipSensitivity(55.0, 0.9, 2.0, 40.0);
  EXPECT_DOUBLE_EQ(s[0], 1.0);
  EXPECT_NEAR(s[1], 55.0 * 0.9 * M_PI / 180.0, 1e-12);
  EXPECT_NEAR(s[2], 40.0 * 2.0 * M_PI / 180.0, 1e-12);
}

namespace {
MotionCommand moveTo(const model::HandlePosition& target, const std::array<double, 3>& speeds,
                     const std::array<int, 3>& phase) {
  MotionCommand c;
  c.kind = MotionCommand::Kind::Move;
  c.target = target;
  c.speed_units_s = speeds;
  c.phase = phase;
  return c;
}
}  // namespace

TEST(SafetyClamp, AxesWhoseTipDirectionsAreOrthogonalAddAsVectors) {
  // A twist moves the tip about the shaft axis, across the bending plane in which the knob moves
  // it: with that known (coupling 0), 50 mm/s of twist and 40 mm/s of knob are 64 mm/s, not 90.
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  const MotionCommand c = moveTo({50.0, 90.0, 10.0}, {67.0, 100.0, 40.0}, {1, 0, 0});
  TipSensitivity s{1.0, 0.5, 1.0};
  s.coupling = {1.0, 1.0, 0.0};  // (travel, twist), (travel, knob), (twist, knob)
  const auto out = clampCommand(c, limits, s);
  const double v = std::hypot(100.0 * 0.5, 40.0 * 1.0);
  EXPECT_NEAR(out.speed_units_s[1], 100.0 * 20.0 / v, 1e-9);
  EXPECT_NEAR(out.speed_units_s[2], 40.0 * 20.0 / v, 1e-9);
  EXPECT_TRUE(commandWithinLimits(out, limits, s));
  // A coupling outside [0, 1] is not trusted: the plain sum again.
  s.coupling = {1.0, 1.0, -0.5};
  EXPECT_NEAR(clampCommand(c, limits, s).speed_units_s[1], 100.0 * 20.0 / 90.0, 1e-9);
}

TEST(SafetyClamp, NoTipVelocityWithinTheSensitivityBoundsExceedsTheLimitAfterClamping) {
  // Random tip-velocity directions per axis; the sensitivity states their true lengths and the
  // true |cos| between them. Whatever the command, the tip velocity Σ v_i·g_i of each phase of
  // the clamped command must stay within the limit.
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  std::mt19937 rng(23);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> len(0.01, 5.0), speed(-500.0, 500.0);
  std::uniform_int_distribution<int> ph(-1, 1);
  for (int k = 0; k < 5000; ++k) {
    std::array<Eigen::Vector3d, 3> g;
    TipSensitivity s;
    for (int i = 0; i < 3; ++i) {
      g[static_cast<std::size_t>(i)] = Eigen::Vector3d(gauss(rng), gauss(rng), gauss(rng)).normalized() * len(rng);
      s.per_unit[static_cast<std::size_t>(i)] = g[static_cast<std::size_t>(i)].norm();
    }
    const std::array<std::pair<int, int>, 3> pairs{{{0, 1}, {0, 2}, {1, 2}}};
    for (std::size_t p = 0; p < 3; ++p) {
      const auto& a = g[static_cast<std::size_t>(pairs[p].first)];
      const auto& b = g[static_cast<std::size_t>(pairs[p].second)];
      s.coupling[p] = std::abs(a.dot(b)) / (a.norm() * b.norm());
    }
    const MotionCommand c = moveTo({100.0, 0.0, 0.0}, {speed(rng), speed(rng), speed(rng)}, {ph(rng), ph(rng), ph(rng)});
    const MotionCommand out = clampCommand(c, limits, s);
    for (int phase = 0; phase <= 1; ++phase) {
      // The worst signs: each axis may run either way.
      for (int signs = 0; signs < 8; ++signs) {
        Eigen::Vector3d v = Eigen::Vector3d::Zero();
        for (int i = 0; i < 3; ++i) {
          if (out.phase[static_cast<std::size_t>(i)] != phase) continue;
          const double sign = (signs >> i) & 1 ? -1.0 : 1.0;
          v += sign * out.speed_units_s[static_cast<std::size_t>(i)] * g[static_cast<std::size_t>(i)];
        }
        ASSERT_LE(v.norm(), 20.0 * (1.0 + 1e-9)) << k;
      }
    }
  }
}

TEST(SafetyClamp, ANonFiniteSensitivityRejectsTheMove) {
  const auto limits = SafetyLimits::fromRobot(navtest::thesisRobot(), 20.0, 60.0);
  const MotionCommand c = moveTo({50.0, 90.0, 10.0}, {10.0, 10.0, 10.0}, {0, 1, 0});
  ClampReport rep;
  const TipSensitivity s{1.0, std::nan(""), 1.0};
  EXPECT_EQ(clampCommand(c, limits, s, &rep).kind, MotionCommand::Kind::None);
  EXPECT_TRUE(rep.rejected);
  EXPECT_FALSE(commandWithinLimits(c, limits, s));
}
