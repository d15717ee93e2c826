// End to end over pseudo-terminals: the real Aurora and VXM drivers against the simulated cath
// lab's emulators, the three application threads, the navigator. Real time, each bounded.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <unistd.h>

#include "cathnav/app/replay.hpp"
#include "cathnav/session/reader.hpp"

#include "pty_stack_support.hpp"

using namespace cathnav;
using namespace cathnav::app;
using namespace cathnav::app::testing;

// One run per landmark of the simulated right atrium (reference coil moved there), each from
// the mid-RA start pose with a fresh start-up of both devices.
class EndToEndPty : public ::testing::TestWithParam<const char*> {};

TEST_P(EndToEndPty, BothDevicesStartUp_AndAutomaticNavigationBringsTheTipToTheLandmark) {
  PtyStack s;
  const double t0 = s.clock.now_s();
  ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 10.0)) << s.logText();
  const auto up = s.snap();
  EXPECT_EQ(up.tracker.device, devices::DeviceState::Active);
  EXPECT_EQ(up.robot.device, devices::DeviceState::Active);
  EXPECT_TRUE(up.robot.homed);
  EXPECT_EQ(s.live.tracker().handles()[0], 0x0A);  // base coil on port 1, tip on 2, reference on 3
  EXPECT_EQ(s.live.tracker().handles()[2], 0x0C);
  EXPECT_LT(s.clock.now_s() - t0, 5.0);

  s.navigateTo(GetParam());
  // Success as the navigation benchmark counts it: the true tip-to-target distance, averaged
  // over a heart cycle, within the tip radius (2 mm) — here within 40 s of real time.
  const double period = 60.0 / s.lab.plant().params().heart.rate_bpm;
  CycleMeanDistance mean(period);
  mean.reset(s.clock.now_s());
  double best = 1e9;
  // A loaded test machine can starve the tracker thread for 100 ms: navigation then pauses and
  // waits for the operator, who looks and presses Resume (at most twice here; each is counted).
  int resumes = 0;
  const bool arrived = waitUntil([&] {
    resumeAfterStaleFramePause(s, resumes);
    const double m = mean.add(s.clock.now_s(), s.tipToTargetTruth_mm());
    if (std::isfinite(m)) best = std::min(best, m);
    return std::isfinite(m) && m <= 2.0;
  }, 40.0);
  const auto a = s.snap();
  EXPECT_TRUE(arrived) << "best heart-cycle distance " << best << " mm, resumes " << resumes << "\n" << s.logText();
  EXPECT_NE(a.control.safety, SafetyState::Fault) << a.control.safety_reason;
  // The zero-missed-frames target is the latency benchmark's (release build, quiet machine);
  // here, possibly under a sanitizer, at most one frame in fifty.
  EXPECT_LE(a.control.frames_missed * 50, a.control.frames_processed);
  EXPECT_GT(a.robot.moves_completed, 0u);
}

INSTANTIATE_TEST_SUITE_P(Landmarks, EndToEndPty, ::testing::Values("high_ra", "low_ra", "tricuspid_annulus"),
                         [](const ::testing::TestParamInfo<const char*>& i) { return std::string(i.param); });

// Issue 7 / R18: a session the threads record in real time holds the navigator's per-frame rows
// (control_cycles) and, replayed through the same navigator with the recorded configuration,
// reproduces every row and every decision: the session holds what the navigator was handed
// (frames, the watchdog's stale judgement, positions, which moves had ended, faults, requests).
TEST(EndToEndPtyRecording, ALiveSessionHasTheNavigatorsRowsAndReplaysThroughTheSameNavigator) {
  const std::string path = "/tmp/cathnav-live-replay-" + std::to_string(::getpid()) + ".session";
  std::filesystem::remove(path);
  std::uint64_t processed = 0;
  {
    PtyStack s({}, path);
    ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 10.0)) << s.logText();
    s.navigateTo("high_ra");
    // Long enough to plan and make several moves. A starved tracker thread on a loaded machine
    // pauses navigation until the operator resumes: do so (at most twice), as the landmark
    // test does; the recording then also holds the pause and the resume, which replay must match.
    int resumes = 0;
    ASSERT_TRUE(waitUntil([&] {
      resumeAfterStaleFramePause(s, resumes);
      return s.snap().robot.moves_completed >= 3;
    }, 30.0)) << "resumes " << resumes << "\n" << s.logText();
    processed = s.snap().control.frames_processed;
    s.stack->shutdown();
  }
  session::SessionReader reader(path);
  const auto cycles = reader.controlCycles();
  EXPECT_GE(cycles.size(), processed);
  // Cycles woken without a new frame and those before the first usable frame have no estimate.
  std::size_t estimated = 0;
  for (const auto& c : cycles) estimated += c.q_a.allFinite() ? 1 : 0;
  EXPECT_GT(estimated, 100u);

  const ReplayReport rep = replaySession(path);
  EXPECT_TRUE(rep.exact_inputs);
  EXPECT_EQ(rep.cycles, cycles.size());
  EXPECT_EQ(rep.compared_cycle_rows, cycles.size());
  EXPECT_GT(rep.recorded_moves, 0u);
  EXPECT_EQ(rep.replayed_moves, rep.recorded_moves);
  EXPECT_EQ(rep.differing_decisions, 0u) << (rep.first_difference ? rep.first_difference->recorded + " vs " + rep.first_difference->replayed : "");
  EXPECT_EQ(rep.differing_cycle_rows, 0u) << (rep.first_cycle_difference ? rep.first_cycle_difference->field : "");
  EXPECT_EQ(rep.differing_states, 0u);
  std::printf("live replay: %llu cycles, %llu differing rows (first: %s), %llu/%llu moves, %llu differing decisions\n",
              static_cast<unsigned long long>(rep.cycles), static_cast<unsigned long long>(rep.differing_cycle_rows),
              rep.first_cycle_difference ? rep.first_cycle_difference->field.c_str() : "-",
              static_cast<unsigned long long>(rep.replayed_moves), static_cast<unsigned long long>(rep.recorded_moves),
              static_cast<unsigned long long>(rep.differing_decisions));
  std::filesystem::remove(path);
}

// The calls the control loop makes on the navigator without the operator asking the navigator
// anything: a pause (the tip coil missing) stops it, the resume re-engages the task, a request
// made during the pause is refused and never reaches it, STOP and a second resume. The replay
// must make the same calls at the same cycles: before the threads recorded these calls it took
// the operator's rows for them, and a session with a pause replayed with 33 differing decisions
// (a clean-clone CI run, a stale-frame pause from machine load).
TEST(EndToEndPtyRecording, PausesRefusedRequestsStopAndResumesReplayThroughTheSameNavigator) {
  const std::string path = "/tmp/cathnav-live-replay-pause-" + std::to_string(::getpid()) + ".session";
  std::filesystem::remove(path);
  {
    PtyStack s({}, path);
    ASSERT_TRUE(waitUntil([&] { return s.ready(); }, 10.0)) << s.logText();
    s.navigateTo("high_ra");
    int resumes = 0;  // stale-frame pauses from machine load, resumed as the other tests do
    ASSERT_TRUE(waitUntil([&] {
      resumeAfterStaleFramePause(s, resumes);
      return s.snap().robot.moves_completed >= 1;
    }, 20.0)) << s.logText();
    // The pause: the tip coil is missing for 0.6 s.
    const double t0 = s.clock.now_s();
    s.lab.sensorMissing(sim::SensorSlot::Tip, t0, t0 + 0.6);
    ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::AwaitingResume; }, 3.0)) << s.logText();
    // A request while the coil is still missing is refused by the control loop.
    if (s.clock.now_s() < t0 + 0.5) {
      s.navigateTo("high_ra");
      ASSERT_TRUE(waitUntil([&] { return s.logText().find("request refused: still") != std::string::npos; }, 1.0)) << s.logText();
    }
    ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety_reason.find("press Resume") != std::string::npos; }, 3.0))
        << s.logText();
    // After each resume the task goes on: another move, or (near the target) arrival.
    const auto goesOn = [&](std::uint64_t moves) {
      return waitUntil([&] {
        resumeAfterStaleFramePause(s, resumes);
        const AppSnapshot a = s.snap();
        return a.robot.moves_completed > moves || a.control.nav.state == control::NavState::Holding;
      }, 20.0);
    };
    s.stack->resume();
    ASSERT_TRUE(goesOn(s.snap().robot.moves_completed)) << s.logText();
    s.stack->stop("test");
    ASSERT_TRUE(waitUntil([&] { return s.snap().control.safety == SafetyState::Stopped; }, 2.0)) << s.logText();
    s.stack->resume();
    ASSERT_TRUE(goesOn(s.snap().robot.moves_completed)) << s.logText();
    s.stack->shutdown();
  }
  session::SessionReader reader(path);
  std::size_t stops = 0, requests = 0;
  for (const auto& a : reader.userActions()) {
    stops += a.action == SessionAction::kNavigatorStop ? 1 : 0;
    requests += a.action == SessionAction::kNavigatorRequest ? 1 : 0;
  }
  EXPECT_GE(stops, 2u) << "the pause and STOP stopped the navigator";
  EXPECT_GE(requests, 4u) << "mode, goal, and the re-engagement after each resume";
  const auto meta = reader.meta();
  ASSERT_TRUE(meta.count(kMetaNavigatorCalls));
  EXPECT_EQ(meta.at(kMetaNavigatorCalls), "1");

  const ReplayReport rep = replaySession(path);
  EXPECT_TRUE(rep.exact_inputs);
  EXPECT_GT(rep.recorded_moves, 0u);
  EXPECT_EQ(rep.replayed_moves, rep.recorded_moves);
  EXPECT_EQ(rep.differing_decisions, 0u) << (rep.first_difference ? rep.first_difference->recorded + " vs " + rep.first_difference->replayed : "");
  EXPECT_EQ(rep.differing_cycle_rows, 0u) << (rep.first_cycle_difference ? rep.first_cycle_difference->field : "");
  EXPECT_EQ(rep.differing_states, 0u);
  EXPECT_EQ(rep.recorded_states, rep.replayed_states);
  std::filesystem::remove(path);
}
