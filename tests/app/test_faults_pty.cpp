// One test per fault of issue 5, over the simulated cath lab's pseudo-terminals with the real
// drivers, in real time. Each asserts that the robot halted within its bound (the robot state
// leaves "moving" and the stages stand still), that the state and message are right, and that
// the stack neither crashes nor deadlocks (every wait is bounded; the stack shuts down cleanly).
//
// The faults that leave the lab usable (STOP, a sensor lost and back, the reference coil out of
// the volume and back, corrupt replies) share one running lab so that the suite stays short; the
// two that break a device (the Aurora's line, the VXM) get a lab each.
#include <iostream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "sanitizer_scale.hpp"

#include "pty_stack_support.hpp"

using namespace cathnav;
using namespace cathnav::app;
using namespace cathnav::app::testing;
using ::testing::HasSubstr;

namespace {

/// Bound on the time from a halt decision to a stopped robot state: the VXM thread notices the
/// stop latch within its check interval, K goes out, the '^' and the position read-back take a
/// few bytes at 9600 Bd each.
constexpr double kKillAndReadBack_s = 0.15;
constexpr double kCycle_s = 0.025;

bool startNavigating(PtyStack& s, const std::string& landmark, double timeout_s) {
  s.navigateTo(landmark);
  int load_resumes = 0;  // a stale-frame pause from a loaded machine, resumed as an operator would
  return waitUntil([&] {
    resumeAfterStaleFramePause(s, load_resumes);
    return s.snap().robot.activity == RobotActivity::Moving;
  }, timeout_s);
}

}  // namespace

// ---- faults that break a device ---------------------------------------------------------------

TEST(FaultsPty, WhenTheAuroraLineClosesMidNavigation_TheRobotHaltsWithinTheWatchdogAndTheTrackerFaults) {
  PtyStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 10.0)) << s.logText();
  ASSERT_TRUE(startNavigating(s, "high_ra", 15.0)) << s.logText();
  const double t_close = s.clock.now_s();
  s.lab.closeAuroraLine();
  const double t_idle = waitHalted(s, 2.0);
  ASSERT_TRUE(std::isfinite(t_idle)) << s.logText();
  // No fresh frame for 100 ms → pause (one cycle) → kill.
  EXPECT_LE(t_idle - t_close, s.cfg.tracker.stale_after_s + kCycle_s + kKillAndReadBack_s);
  EXPECT_TRUE(stagesStandStill(s, 0.1));
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Fault; }, 5.0)) << s.logText();
  const auto a = s.snap();
  EXPECT_TRUE(a.tracker.down);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("tracker down"));
  // The line error (EIO) comes first; the re-initialisation cannot reopen a hung-up line, so the
  // tracker stays down (whichever of the frame watchdog or the fault halted the robot first).
  EXPECT_TRUE(s.logHas(EventCode::TrackerLinkError));
  EXPECT_TRUE(s.logHas(EventCode::TrackerDown));
  // Nothing moves while in Fault.
  EXPECT_TRUE(stagesStandStill(s, 0.2));
}

TEST(FaultsPty, WhenTheVxmFreezes_TheMoveIsKilledAtItsDeadlineAndTheRobotFaultsUntilAckAndHoming) {
  PtyStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 10.0)) << s.logText();
  ASSERT_TRUE(startNavigating(s, "high_ra", 15.0)) << s.logText();
  s.lab.freezeVxm();
  // The move in progress (or the next one) never reports its end.
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Fault; }, 15.0)) << s.logText();
  const double t_fault = s.clock.now_s();
  const auto a = s.snap();
  if (a.control.safety_reason.find("VXM thread silent") != std::string::npos) {
    // The control thread's backstop (a margin later) caught the frozen VXM before the VXM
    // thread's own deadline did: the VXM thread itself was held up. Seen once in the TSan stage
    // of a clean-clone run; the kill still has to come within the bound below.
    EXPECT_TRUE(test_scale::kSanitizedBuild) << a.control.safety_reason;
  } else {
    EXPECT_THAT(a.control.safety_reason, HasSubstr("VXM silent past the expected completion"));
  }
  EXPECT_TRUE(s.logHas(EventCode::RobotCompletionTimeout));
  // The driver's own deadline (expected × (1 + fraction) + margin) plus the kill's time-out bound
  // the wait: the fault came no later than that after the move started.
  const double expected = a.robot.move_expected_end_s - a.robot.move_started_s;
  const double bound = expected * (1.0 + s.cfg.safety.vxm_completion_margin_fraction) + s.cfg.safety.vxm_completion_margin_s +
                       0.5 /* program on the wire */ + 0.5 /* the driver's K time-out */ + kKillAndReadBack_s;
  EXPECT_LE(t_fault - a.robot.move_started_s, bound) << "expected " << expected << " s";
  ASSERT_TRUE(std::isfinite(waitHalted(s, 3.0)));
  EXPECT_TRUE(stagesStandStill(s, 0.1));
  EXPECT_FALSE(s.snap().robot.homed);
  // The frozen VXM does not answer the kill either, so its re-initialisation fails and it stays
  // down: the acknowledgement is refused until the operator has power-cycled and reset it.
  ASSERT_TRUE(waitUntil([&] { return s.logHas(EventCode::RobotDown); }, 3.0)) << s.logText();
  s.stack->acknowledgeFault();
  ASSERT_TRUE(waitUntil([&] { return s.logText().find("acknowledgement refused: the robot is still down") != std::string::npos; }, 2.0));
  EXPECT_EQ(s.snap().control.safety, SafetyState::Fault);
  s.lab.powerCycleVxm();
  s.stack->resetRobot();
  ASSERT_TRUE(waitUntil([&] { return s.snap().robot.device == devices::DeviceState::Active; }, 3.0)) << s.logText();
  s.stack->acknowledgeFault();
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety != SafetyState::Fault; }, 3.0)) << s.logText();
  EXPECT_TRUE(s.snap().control.robot_needs_homing);
  EXPECT_TRUE(stagesStandStill(s, 0.2));
}

TEST(FaultsPty, TheVxmsOwnStopInputDuringNavigation_FaultsTheRobotSayingWhy_UntilAckAndHoming) {
  // R17: the hardware stop on the robot (the VXM's Stop input) reaches Fault through the same
  // path as every robot error: motion halted by the VXM itself, then acknowledge and home.
  PtyStack s;
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 10.0)) << s.logText();
  ASSERT_TRUE(startNavigating(s, "high_ra", 15.0)) << s.logText();
  ASSERT_TRUE(waitUntil([&] { return s.snap().robot.activity == RobotActivity::Moving; }, 10.0)) << s.logText();
  s.lab.pressVxmStopInput();
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Fault; }, 3.0)) << s.logText();
  EXPECT_THAT(s.snap().control.safety_reason, HasSubstr("Stop input")) << s.logText();
  ASSERT_TRUE(std::isfinite(waitHalted(s, 3.0)));
  EXPECT_TRUE(stagesStandStill(s, 0.1));
  // The VXM answers again (its first error re-initialises it); the fault needs the operator.
  ASSERT_TRUE(waitUntil([&] { return s.snap().robot.device == devices::DeviceState::Active; }, 5.0)) << s.logText();
  EXPECT_EQ(s.snap().control.safety, SafetyState::Fault);
  s.stack->acknowledgeFault();
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety != SafetyState::Fault; }, 3.0)) << s.logText();
  EXPECT_TRUE(s.snap().control.robot_needs_homing);
}

// ---- faults the lab recovers from (one running lab) -------------------------------------------

class RecoverableFaultsPty : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    // A failure here must fail every test of the suite, not skip it.
    try {
      lab_ = new PtyStack();
      ready_ = waitUntil([] { return lab_->ready(); }, 10.0);
      if (!ready_) setup_error_ = "the lab did not start: " + lab_->logText();
    } catch (const std::exception& e) {
      setup_error_ = e.what();
    }
  }
  static void TearDownTestSuite() {
    delete lab_;
    lab_ = nullptr;
  }
  void SetUp() override {
    ASSERT_TRUE(ready_) << setup_error_;
    ASSERT_TRUE(navigateAgain()) << lab_->logText();
  }
  /// Leaves any stop or pause of the previous test (or attempt), then heads for another landmark
  /// so that the robot moves.
  static bool navigateAgain() {
    // Wait for the previous fault to be over (a resume is refused while it lasts).
    waitUntil([] { return lab_->snap().control.safety != SafetyState::Paused &&
                          lab_->snap().control.safety_reason.find("still") == std::string::npos &&
                          lab_->snap().control.safety_reason.find("paused:") == std::string::npos; }, 3.0);
    lab_->stack->resume();
    lab_->stack->acknowledgeFault();  // without a fault: a stalled navigator goes back to Idle
    static int next = 0;
    const char* landmarks[] = {"low_ra", "high_ra", "tricuspid_annulus"};
    return startNavigating(*lab_, landmarks[next++ % 3], 20.0);
  }
  /// Times a halt; when the bound was missed while the machine starved the control loop (see
  /// TimedHalt), navigates again and times it once more. A second miss fails the test.
  template <class Inject>
  static TimedHalt timeHaltOnce(Inject inject, double timeout_s, double bound_s) {
    TimedHalt h = timeHalt(*lab_, inject, timeout_s);
    if (h.within(bound_s) || !h.loop_starved) return h;
    std::cerr << "control loop starved during the timed halt (log below); trying once more\n" << lab_->logText();
    if (!navigateAgain()) return h;
    return timeHalt(*lab_, inject, timeout_s);
  }
  static PtyStack* lab_;
  static bool ready_;
  static std::string setup_error_;
};
PtyStack* RecoverableFaultsPty::lab_ = nullptr;
bool RecoverableFaultsPty::ready_ = false;
std::string RecoverableFaultsPty::setup_error_;

TEST_F(RecoverableFaultsPty, StopDuringAMove_HaltsWithinOneCycleAndNothingMovesUntilResumed) {
  PtyStack& s = *lab_;
  const double bound = kCycle_s + kKillAndReadBack_s;
  const TimedHalt h = timeHaltOnce([&](double) { s.stack->stop("test"); }, 1.0, bound);
  ASSERT_TRUE(std::isfinite(h.t_idle_s)) << s.logText();
  EXPECT_LE(h.t_idle_s - h.t_inject_s, bound) << "loop starved " << h.loop_starved;
  EXPECT_TRUE(stagesStandStill(s, 0.2));
  const auto a = s.snap();
  EXPECT_EQ(a.control.safety, SafetyState::Stopped);
  EXPECT_EQ(a.control.nav.state, control::NavState::Stopped);
  EXPECT_TRUE(a.robot.stop_latched);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("STOP pressed (test)"));
}

TEST_F(RecoverableFaultsPty, ATipSensorMissingForOneSecond_PausesWithinItsBound_AndResumesOnRequest) {
  PtyStack& s = *lab_;
  // Next frame (≤ one period), 100 ms without the coil, the cycle, the kill.
  const double bound = kCycle_s + s.cfg.safety.sensor_lost_after_s + kCycle_s + kKillAndReadBack_s;
  const auto inject = [&](double t0) { s.lab.sensorMissing(sim::SensorSlot::Tip, t0, t0 + 1.0); };
  TimedHalt h = timeHaltOnce(inject, 1.0, bound);
  if (s.snap().control.safety_reason.find("no fresh tracker frame") != std::string::npos) {
    // A loaded machine (sanitizer build, CI) delivered one frame late first: the stale-frame
    // watchdog paused before the missing coil was seen, which is also a halt, but not the one
    // under test. Once more; a second such pause fails below.
    std::cerr << "stale-frame pause before the missing coil (log below); trying once more\n" << s.logText();
    ASSERT_TRUE(navigateAgain()) << s.logText();
    h = timeHaltOnce(inject, 1.0, bound);
  }
  ASSERT_TRUE(std::isfinite(h.t_idle_s)) << s.logText();
  EXPECT_LE(h.t_idle_s - h.t_inject_s, bound) << "loop starved " << h.loop_starved;
  EXPECT_TRUE(stagesStandStill(s, 0.1));
  auto a = s.snap();
  EXPECT_EQ(a.control.safety, SafetyState::AwaitingResume);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("tip sensor MISSING"));
  // Back after 1 s: automatic navigation waits for the operator.
  ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety_reason.find("press Resume") != std::string::npos; }, 2.0));
  EXPECT_TRUE(stagesStandStill(s, 0.2));
  const std::uint64_t moves = s.snap().robot.moves_completed;
  s.stack->resume();
  int load_resumes = 0;  // pauses a loaded machine adds after this one (see the helper)
  ASSERT_TRUE(waitUntil([&] {
    resumeAfterStaleFramePause(s, load_resumes);
    return s.snap().robot.moves_completed > moves;
  }, 15.0)) << "stale-frame resumes " << load_resumes << "\n" << s.logText();
}

TEST_F(RecoverableFaultsPty, TheReferenceSensorOutOfVolume_PausesNavigationToIt_AndSaysWhy) {
  PtyStack& s = *lab_;
  const double bound = kCycle_s + s.cfg.safety.sensor_lost_after_s + kCycle_s + kKillAndReadBack_s;
  const TimedHalt h = timeHaltOnce([&](double t0) { s.lab.referenceOutOfVolume(t0, t0 + 1.0); }, 1.0, bound);
  ASSERT_TRUE(std::isfinite(h.t_idle_s)) << s.logText();
  EXPECT_LE(h.t_idle_s - h.t_inject_s, bound) << "loop starved " << h.loop_starved;
  EXPECT_TRUE(stagesStandStill(s, 0.1));
  const auto a = s.snap();
  EXPECT_EQ(a.control.safety, SafetyState::AwaitingResume);
  EXPECT_THAT(a.control.safety_reason, HasSubstr("reference sensor"));
  EXPECT_TRUE(s.logHas(EventCode::SensorNotTracked));
}

TEST_F(RecoverableFaultsPty, GarbledAndCrcCorruptRepliesAtOnePercent_AreDroppedAndCountedWithoutStoppingNavigation) {
  PtyStack& s = *lab_;
  const auto before = s.snap();
  s.lab.setAuroraReplyFaults(0.01, 0.01);
  // 6 s at 40 Hz: about 240 replies, so a handful corrupt ones. A stale-frame pause needs four
  // bad frames in a row (1 in 10^8 at these rates); on a loaded machine one can still come from
  // a starved thread, and the operator resumes it (at most twice).
  int load_resumes = 0;
  const bool faulted = waitUntil([&] {
    resumeAfterStaleFramePause(s, load_resumes);
    return s.snap().control.safety == SafetyState::Fault;
  }, 6.0);
  s.lab.setAuroraReplyFaults(0.0, 0.0);
  const auto a = s.snap();
  EXPECT_FALSE(faulted) << s.logText();
  EXPECT_GT(a.tracker.health.replies_rejected + a.tracker.health.reply_timeouts,
            before.tracker.health.replies_rejected + before.tracker.health.reply_timeouts);
  EXPECT_FALSE(a.tracker.down);
  // A dropped reply is the tracker's loss, not the control thread's: it misses nothing (at most
  // one frame in fifty under a sanitizer).
  EXPECT_LE((a.control.frames_missed - before.control.frames_missed) * 50,
            a.control.frames_processed - before.control.frames_processed);
  // Navigation went on: a move completed, or the navigator arrived and holds. The move under way
  // may end after the 6 s of faults (a ThreadSanitizer run is slow), so this waits a little more.
  EXPECT_TRUE(waitUntil([&] {
    resumeAfterStaleFramePause(s, load_resumes);
    const auto c = s.snap();
    return c.robot.moves_completed > before.robot.moves_completed ||
           (c.control.nav.task == control::NavTask::Automatic && c.control.nav.state == control::NavState::Holding);
  }, 10.0)) << "moves completed " << s.snap().robot.moves_completed << " (before " << before.robot.moves_completed
            << "), navigator " << control::navStateName(s.snap().control.nav.state) << ", safety "
            << s.snap().control.safety_reason << ", stale-frame resumes " << load_resumes << "\n" << s.logText();
}
