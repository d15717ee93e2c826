// Specification of the VXM driver: start-up, homing with switch verification, moves with a
// computed completion deadline, kill on stop and on timeout, and the limit defence that no
// sequence of commands may get past.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <random>
#include <regex>
#include <thread>

#include "cathnav/devices/vxm_driver.hpp"
#include "devices/fake_line.hpp"
#include "devices/scripted_vxm.hpp"

using namespace cathnav;
using namespace cathnav::devices;
using cathnav::devices::testing::FakeLine;
using cathnav::devices::testing::ScriptedVxm;
using model::Axis;

namespace {

model::RobotParams thesisRobot() {
  model::RobotParams r;
  auto& travel = r.axis(Axis::Travel);
  travel = {0, 1, 400.0, 10.16, 0.0, 254.0, 25.4, 2, 1600.0, false};  // 0.0254 mm/step, 1000 sps
  auto& twist = r.axis(Axis::Twist);
  twist = {0, 2, 400.0, 20.0, -540.0, 540.0, 100.0, 2, 1600.0, false};  // 18:1, 0.05°/step, 2000 sps
  auto& knob = r.axis(Axis::Knob);
  knob = {1, 3, 400.0, 4.0, -45.0, 45.0, 20.0, 2, 1600.0, false};  // 90:1, 0.01°/step, 2000 sps
  r.vxm_baud = 9600;
  return r;
}

class VxmDriverTest : public ::testing::Test {
 protected:
  VxmDriverTest() {
    config.robot = thesisRobot();
    // Handle 0 of the slide is its − limit switch: the software range starts 100 steps above
    // it so that normal moves never run onto the switch (docs/devices.md).
    config.robot.axis(Axis::Travel).min_units = 2.54;
    // Travel: limit switches a little outside the software range (physical steps from the
    // power-up position). Rotaries: one home switch each, somewhere within a table turn.
    vxm.motors[1].minus_switch = -400;
    vxm.motors[1].plus_switch = 10400;
    vxm.motors[2].rotary_home = true;
    vxm.motors[2].home_switch = -1500;
    vxm.motors[3].rotary_home = true;
    vxm.motors[3].home_switch = -700;
  }

  std::unique_ptr<VxmDriver> makeDriver() {
    auto opener = [this](unsigned baud) -> std::unique_ptr<ByteChannel> {
      auto l = std::make_unique<FakeLine>(clock, [this](FakeLine&, std::string_view b) { vxm.onWrite(b); }, baud);
      line = l.get();
      vxm.attach(*l, clock);
      return l;
    };
    return std::make_unique<VxmDriver>(config, opener, clock);
  }

  /// Configured, active, homed on every axis and moved to handle 0; the host's written
  /// bytes cleared.
  std::unique_ptr<VxmDriver> readyDriver() {
    auto d = makeDriver();
    d->configure();
    d->activate();
    for (Axis a : model::kAllAxes) {
      const MoveReport r = d->home(a);
      EXPECT_EQ(r.outcome, MoveOutcome::Completed) << r.message;
    }
    EXPECT_EQ(d->moveTo({2.54, 0.0, 0.0}).outcome, MoveOutcome::Completed);
    line->writes.clear();
    line->written.clear();
    vxm.programs.clear();
    return d;
  }

  VirtualClock clock{50.0};
  ScriptedVxm vxm;
  VxmDriverConfig config;
  FakeLine* line = nullptr;
};

/// Every absolute target in the programs the host sent, per motor.
std::vector<std::pair<int, long>> absoluteTargets(const std::vector<std::string>& programs) {
  std::vector<std::pair<int, long>> out;
  const std::regex ia("IA([1-4])M(-?[0-9]+)");
  for (const auto& p : programs) {
    for (auto it = std::sregex_iterator(p.begin(), p.end(), ia); it != std::sregex_iterator(); ++it) {
      if ((*it)[2] == "-0") continue;
      out.emplace_back(std::stoi((*it)[1]), std::stol((*it)[2]));
    }
  }
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Start-up
// ---------------------------------------------------------------------------------------

TEST_F(VxmDriverTest, ConfigureGoesOnlineChecksReadyClearsAndReadsEveryAxis) {
  vxm.motors[1].phys = 120;
  vxm.motors[3].phys = -7;
  auto d = makeDriver();
  d->configure();
  EXPECT_EQ(d->state(), DeviceState::Inactive);
  EXPECT_EQ(line->writes, (std::vector<std::string>{"F", "V", "C", "X", "Y", "Z"}));
  EXPECT_EQ(d->registerSteps(Axis::Travel), 120);
  EXPECT_EQ(d->registerSteps(Axis::Knob), -7);
  EXPECT_NEAR(d->commandedPosition().travel_mm, 120 * 0.0254, 1e-12);
  EXPECT_NEAR(d->commandedPosition().knob_deg, -0.07, 1e-12);
  EXPECT_FALSE(d->homed(Axis::Travel));
}

TEST_F(VxmDriverTest, ProgramLeftRunningFromAnEarlierSessionIsKilledFirst) {
  vxm.busy_at_start = true;
  auto d = makeDriver();
  d->configure();
  EXPECT_EQ(line->writes, (std::vector<std::string>{"F", "V", "K", "V", "C", "X", "Y", "Z"}));
}

TEST_F(VxmDriverTest, MissingSlaveIsAClearStartUpError) {
  vxm.slave_present = false;
  auto d = makeDriver();
  EXPECT_THROW(d->configure(), VxmDeviceError);
  EXPECT_EQ(d->state(), DeviceState::Error);
  EXPECT_NE(d->errorReason().find("no slave VXM"), std::string::npos) << d->errorReason();
}

TEST_F(VxmDriverTest, SilentControllerFailsStartUpAfterBoundedRetries) {
  vxm.silent = true;
  const double t0 = clock.now_s();
  auto d = makeDriver();
  EXPECT_THROW(d->configure(), VxmDeviceError);
  EXPECT_NEAR(clock.now_s() - t0, 3 * config.query_timeout_s, 1e-6);
  EXPECT_NE(d->errorReason().find("did not answer V"), std::string::npos);
}

TEST_F(VxmDriverTest, MotionIsRefusedUntilActiveAndOnEachAxisUntilHomed) {
  auto d = makeDriver();
  d->configure();
  EXPECT_THROW(d->moveAxisTo(Axis::Twist, 10.0), DeviceStateError);
  EXPECT_THROW(d->home(Axis::Twist), DeviceStateError);
  d->activate();
  const std::size_t writes = line->writes.size();
  EXPECT_THROW(d->moveAxisTo(Axis::Twist, 10.0), VxmCommandRefused);
  EXPECT_EQ(line->writes.size(), writes);
}

// ---------------------------------------------------------------------------------------
// Homing
// ---------------------------------------------------------------------------------------

TEST_F(VxmDriverTest, HomingSeeksTheSwitchVerifiesItZeroesAtTheEdgeAndBacksOff) {
  vxm.motors[1].phys = 5000;
  auto d = makeDriver();
  d->configure();
  d->activate();
  line->writes.clear();
  const MoveReport r = d->home(Axis::Travel);
  ASSERT_EQ(r.outcome, MoveOutcome::Completed) << r.message;
  EXPECT_EQ(line->writes, (std::vector<std::string>{"?", "C,S1M600,A1M2,I1M-0,R", "?", "C,S1M600,A1M2,IA1M-0,I1M200,R", "?", "X"}));
  EXPECT_TRUE(d->homed(Axis::Travel));
  EXPECT_EQ(d->registerSteps(Axis::Travel), 200);  // handle 0 is the switch edge
  EXPECT_NEAR(d->commandedPosition().travel_mm, 200 * 0.0254, 1e-12);
  EXPECT_EQ(vxm.motors[1].phys, -200);  // 200 steps off the − switch at −400
  EXPECT_EQ(vxm.motors[1].reg(), 200);
}

TEST_F(VxmDriverTest, HomingTowardPlusUsesThePlusSwitchAndBacksOffNegative) {
  config.homing[static_cast<int>(Axis::Travel)].direction = HomingDirection::TowardPlus;
  config.robot.axis(Axis::Travel).min_units = -254.0;  // handle 0 at the + switch
  config.robot.axis(Axis::Travel).max_units = 0.0;
  auto d = makeDriver();
  d->configure();
  d->activate();
  line->writes.clear();
  ASSERT_EQ(d->home(Axis::Travel).outcome, MoveOutcome::Completed);
  EXPECT_EQ(line->writes[1], "C,S1M600,A1M2,I1M0,R");
  EXPECT_EQ(line->writes[3], "C,S1M600,A1M2,IA1M-0,I1M-200,R");
  EXPECT_EQ(vxm.motors[1].phys, 10200);
  EXPECT_EQ(d->registerSteps(Axis::Travel), -200);
}

TEST_F(VxmDriverTest, HomingThatStartsOnTheSwitchLeavesItFirstSoTheEdgeIsApproachedFromOneSide) {
  vxm.motors[3].phys = -750;  // inside the knob's zero-reference zone (±100 around −700)
  auto d = makeDriver();
  d->configure();
  d->activate();
  line->writes.clear();
  ASSERT_EQ(d->home(Axis::Knob).outcome, MoveOutcome::Completed);
  EXPECT_EQ(line->writes[0], "?");
  EXPECT_EQ(line->writes[1], "C,S3M600,A3M2,I3M400,R");
  EXPECT_EQ(line->writes[3], "C,S3M600,A3M2,I3M-0,R");
  EXPECT_EQ(d->registerSteps(Axis::Knob), 200);
}

TEST_F(VxmDriverTest, SwitchThatNeverTripsEndsHomingAtTheDeadlineWithKillAndError) {
  vxm.motors[2].switch_wired = false;
  auto d = makeDriver();  // (the twist's home switch is not connected)
  d->configure();
  d->activate();
  const double t0 = clock.now_s();
  const MoveReport r = d->home(Axis::Twist);
  EXPECT_EQ(r.outcome, MoveOutcome::TimedOut);
  EXPECT_EQ(line->writes.back(), "K");
  EXPECT_EQ(d->state(), DeviceState::Error);
  EXPECT_FALSE(d->homed(Axis::Twist));
  // R10: search range / speed (+ ramps) × factor + 2 s. Twist: 1080° = 21600 steps (+200) at 600 sps.
  const double search = vxm::trapezoidMoveTime_s(21600 + 200, 600, 2);
  EXPECT_NEAR(clock.now_s() - t0, search * config.completion_factor + config.homing_margin_s + 0.001, 0.02);
  EXPECT_GT(search, 36.0);
}

TEST_F(VxmDriverTest, SeekThatEndsWithTheSwitchReleasedIsAHomingFault) {
  vxm.motors[3].switch_in_query = false;
  auto d = makeDriver();
  d->configure();
  d->activate();
  try {
    d->home(Axis::Knob);
    FAIL() << "a seek that does not end on the switch must not count as homed";
  } catch (const VxmDeviceError& e) {
    EXPECT_NE(std::string(e.what()).find("reads released"), std::string::npos) << e.what();
  }
  EXPECT_EQ(d->state(), DeviceState::Error);
  EXPECT_FALSE(d->homed(Axis::Knob));
}

// ---------------------------------------------------------------------------------------
// Moves
// ---------------------------------------------------------------------------------------

TEST_F(VxmDriverTest, ThreeAxisMovePairsTheSlaveAxisWithTheLongerMasterMove) {
  auto d = readyDriver();
  const MoveReport r = d->moveTo({27.94, 10.0, -4.5});  // by 1000, 200, −450 steps
  ASSERT_EQ(r.outcome, MoveOutcome::Completed) << r.message;
  EXPECT_EQ(r.program, "C,S1M1000,A1M2,S2M2000,A2M2,S3M2000,A3M2,(IA3M-450,IA1M1100,),IA2M200,R");
  const double t_travel = vxm::trapezoidMoveTime_s(1000, 1000, 2);
  const double t_twist = vxm::trapezoidMoveTime_s(200, 2000, 2);
  const double t_knob = vxm::trapezoidMoveTime_s(450, 2000, 2);
  EXPECT_NEAR(r.expected_s, std::max(t_travel, t_knob) + t_twist, 1e-12);
  EXPECT_NEAR(r.deadline_s, r.expected_s * 1.25 + 0.5 + r.program.size() * 10.0 / 9600.0, 1e-12);
  EXPECT_NEAR(r.position.travel_mm, 27.94, 1e-12);
  EXPECT_NEAR(r.position.twist_deg, 10.0, 1e-12);
  EXPECT_NEAR(r.position.knob_deg, -4.5, 1e-12);
  EXPECT_EQ(vxm.motors[1].reg(), 1100);
  EXPECT_EQ(vxm.motors[3].reg(), -450);
}

TEST_F(VxmDriverTest, PerAxisSpeedsSlowTheProgramAndNeverExceedTheConfiguredMaximum) {
  auto d = readyDriver();
  // Twist at 25°/s = 500 steps/s; travel asked for 1000 mm/s gets its 25.4 mm/s maximum.
  const MoveReport r = d->moveTo({27.94, 10.0, 0.0}, {1000.0, 25.0, 0.0});
  ASSERT_EQ(r.outcome, MoveOutcome::Completed) << r.message;
  EXPECT_EQ(r.program, "C,S1M1000,A1M2,S2M500,A2M2,IA1M1100,IA2M200,R");
  EXPECT_NEAR(r.expected_s, vxm::trapezoidMoveTime_s(1000, 1000, 2) + vxm::trapezoidMoveTime_s(200, 500, 2), 1e-12);
  // The override lasts one call: the next move is at the configured speeds again.
  const MoveReport next = d->moveTo({2.54, 0.0, 0.0});
  EXPECT_EQ(next.program, "C,S1M1000,A1M2,S2M2000,A2M2,IA1M100,IA2M0,R");
}

TEST_F(VxmDriverTest, AxesAlreadyAtTheirTargetAreLeftOutAndANullMoveSendsNothing) {
  auto d = readyDriver();
  const MoveReport r = d->moveTo({2.54, 5.0, 0.0});
  EXPECT_EQ(r.program, "C,S2M2000,A2M2,IA2M100,R");
  const std::size_t writes = line->writes.size();
  const MoveReport again = d->moveTo({2.54, 5.0, 0.0});
  EXPECT_EQ(again.outcome, MoveOutcome::Completed);
  EXPECT_TRUE(again.program.empty());
  EXPECT_EQ(line->writes.size(), writes);
}

TEST_F(VxmDriverTest, FrozenControllerIsKilledAtTheComputedDeadlineAndTheDriverFaults) {
  auto d = readyDriver();
  vxm.frozen = true;
  const double t0 = clock.now_s();
  const MoveReport r = d->moveAxisTo(Axis::Travel, 53.34);  // by 2000 steps at 1000 sps
  EXPECT_EQ(r.outcome, MoveOutcome::TimedOut);
  const double expected = vxm::trapezoidMoveTime_s(2000, 1000, 2);
  EXPECT_NEAR(r.expected_s, expected, 1e-12);
  // Killed when the deadline passed (within one stop-check slice), not before.
  const double killed_at = t0 + r.deadline_s;
  EXPECT_GE(clock.now_s(), killed_at);
  EXPECT_LE(clock.now_s(), killed_at + config.stop_check_interval_s + 0.05);
  EXPECT_NE(std::find(line->writes.begin(), line->writes.end(), "K"), line->writes.end());
  EXPECT_EQ(d->state(), DeviceState::Error);
  EXPECT_NE(d->errorReason().find("did not report the end of the move"), std::string::npos);
  EXPECT_THROW(d->moveAxisTo(Axis::Travel, 0.0), DeviceStateError);
}

TEST_F(VxmDriverTest, StopFromAnotherThreadKillsTheRunningProgramAndReadsPositionsBack) {
  auto d = readyDriver();
  vxm.frozen = true;  // would run until the deadline if nobody stopped it
  int reads = 0;
  line->on_read = [&] {
    if (++reads == 5) {
      std::thread operator_thread([&] { d->requestStop(); });
      operator_thread.join();
    }
  };
  const double t0 = clock.now_s();
  const MoveReport r = d->moveAxisTo(Axis::Twist, 100.0);
  line->on_read = nullptr;
  EXPECT_EQ(r.outcome, MoveOutcome::Stopped);
  EXPECT_LT(clock.now_s() - t0, 0.2);  // well inside the move's 1 s+
  const auto k = std::find(line->writes.begin(), line->writes.end(), "K");
  ASSERT_NE(k, line->writes.end());
  EXPECT_EQ(*(k + 1), "X");  // positions re-read after the kill
  EXPECT_EQ(d->state(), DeviceState::Active);
  EXPECT_EQ(d->registerSteps(Axis::Twist), vxm.motors[2].reg());
  // The stop is latched: nothing moves until it is cleared.
  const std::size_t writes = line->writes.size();
  EXPECT_EQ(d->moveAxisTo(Axis::Twist, 0.0).outcome, MoveOutcome::Stopped);
  EXPECT_EQ(line->writes.size(), writes);
  d->clearStop();
  vxm.frozen = false;
  EXPECT_EQ(d->moveAxisTo(Axis::Twist, 0.0).outcome, MoveOutcome::Completed);
}

TEST_F(VxmDriverTest, AStopInputWhileTheProgramIsOnTheWire_TheProgramThatStartsAnywayIsKilled) {
  // R17 with a race: the Stop input goes active while the program is still being sent. The
  // host hears 'S' before the controller has read the program's R, and the program then runs.
  auto d = readyDriver();
  vxm.stop_input_before_next_run = true;
  std::string what;
  try {
    d->moveAxisTo(Axis::Twist, 100.0);
  } catch (const VxmDeviceError& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("Stop input"), std::string::npos) << what;
  EXPECT_EQ(d->state(), DeviceState::Error);
  ASSERT_EQ(vxm.programs.size(), 1u);
  const auto k = std::find(line->writes.begin(), line->writes.end(), "K");
  ASSERT_NE(k, line->writes.end()) << "the program that started after the stop was left running";
  EXPECT_LT(vxm.running_until_s, 0.0);  // the kill ended the run (the scripted VXM clears it on K)
}

TEST_F(VxmDriverTest, LimitTrippedDuringANormalMoveIsReportedAndFaultsTheDriver) {
  auto d = readyDriver();
  vxm.motors[1].plus_switch = vxm.motors[1].phys + 500;  // a switch where none should be
  const MoveReport r = d->moveAxisTo(Axis::Travel, 27.94);
  EXPECT_EQ(r.outcome, MoveOutcome::LimitTripped);
  EXPECT_EQ(d->registerSteps(Axis::Travel), 600);  // read back, not assumed
  EXPECT_EQ(d->state(), DeviceState::Error);
}

// ---------------------------------------------------------------------------------------
// The limit defence
// ---------------------------------------------------------------------------------------

TEST_F(VxmDriverTest, TargetsAtTheLimitsPassAndJustBeyondAreRefusedWithAClearMessage) {
  auto d = readyDriver();
  EXPECT_EQ(d->moveAxisTo(Axis::Twist, 540.0).outcome, MoveOutcome::Completed);
  EXPECT_EQ(d->moveAxisTo(Axis::Twist, -540.0).outcome, MoveOutcome::Completed);
  EXPECT_EQ(d->moveAxisTo(Axis::Knob, 45.0).outcome, MoveOutcome::Completed);
  EXPECT_EQ(d->moveAxisTo(Axis::Travel, 254.0).outcome, MoveOutcome::Completed);
  const std::size_t writes = line->writes.size();
  try {
    d->moveAxisTo(Axis::Twist, 540.001);
    FAIL();
  } catch (const VxmCommandRefused& e) {
    EXPECT_STREQ(e.what(), "VXM refused: twist target 540.001 deg is outside [-540, 540] deg");
  }
  EXPECT_THROW(d->moveAxisTo(Axis::Twist, -540.001), VxmCommandRefused);
  EXPECT_THROW(d->moveAxisTo(Axis::Knob, 45.0001), VxmCommandRefused);
  EXPECT_THROW(d->moveAxisTo(Axis::Knob, -45.0001), VxmCommandRefused);
  EXPECT_THROW(d->moveAxisTo(Axis::Travel, 254.0001), VxmCommandRefused);
  EXPECT_THROW(d->moveAxisTo(Axis::Travel, 2.5399), VxmCommandRefused);
  EXPECT_EQ(line->writes.size(), writes);  // not one byte for a refused command
  EXPECT_EQ(d->state(), DeviceState::Active);  // a refusal is not a device fault
}

TEST_F(VxmDriverTest, HugeInfiniteAndNanTargetsAreRefusedWithoutTouchingTheLine) {
  auto d = readyDriver();
  const double nasty[] = {1e300, -1e300, DBL_MAX, -DBL_MAX, std::numeric_limits<double>::infinity(),
                          -std::numeric_limits<double>::infinity(), std::numeric_limits<double>::quiet_NaN(),
                          9.3e18, -9.3e18, 1e7};
  for (double v : nasty) {
    for (Axis a : model::kAllAxes) {
      EXPECT_THROW(d->moveAxisTo(a, v), VxmCommandRefused) << model::axisName(a) << " " << v;
      model::HandlePosition delta;
      model::setHandleValue(delta, a, v);
      EXPECT_THROW(d->moveBy(delta), VxmCommandRefused) << model::axisName(a) << " by " << v;
    }
  }
  EXPECT_TRUE(line->writes.empty());
}

TEST_F(VxmDriverTest, RelativeStepsAccumulatingPastTheLimitAreRefusedAtTheStepThatWouldCrossIt) {
  auto d = readyDriver();
  for (int i = 1; i <= 5; ++i) {
    ASSERT_EQ(d->moveBy({0.0, 100.0, 0.0}).outcome, MoveOutcome::Completed) << i;
  }
  EXPECT_NEAR(d->commandedPosition().twist_deg, 500.0, 1e-9);
  EXPECT_THROW(d->moveBy({0.0, 100.0, 0.0}), VxmCommandRefused);
  EXPECT_EQ(d->moveBy({0.0, 40.0, 0.0}).outcome, MoveOutcome::Completed);
  EXPECT_THROW(d->moveBy({0.0, 0.05, 0.0}), VxmCommandRefused);  // one step beyond 540°
  // Many tiny steps cannot creep past either.
  for (int i = 0; i < 2000; ++i) {
    try {
      d->moveBy({0.0, 0.0, 0.05});
    } catch (const VxmCommandRefused&) {
    }
  }
  EXPECT_NEAR(d->commandedPosition().knob_deg, 45.0, 1e-9);
  EXPECT_EQ(vxm.motors[3].reg(), 4500);
}

TEST_F(VxmDriverTest, OneBadAxisRefusesTheWholeSimultaneousMove) {
  auto d = readyDriver();
  EXPECT_THROW(d->moveTo({100.0, 20.0, 46.0}), VxmCommandRefused);
  EXPECT_THROW(d->moveTo({100.0, std::nan(""), 10.0}), VxmCommandRefused);
  EXPECT_THROW(d->moveBy({300.0, 1.0, 1.0}), VxmCommandRefused);
  EXPECT_TRUE(line->writes.empty());
  EXPECT_NEAR(d->commandedPosition().travel_mm, 2.54, 1e-12);
}

TEST_F(VxmDriverTest, RoundingToWholeStepsNeverStepsOverALimit) {
  config.robot.axis(Axis::Knob).units_per_rev = 7.0;  // 0.0175°/step: limits are not on the grid
  config.robot.axis(Axis::Knob).max_units = 44.99;
  config.robot.axis(Axis::Knob).min_units = -44.99;
  auto d = readyDriver();
  ASSERT_EQ(d->moveAxisTo(Axis::Knob, 44.99).outcome, MoveOutcome::Completed);
  EXPECT_EQ(d->registerSteps(Axis::Knob), 2570);  // 2571 would be 44.9925°
  EXPECT_LE(d->commandedPosition().knob_deg, 44.99);
  ASSERT_EQ(d->moveAxisTo(Axis::Knob, -44.99).outcome, MoveOutcome::Completed);
  EXPECT_EQ(d->registerSteps(Axis::Knob), -2570);
}

TEST_F(VxmDriverTest, InvertedAxisIsLimitedInHandleUnitsNotMotorSteps) {
  config.robot.axis(Axis::Twist).sign_inverted = true;
  config.robot.axis(Axis::Twist).min_units = -100.0;
  config.robot.axis(Axis::Twist).max_units = 300.0;
  auto d = readyDriver();
  ASSERT_EQ(d->moveAxisTo(Axis::Twist, 300.0).outcome, MoveOutcome::Completed);
  EXPECT_EQ(d->registerSteps(Axis::Twist), -6000);
  EXPECT_THROW(d->moveAxisTo(Axis::Twist, -100.05), VxmCommandRefused);
  EXPECT_THROW(d->moveAxisTo(Axis::Twist, 300.05), VxmCommandRefused);
}

TEST_F(VxmDriverTest, RandomCommandStormNeverProducesATargetBeyondTheLimits) {
  auto d = readyDriver();
  std::mt19937 rng(20240611);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 3);
  const double scale[] = {1.0, 100.0, 1000.0, 1e6};
  int refused = 0;
  for (int i = 0; i < 3000; ++i) {
    model::HandlePosition v{unit(rng) * scale[kind(rng)], unit(rng) * scale[kind(rng)], unit(rng) * scale[kind(rng)]};
    try {
      if (i % 2) {
        d->moveTo({125.0 + v.travel_mm, v.twist_deg, v.knob_deg});
      } else {
        d->moveBy(v);
      }
    } catch (const VxmCommandRefused&) {
      ++refused;
    }
    ASSERT_EQ(d->state(), DeviceState::Active);
    ASSERT_TRUE(config.robot.withinLimits(d->commandedPosition())) << i;
  }
  EXPECT_GT(refused, 100);
  EXPECT_LT(refused, 2900);
  for (const auto& [motor, target] : absoluteTargets(vxm.programs)) {
    const long bound = motor == 1 ? 10000 : motor == 2 ? 10800 : 4500;
    EXPECT_GE(target, motor == 1 ? 100 : -bound);
    EXPECT_LE(target, bound);
  }
  for (int m = 1; m <= 3; ++m) {
    const long bound = m == 1 ? 10000 : m == 2 ? 10800 : 4500;
    EXPECT_LE(std::labs(static_cast<long>(vxm.motors[static_cast<std::size_t>(m)].reg())), bound);
  }
}

TEST(VxmDriverConfig, LimitsWiderThanTheHardwareOrImpossibleMotorsAreRejected) {
  VxmDriverConfig c;
  c.robot = thesisRobot();
  EXPECT_NO_THROW(c.validate());
  auto wide_twist = c;
  wide_twist.robot.axis(Axis::Twist).max_units = 541.0;
  EXPECT_THROW(wide_twist.validate(), std::invalid_argument);
  auto wide_knob = c;
  wide_knob.robot.axis(Axis::Knob).min_units = -46.0;
  EXPECT_THROW(wide_knob.validate(), std::invalid_argument);
  auto slave_on_master = c;
  slave_on_master.robot.axis(Axis::Knob).vxm_unit = 0;
  EXPECT_THROW(slave_on_master.validate(), std::invalid_argument);
  auto shared_motor = c;
  shared_motor.robot.axis(Axis::Twist).vxm_motor = 1;
  EXPECT_THROW(shared_motor.validate(), std::invalid_argument);
  auto too_fast = c;
  too_fast.robot.axis(Axis::Travel).max_speed_units_s = 304.8;  // stage maximum: 12000 steps/s
  EXPECT_THROW(too_fast.validate(), std::invalid_argument);
  auto nan_limit = c;
  nan_limit.robot.axis(Axis::Travel).max_units = std::nan("");
  EXPECT_THROW(nan_limit.validate(), std::invalid_argument);
  auto bad_baud = c;
  bad_baud.robot.vxm_baud = 115200;
  EXPECT_THROW(bad_baud.validate(), std::invalid_argument);
}
