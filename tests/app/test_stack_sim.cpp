// The application threads wired together over the in-process simulated devices, in real time:
// start-up, STOP, the tracker watchdog, sensor loss, the VXM completion watchdog, repeated
// device errors, the following-error and tip cross-checks, tracking quality. Every wait is
// bounded; the assertions are on states, messages and on times the devices recorded.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <utility>

#include "app_test_support.hpp"
#include "cathnav/app/navigation_stack.hpp"
#include "cathnav/app/sim_devices.hpp"
#include "cathnav/session/reader.hpp"
#include "cathnav/session/recorder.hpp"

#include <filesystem>
#include <unistd.h>

using namespace cathnav;
using namespace cathnav::app;
using namespace cathnav::app::testing;
using ::testing::HasSubstr;

namespace {

const model::HandlePosition kStart{127.0, 0.0, 14.0};

struct SimStack {
  explicit SimStack(double shuttle_travel_mm = 40.0, control::NavMode mode = control::NavMode::Motorized,
                    bool with_encoders = true, session::SessionRecorder* recorder = nullptr,
                    double tracker_rate_hz = 40.0)
      : cfg(shippedConfig()),
        robot(cfg.robot, clock, SimRobotOptions{kStart}),
        encoders(robot, clock),
        tracker(source, clock, SimTrackerOptions{tracker_rate_hz}),
        core(kStart, model::HandlePosition{kStart.travel_mm + shuttle_travel_mm, kStart.twist_deg, kStart.knob_deg}, mode) {
    StackOptions o = StackOptions::fromConfig(cfg);
    o.vxm.robot = cfg.robot;
    stack = std::make_unique<NavigationStack>(tracker, robot, with_encoders ? &encoders : nullptr, core, clock, o, recorder);
    stack->start();
  }
  ~SimStack() { stack->shutdown(); }

  AppSnapshot snap() const { return stack->snapshot(50); }
  bool ready() const {
    const auto s = snap();
    return s.robot.homed && s.robot.device == devices::DeviceState::Active && s.control.frames_processed > 4 &&
           s.control.safety == SafetyState::Normal;
  }
  void engage() {
    NavRequest r;
    r.kind = NavRequest::Kind::MotorizedGoal;
    stack->submit(r);
  }
  bool moving() const { return snap().robot.activity == RobotActivity::Moving; }
  bool idle() const { return snap().robot.activity == RobotActivity::Idle; }
  bool logHas(EventCode code) const {
    for (const auto& e : stack->log().since(0)) {
      if (e.code == code) return true;
    }
    return false;
  }
  std::string logText() const {
    std::string out;
    for (const auto& e : stack->log().since(0)) out += std::string(eventCodeName(e.code)) + ": " + e.message + "\n";
    return out;
  }
  std::uint64_t cycles() const { return snap().control.cycles; }
  /// Waits until the control thread has run `n` more cycles (bounded).
  bool waitCycles(std::uint64_t n) const {
    const auto c0 = cycles();
    return waitUntil([&] { return cycles() >= c0 + n; }, 5.0);
  }

  SteadyClock clock;
  config::AppConfig cfg;
  ScriptedSource source;
  SimRobot robot;
  SimEncoders encoders;
  SimTracker tracker;
  ShuttleCore core;
  std::unique_ptr<NavigationStack> stack;
};

}  // namespace

TEST(StackSim, StartUp_BothDevicesBecomeActive_TheRobotIsHomed_FramesFlowAt40Hz) {
  SimStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  const auto a = s.snap();
  EXPECT_EQ(a.tracker.device, devices::DeviceState::Active);
  EXPECT_FALSE(a.tracker.down);
  EXPECT_EQ(a.robot.homing_count, 1u);
  EXPECT_TRUE(s.logHas(EventCode::HomingDone));
  // 20 frames (half a second at 40 Hz): none may be missed by the control thread, and no
  // tracker frame number skipped. The development VM's host now and then does not run a CPU
  // for 50-100 ms (docs/performance.md, "Where the lost frames go"), which no code can hide, so
  // up to three windows are tried. A stack that drops frames fails all three.
  std::uint64_t missed = 0, gaps = 0;
  bool clean = false;
  for (int window = 0; window < 3 && !clean; ++window) {
    const auto b = s.snap();
    ASSERT_TRUE(waitUntil([&] { return s.snap().control.frames_processed >= b.control.frames_processed + 20; }, 3.0));
    const auto e = s.snap();
    missed = e.control.frames_missed - b.control.frames_missed;
    gaps = e.tracker.health.frame_number_gaps - b.tracker.health.frame_number_gaps;
    clean = missed == 0 && gaps == 0;
  }
  EXPECT_TRUE(clean) << "last window: " << missed << " frames missed, " << gaps << " frame numbers skipped";
}

TEST(StackSim, WhenStopIsPressedDuringAMove_TheKillGoesOutWithinOneControlCycleAndNothingMovesAfter) {
  SimStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.moving(); }, 2.0));
  const double t_stop = s.clock.now_s();
  s.stack->stop("test");
  ASSERT_TRUE(waitUntil([&] { return s.idle(); }, 1.0));
  const double kill = s.robot.lastKillTime_s();
  ASSERT_TRUE(std::isfinite(kill));
  EXPECT_LE(kill - t_stop, 0.025) << "STOP must take effect within one 25 ms control cycle";
  EXPECT_GE(kill, t_stop);
  const std::uint64_t moves = s.robot.movesStarted();
  ASSERT_TRUE(s.waitCycles(8));
  EXPECT_EQ(s.robot.movesStarted(), moves) << "no move may start while STOP is latched";
  const auto a = s.snap();
  EXPECT_EQ(a.control.safety, SafetyState::Stopped);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("STOP pressed (test)"));
  EXPECT_TRUE(a.robot.stop_latched);
  // Resume continues the task.
  s.stack->resume();
  ASSERT_TRUE(waitUntil([&] { return s.robot.movesStarted() > moves; }, 2.0)) << s.logText();
  EXPECT_EQ(s.snap().control.safety, SafetyState::Normal);
}

TEST(StackSim, WhenTrackerFramesStop_MotionHaltsWithinTheWatchdogPlusOneCycle_AndResumesInMotorizedMode) {
  SimStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.moving(); }, 2.0));
  s.tracker.setFrozen(true);
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Paused; }, 1.0)) << s.logText();
  ASSERT_TRUE(waitUntil([&] { return s.idle(); }, 1.0));
  const auto a = s.snap();
  const double last_fresh = a.frame.received_s;
  const double kill = s.robot.lastKillTime_s();
  ASSERT_TRUE(std::isfinite(kill));
  // Four frames (100 ms) without a fresh one, then at most one control cycle and the stop latency.
  EXPECT_LE(kill - last_fresh, 0.100 + 0.025 + s.robot.stopLatency_s() + 0.005);
  EXPECT_GE(kill - last_fresh, 0.100);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("no fresh tracker frame"));
  EXPECT_TRUE(s.logHas(EventCode::TrackerStale));
  // The stale pose reaches the navigator only as invalid.
  ASSERT_TRUE(s.waitCycles(2));
  for (const auto& sensor : s.core.lastFrame().sensors) EXPECT_FALSE(sensor.valid);
  // Fresh frames again: a motorized task continues by itself.
  const std::uint64_t moves = s.robot.movesStarted();
  s.tracker.setFrozen(false);
  ASSERT_TRUE(waitUntil([&] { return s.robot.movesStarted() > moves; }, 2.0)) << s.logText();
  EXPECT_EQ(s.snap().control.safety, SafetyState::Normal);
}

TEST(StackSim, WhenTheTipSensorIsMissingInAutomaticMode_MotionPausesAndNeedsAnExplicitResume) {
  SimStack s(40.0, control::NavMode::Automatic);
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.moving(); }, 2.0));
  const double t_missing = s.clock.now_s();
  s.source.edit(sim::SensorSlot::Tip, [](sim::SimulatedSensorReading& r) { r.missing = true; });
  ASSERT_TRUE(waitUntil([&] { return s.idle(); }, 1.0));
  const double kill = s.robot.lastKillTime_s();
  // The next frame (≤ 25 ms) carries MISSING; after 100 ms without the sensor the kill follows
  // within that cycle.
  EXPECT_LE(kill - t_missing, 0.025 + s.cfg.safety.sensor_lost_after_s + 0.025 + s.robot.stopLatency_s() + 0.005);
  EXPECT_GE(kill - t_missing, s.cfg.safety.sensor_lost_after_s);
  auto a = s.snap();
  EXPECT_EQ(a.control.safety, SafetyState::AwaitingResume);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("tip sensor MISSING"));
  s.source.edit(sim::SensorSlot::Tip, [](sim::SimulatedSensorReading& r) { r.missing = false; });
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety_reason.find("press Resume") != std::string::npos; }, 1.0))
      << s.snap().control.safety_reason;
  const std::uint64_t moves = s.robot.movesStarted();
  ASSERT_TRUE(s.waitCycles(8));
  EXPECT_EQ(s.robot.movesStarted(), moves) << "automatic navigation must not restart by itself";
  s.stack->resume();
  ASSERT_TRUE(waitUntil([&] { return s.robot.movesStarted() > moves; }, 2.0)) << s.logText();
}

TEST(StackSim, WhenTheVxmFreezes_TheMoveIsKilledAtItsDeadline_ItFaults_AndNeedsAckAndHoming) {
  SimStack s(5.0);
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.robot.setFrozen(true);
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Fault; }, 3.0)) << s.logText();
  auto a = s.snap();
  EXPECT_THAT(a.control.safety_reason, HasSubstr("VXM silent past the expected completion"));
  EXPECT_TRUE(s.logHas(EventCode::RobotCompletionTimeout));
  EXPECT_TRUE(s.logHas(EventCode::RobotReinitialized));  // first error: re-initialised
  ASSERT_TRUE(waitUntil([&] { return s.idle(); }, 1.0));
  EXPECT_FALSE(s.snap().robot.homed);
  // Motion is refused: new tasks are refused in Fault, and after the acknowledgement the
  // robot still needs homing.
  s.robot.setFrozen(false);
  const std::uint64_t moves = s.robot.movesStarted();
  s.engage();
  ASSERT_TRUE(s.waitCycles(4));
  EXPECT_EQ(s.robot.movesStarted(), moves);
  s.stack->acknowledgeFault();
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety != SafetyState::Fault; }, 1.0)) << s.logText();
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.snap().robot.commands_refused > a.robot.commands_refused; }, 2.0));
  EXPECT_THAT(s.snap().robot.last_error, HasSubstr("not homed"));
  EXPECT_EQ(s.robot.movesStarted(), moves);
  s.stack->home();
  ASSERT_TRUE(waitUntil([&] { return s.snap().robot.homed; }, 2.0)) << s.logText();
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.robot.movesStarted() > moves; }, 2.0)) << s.logText();
}

TEST(StackSim, WhenTheTrackerLineClosesForGood_ItStaysDownAfterOneReinitialisation_AndFaults) {
  SimStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.moving(); }, 2.0));
  s.tracker.setLineClosed(true);
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Fault; }, 2.0)) << s.logText();
  ASSERT_TRUE(waitUntil([&] { return s.idle(); }, 1.0));
  auto a = s.snap();
  EXPECT_TRUE(a.tracker.down);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("tracker down"));
  EXPECT_TRUE(s.logHas(EventCode::TrackerDown));
  // The acknowledgement is refused while the cause persists.
  s.stack->acknowledgeFault();
  ASSERT_TRUE(s.waitCycles(3));
  EXPECT_EQ(s.snap().control.safety, SafetyState::Fault);
  EXPECT_THAT(s.logText(), HasSubstr("acknowledgement refused: the tracker is still down"));
  // The operator reconnects and resets the tracker: frames again, then the ack is accepted.
  s.tracker.setLineClosed(false);
  s.stack->resetTracker();
  ASSERT_TRUE(waitUntil([&] { return s.snap().tracker.device == devices::DeviceState::Active && !s.snap().tracker.down; }, 2.0));
  s.stack->acknowledgeFault();
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Normal; }, 2.0)) << s.logText();
}

// R13. The configuration says 40 Hz; a tracker (or a starved loop) delivering 15 Hz keeps every
// frame fresh and under the 100 ms watchdog, yet the control cycles average 67 ms apart, more than
// twice the 25 ms the watchdogs are built on: that is a Fault, with the figures in its message.
TEST(StackSim, WhenControlCyclesAverageMoreThanTwiceTheFramePeriodApart_ItFaultsWithTheFigures) {
  SimStack s(40.0, control::NavMode::Motorized, true, nullptr, 15.0);
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Fault; }, 8.0)) << s.logText();
  const auto a = s.snap();
  EXPECT_EQ(a.control.fault_code, EventCode::ControlTimingFault);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("apart on average"));
  EXPECT_THAT(a.control.safety_reason, HasSubstr("limit 50 ms"));
  EXPECT_EQ(a.robot.activity, RobotActivity::Idle);
  // Nothing moves while it is latched.
  s.engage();
  ASSERT_TRUE(s.waitCycles(5));
  EXPECT_NE(s.snap().robot.activity, RobotActivity::Moving);
}

// Inside the limit: 30 Hz (33 ms apart, under 50 ms) runs for three windows without a timing fault.
TEST(StackSim, ControlCyclesSlowerThanNominalButUnderTwiceThePeriodDoNotFault) {
  SimStack s(40.0, control::NavMode::Motorized, true, nullptr, 30.0);
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  const auto f0 = s.snap().control.frames_processed;
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.frames_processed >= f0 + 120; }, 10.0));
  EXPECT_NE(s.snap().control.safety, SafetyState::Fault) << s.logText();
  EXPECT_FALSE(s.logHas(EventCode::ControlTimingFault));
}

TEST(StackSim, WhenAStageStalls_TheFollowingErrorFaultsNamingTheAxis) {
  SimStack s(20.0);
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.robot.setStalled(model::Axis::Travel, true);
  s.core.setOneWay(true);  // one move, then the robot stands still: the check compares at rest
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Fault; }, 3.0)) << s.logText();
  const auto a = s.snap();
  EXPECT_THAT(a.control.safety_reason, HasSubstr("following error on travel"));
  EXPECT_TRUE(s.logHas(EventCode::FollowingError));
  ASSERT_TRUE(waitUntil([&] { return !s.snap().robot.homed; }, 1.0));
}

TEST(StackSim, RmsAboveTheSlowThresholdSlowsAndAboveTheStopThresholdStops_SayingWhy) {
  SimStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.source.edit(sim::SensorSlot::Base, [](sim::SimulatedSensorReading& r) { r.rms_error = 0.7; });
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Slowed; }, 1.0));
  auto a = s.snap();
  EXPECT_DOUBLE_EQ(a.control.speed_scale, s.cfg.safety.slow_speed_fraction);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("base sensor RMS error 0.7 above the slow threshold 0.5"));
  s.source.edit(sim::SensorSlot::Base, [](sim::SimulatedSensorReading& r) { r.rms_error = 1.3; });
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::AwaitingResume; }, 1.0));
  EXPECT_THAT(s.snap().control.safety_reason, HasSubstr("stop threshold"));
  // Resume is refused while the quality is still poor.
  s.stack->resume();
  ASSERT_TRUE(s.waitCycles(3));
  EXPECT_THAT(s.logText(), HasSubstr("resume refused: tracking quality still too poor"));
  s.source.edit(sim::SensorSlot::Base, [](sim::SimulatedSensorReading& r) { r.rms_error = 0.05; });
  // Two cycles need not carry a frame with the new RMS (a late frame on a loaded host, the
  // sanitizer trees): Resume is pressed again until a good frame has been seen, for at most 1 s.
  ASSERT_TRUE(waitUntil(
      [&] {
        s.stack->resume();
        s.waitCycles(2);
        return s.snap().control.safety == SafetyState::Normal;
      },
      1.0))
      << s.logText();
}

TEST(StackSim, WhenTheTrackedTipLeavesTheModelPrediction_ItHoldsAtOnceThenFaults) {
  SimStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.core.setOneWay(true);
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.snap().robot.moves_completed >= 1 && s.idle(); }, 2.0));
  TipPair apart;
  apart.tracked_mm = Eigen::Vector3d(0, 0, 40);
  apart.predicted_mm = Eigen::Vector3d(0, 25, 40);  // 25 mm > the 20 mm bound
  // Each event is bracketed by the last poll that had not seen it and the poll that did, so a
  // late poll on a loaded machine cannot shorten or stretch the measured hold. The reason lists
  // every pause cause of the cycle: a stale-frame pause on a loaded machine comes first and the
  // disagreement joins it once fresh frames come.
  s.core.setTipPair(apart);
  const auto bracket = [&](const std::function<bool()>& seen, double timeout_s) -> std::optional<std::pair<double, double>> {
    double before = s.clock.now_s();
    const double end = before + timeout_s;
    while (s.clock.now_s() < end) {
      const double t = s.clock.now_s();
      if (seen()) return std::make_pair(before, s.clock.now_s());
      before = t;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return std::nullopt;
  };
  const auto hold = bracket([&] {
    const auto c = s.snap().control;
    return c.safety == SafetyState::Paused && c.safety_reason.find("25.0 mm apart") != std::string::npos;
  }, 2.0);
  ASSERT_TRUE(hold) << s.snap().control.safety_reason << "\n" << s.logText();
  const auto fault = bracket([&] { return s.snap().control.safety == SafetyState::Fault; }, 2.0);
  ASSERT_TRUE(fault) << s.logText();
  // hold began in [hold->first, hold->second]; the fault in [fault->first, fault->second].
  EXPECT_GE(fault->second - hold->first, s.cfg.safety.tip_disagreement_fault_s - 0.03);
  EXPECT_LE(fault->first - hold->second, s.cfg.safety.tip_disagreement_fault_s + 0.1);
  EXPECT_TRUE(s.logHas(EventCode::TipDisagreementFault));
}

TEST(StackSim, ARecordedSessionHoldsEveryPublishedFrameTheCommandsTheStopAndTheEvents) {
  const std::string path = (std::filesystem::temp_directory_path() / ("cathnav_app_record_" + std::to_string(getpid()) + ".sqlite")).string();
  std::filesystem::remove(path);
  session::SessionInfo info;
  info.software_version = "test";
  info.config_text = "schema_version = 1";
  std::uint64_t frames_published = 0;
  {
    session::SessionRecorder rec(path, info);
    {
      SimStack s(40.0, control::NavMode::Motorized, true, &rec);
      ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
      s.engage();
      ASSERT_TRUE(waitUntil([&] { return s.moving(); }, 2.0));
      s.stack->stop("test");
      ASSERT_TRUE(s.waitCycles(4));
      s.stack->shutdown();
      frames_published = s.snap().tracker.health.frames_published;
    }
    rec.close();
    EXPECT_EQ(rec.stats().overflowed, 0u);
  }
  session::SessionReader r(path);
  EXPECT_EQ(r.trackerFrames().size(), frames_published);
  bool stop_action = false, stop_event = false;
  for (const auto& u : r.userActions()) stop_action = stop_action || (u.action == "estop" && u.detail == "test");
  for (const auto& f : r.faults()) stop_event = stop_event || f.code == "operator.stop";
  EXPECT_TRUE(stop_action);
  EXPECT_TRUE(stop_event);
  EXPECT_GE(r.motionCommands().size(), 1u);
  bool robot_state_rows = false;
  for (const auto& p : r.stagePositions()) robot_state_rows = robot_state_rows || p.source == "robot_state";
  EXPECT_TRUE(robot_state_rows);
  std::filesystem::remove(path);
  std::filesystem::remove(path + "-wal");
  std::filesystem::remove(path + "-shm");
}

TEST(StackSim, StoppingTrackingStopsTheFramesAndPausesTheTask_StartingItAgainBringsThemBack) {
  SimStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 5.0)) << s.logText();
  s.engage();
  ASSERT_TRUE(waitUntil([&] { return s.snap().robot.moves_completed >= 1; }, 3.0)) << s.logText();

  s.stack->setTracking(false);
  ASSERT_TRUE(waitUntil([&] { return s.snap().tracker.stopped_by_operator; }, 1.0)) << s.logText();
  EXPECT_EQ(s.snap().tracker.device, devices::DeviceState::Inactive);  // TSTOP, set-up kept
  EXPECT_TRUE(s.logHas(EventCode::TrackerStopped));
  // Without frames the watchdog halts the task: nothing moves without tracking.
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Paused; }, 1.0)) << s.logText();
  EXPECT_THAT(s.snap().control.safety_reason, HasSubstr("no fresh tracker frame"));
  ASSERT_TRUE(waitUntil([&] { return s.idle(); }, 1.0));
  const auto published = s.snap().tracker.health.frames_published;
  const std::uint64_t moves = s.robot.movesStarted();
  ASSERT_TRUE(s.waitCycles(8));  // the control thread goes on; the tracker publishes nothing
  EXPECT_EQ(s.snap().tracker.health.frames_published, published);
  EXPECT_EQ(s.robot.movesStarted(), moves);
  EXPECT_TRUE(s.snap().tracker.stopped_by_operator);

  s.stack->setTracking(true);
  ASSERT_TRUE(waitUntil([&] {
    const auto a = s.snap();
    return !a.tracker.stopped_by_operator && a.tracker.device == devices::DeviceState::Active &&
           a.tracker.health.frames_published > published + 10;
  }, 2.0)) << s.logText();
  // Fresh frames clear the pause; the motorized task carries on by itself (an automatic one
  // would wait for Resume, issue 5).
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Normal; }, 1.0)) << s.logText();
  ASSERT_TRUE(waitUntil([&] { return s.robot.movesStarted() > moves; }, 3.0)) << s.logText();
}
