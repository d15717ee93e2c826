// The drivers against the simulator's device emulators on real pseudo-terminals, in real
// time: the same bytes a real Aurora, VXM pair, encoder interface and 3-D input would carry.
// Every wait is bounded by the drivers' own deadlines; nothing asserts on a sleep.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <thread>

#include "cathnav/devices/aurora_driver.hpp"
#include "cathnav/devices/line_devices.hpp"
#include "cathnav/devices/serial_line.hpp"
#include "cathnav/devices/vxm_driver.hpp"
#include "cathnav/sim/aurora_emulator.hpp"
#include "cathnav/sim/encoder_line_emulator.hpp"
#include "cathnav/sim/encoder_source.hpp"
#include "cathnav/sim/fault_plan.hpp"
#include "cathnav/sim/input3d_line_emulator.hpp"
#include "cathnav/sim/input3d_source.hpp"
#include "cathnav/sim/pty_port.hpp"
#include "cathnav/sim/stage_axis.hpp"
#include "cathnav/sim/vxm_emulator.hpp"

using namespace cathnav;
using namespace cathnav::devices;
using model::Axis;

namespace {

/// Real time starting near 0, so that emulator scripts and power-up times read naturally.
class TestClock final : public Clock {
 public:
  double now_s() const override { return steady_.now_s() - t0_; }

 private:
  SteadyClock steady_;
  double t0_ = SteadyClock{}.now_s();
};

/// Three coils held still at known poses.
class StillCoils final : public sim::TrackerSource {
 public:
  sim::TrackerSample sample(double) override {
    sim::TrackerSample s{};
    for (int i = 0; i < sim::kSensorCount; ++i) {
      s[static_cast<std::size_t>(i)].pose.position_mm = Eigen::Vector3d(10.0 * (i + 1), -20.0, -150.0 - i);
      s[static_cast<std::size_t>(i)].pose.orientation =
          Eigen::Quaterniond(Eigen::AngleAxisd(0.3 * (i + 1), Eigen::Vector3d::UnitZ()));
      s[static_cast<std::size_t>(i)].rms_error = 0.01 * (i + 1);
    }
    return s;
  }
};

/// The emulator with short INIT/PINIT delays (real units take up to seconds; the driver's
/// timeouts are what matters here, and the suite must stay quick).
sim::AuroraConfig quickScu() {
  sim::AuroraConfig c = sim::AuroraConfig::defaults();
  c.init_delay_s = 0.02;
  c.pinit_delay_s = 0.02;
  return c;
}

AuroraDriverConfig auroraConfig(AuroraReplyFormat format) {
  AuroraDriverConfig c;
  c.reply_format = format;
  c.reset_timeout_s = 0.1;  // the emulator is silent after a break on a pty
  return c;
}

model::RobotParams robotParams() {
  model::RobotParams r;
  r.axis(Axis::Travel) = {0, 1, 400.0, 10.16, 2.54, 254.0, 25.4, 2, 1600.0, false};
  r.axis(Axis::Twist) = {0, 2, 400.0, 20.0, -540.0, 540.0, 100.0, 2, 1600.0, false};
  r.axis(Axis::Knob) = {1, 3, 400.0, 4.0, -45.0, 45.0, 20.0, 2, 1600.0, false};
  r.vxm_baud = 38400;
  return r;
}

sim::VxmConfig pairConfig(const model::RobotParams& robot) {
  sim::VxmConfig c = sim::VxmConfig::forRobot(robot);
  c.baud = robot.vxm_baud;
  return c;
}

/// The simulated robot on a pty, with its stages a few mm/degrees off their switches.
struct SimRobot {
  explicit SimRobot(const TestClock& clock, const model::RobotParams& robot = robotParams())
      : stages{sim::StageGeometry::linear(robot.axis(Axis::Travel), 254.0, 0.5, 3.0),
               sim::StageGeometry::rotaryTable(robot.axis(Axis::Twist), 10.0, 3.0),
               sim::StageGeometry::rotaryTable(robot.axis(Axis::Knob), 10.0, 1.0)},
        pair(pairConfig(robot), robot, stages, clock.now_s()),
        runner(pair, clock) {
    runner.start();
  }
  std::array<sim::StageGeometry, 3> stages;
  sim::VxmPair pair;
  sim::PtyDeviceRunner runner;
};

VxmDriverConfig vxmConfig() {
  VxmDriverConfig c;
  c.robot = robotParams();
  for (auto& h : c.homing) {
    h.speed_sps = 1000;
    h.backoff_steps = 50;  // the seek stops on the switch's upper edge: any back-off clears it
  }
  c.homing[static_cast<int>(Axis::Knob)].clear_steps = 1200;  // the knob's 10° zone is 1000 steps
  return c;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Aurora
// ---------------------------------------------------------------------------------------

TEST(AuroraAgainstEmulator, StartsUpTracksAt40HzThroughGarbledRepliesAndClosesCleanly) {
  TestClock emu_clock;
  StillCoils coils;
  sim::AuroraEmulator scu(coils, quickScu());
  sim::PtyDeviceRunner runner(scu, emu_clock);
  runner.start();
  SteadyClock clock;
  AuroraDriver driver(auroraConfig(AuroraReplyFormat::Binary), serialDeviceOpener(clock, runner.slavePath()), clock);

  ASSERT_NO_THROW(driver.configure()) << driver.errorReason();
  ASSERT_EQ(driver.tools().size(), 3u);
  EXPECT_EQ(driver.tools()[0].handle, 0x0A);
  EXPECT_EQ(driver.tools()[2].handle, 0x0C);
  ASSERT_TRUE(driver.tools()[2].location.has_value());
  EXPECT_EQ(driver.tools()[2].location->port, 3);
  EXPECT_EQ(driver.firmware().freeze_tag, "AURORA Rev 008");
  EXPECT_EQ(driver.currentBaud(), 115200u);
  EXPECT_EQ(runner.peekDevice([](sim::SerialDevice& d) { return d.baud(); }), 115200);

  driver.activate();
  EXPECT_TRUE(runner.peekDevice([&](sim::SerialDevice&) { return scu.tracking(); }));

  // Clean frames first, then 5 % garbled and 5 % CRC-corrupt replies.
  int good = 0, bad = 0, fresh = 0;
  std::uint32_t last_frame = 0;
  auto next = std::chrono::steady_clock::now();
  for (int i = 0; i < 32; ++i) {
    if (i == 8) {
      sim::LineFaults faults;
      faults.replies.garble_fraction = 0.05;
      faults.replies.bad_crc_fraction = 0.05;
      runner.withDevice([&](sim::SerialDevice&) {
        scu.setLineFaults(faults, 7);
        return 0;
      });
    }
    next += std::chrono::microseconds(25000);
    std::this_thread::sleep_until(next);
    const PollResult r = driver.poll();
    ASSERT_NE(r.status, PollStatus::DeviceError) << r.problem;
    if (r.status != PollStatus::Frame) {
      ++bad;
      continue;
    }
    ++good;
    ASSERT_TRUE(r.frame.frame_number.has_value());
    if (r.frame.fresh) {
      EXPECT_TRUE(good == 1 || *r.frame.frame_number > last_frame);
      last_frame = *r.frame.frame_number;
      ++fresh;
    }
    ASSERT_EQ(r.frame.reply.records.size(), 3u);
    for (int s = 0; s < 3; ++s) {
      const aurora::HandleRecord* rec = r.frame.reply.find(static_cast<std::uint8_t>(0x0A + s));
      ASSERT_NE(rec, nullptr);
      ASSERT_EQ(rec->status, aurora::HandleStatus::Ok);
      ASSERT_TRUE(rec->pose.has_value());
      EXPECT_NEAR(rec->pose->position_mm.x(), 10.0 * (s + 1), 1e-4);
      EXPECT_NEAR(rec->pose->position_mm.z(), -150.0 - s, 1e-4);
      const double angle = Eigen::AngleAxisd(rec->pose->orientation).angle();
      EXPECT_NEAR(angle, 0.3 * (s + 1), 1e-5);
      EXPECT_NEAR(rec->rms_error, 0.01 * (s + 1), 1e-6);
    }
  }
  EXPECT_GE(good, 24);
  EXPECT_GE(fresh, 20);  // 40 Hz polling of a 40 Hz tick: nearly every frame is new
  EXPECT_EQ(driver.stats().frames_bad + driver.stats().frames_timed_out, static_cast<std::uint64_t>(bad));

  runner.withDevice([&](sim::SerialDevice&) {
    scu.setLineFaults({}, 1);
    return 0;
  });
  driver.deactivate();
  driver.cleanup();
  EXPECT_EQ(driver.state(), DeviceState::Unconfigured);
  EXPECT_FALSE(runner.peekDevice([&](sim::SerialDevice&) { return scu.tracking(); }));
  EXPECT_EQ(runner.peekDevice([](sim::SerialDevice& d) { return d.baud(); }), 9600);
}

TEST(AuroraAgainstEmulator, TrackingStoppedWithTstopStartsAgainWithTstartAndFramesFlow) {
  // The console's Stop tracking / Start tracking: deactivate() leaves the unit set up and not
  // tracking; activate() again gives fresh frames without a new start-up.
  TestClock emu_clock;
  StillCoils coils;
  sim::AuroraEmulator scu(coils, quickScu());
  sim::PtyDeviceRunner runner(scu, emu_clock);
  runner.start();
  SteadyClock clock;
  AuroraDriver driver(auroraConfig(AuroraReplyFormat::Text), serialDeviceOpener(clock, runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  ASSERT_EQ(driver.poll().status, PollStatus::Frame);
  driver.deactivate();
  EXPECT_EQ(driver.state(), DeviceState::Inactive);
  EXPECT_FALSE(runner.peekDevice([&](sim::SerialDevice&) { return scu.tracking(); }));
  driver.activate();
  EXPECT_TRUE(runner.peekDevice([&](sim::SerialDevice&) { return scu.tracking(); }));
  const PollResult r = driver.poll();
  ASSERT_EQ(r.status, PollStatus::Frame) << r.problem;
  EXPECT_NEAR(r.frame.reply.find(0x0B)->pose->position_mm.x(), 20.0, 0.006);
  driver.shutdown();
}

TEST(AuroraAgainstEmulator, TextPollingAndADriverDestroyedWhileTrackingLeavesTheUnitReusable) {
  TestClock emu_clock;
  StillCoils coils;
  sim::AuroraEmulator scu(coils, quickScu());
  sim::PtyDeviceRunner runner(scu, emu_clock);
  runner.start();
  SteadyClock clock;
  {
    AuroraDriver first(auroraConfig(AuroraReplyFormat::Text), serialDeviceOpener(clock, runner.slavePath()), clock);
    first.configure();
    first.activate();
    const PollResult r = first.poll();
    ASSERT_EQ(r.status, PollStatus::Frame) << r.problem;
    EXPECT_NEAR(r.frame.reply.find(0x0B)->pose->position_mm.x(), 20.0, 0.006);  // 2 decimals on the wire
  }  // destroyed while tracking: the destructor stops tracking and restores 9600 Bd
  EXPECT_FALSE(runner.peekDevice([&](sim::SerialDevice&) { return scu.tracking(); }));
  AuroraDriver second(auroraConfig(AuroraReplyFormat::Text), serialDeviceOpener(clock, runner.slavePath()), clock);
  ASSERT_NO_THROW(second.configure()) << second.errorReason();
  second.activate();
  EXPECT_EQ(second.poll().status, PollStatus::Frame);
}

TEST(AuroraAgainstEmulator, LineHungUpMidTrackingIsADeviceErrorWithinOnePoll) {
  TestClock emu_clock;
  StillCoils coils;
  sim::AuroraEmulator scu(coils, quickScu());
  sim::PtyDeviceRunner runner(scu, emu_clock);
  runner.start();
  SteadyClock clock;
  AuroraDriver driver(auroraConfig(AuroraReplyFormat::Binary), serialDeviceOpener(clock, runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  ASSERT_EQ(driver.poll().status, PollStatus::Frame);
  sim::LineFaults faults;
  faults.close_after_s = emu_clock.now_s();
  runner.withDevice([&](sim::SerialDevice&) {
    scu.setLineFaults(faults, 1);
    return 0;
  });
  PollStatus status = PollStatus::Frame;
  for (int i = 0; i < 5 && status != PollStatus::DeviceError; ++i) status = driver.poll().status;
  EXPECT_EQ(status, PollStatus::DeviceError);
  EXPECT_EQ(driver.state(), DeviceState::Error);
}

// ---------------------------------------------------------------------------------------
// VXM
// ---------------------------------------------------------------------------------------

TEST(VxmAgainstEmulator, HomesEveryAxisToTheSwitchEdgeTheEmulatorCallsHandleZero) {
  TestClock emu_clock;
  SimRobot robot(emu_clock);
  SteadyClock clock;
  VxmDriver driver(vxmConfig(), serialDeviceOpener(clock, robot.runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  for (Axis a : model::kAllAxes) {
    const MoveReport r = driver.home(a);
    ASSERT_EQ(r.outcome, MoveOutcome::Completed) << model::axisName(a) << ": " << r.message << " / " << driver.errorReason();
  }
  const model::HandlePosition believed = driver.commandedPosition();
  const model::HandlePosition actual =
      robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.actualHandlePosition(emu_clock.now_s()); });
  EXPECT_NEAR(believed.travel_mm, 50 * 0.0254, 1e-9);
  EXPECT_NEAR(actual.travel_mm, believed.travel_mm, 0.0254 + 1e-9);
  EXPECT_NEAR(actual.twist_deg, believed.twist_deg, 0.05 + 1e-9);
  EXPECT_NEAR(actual.knob_deg, believed.knob_deg, 0.01 + 1e-9);
  EXPECT_TRUE(robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.violations().empty(); }));
}

TEST(VxmAgainstEmulator, MovesLandOnTheTargetsAndTheEncodersMeasureTheSameMotionSeparately) {
  TestClock emu_clock;
  SimRobot robot(emu_clock);
  sim::LockedStageMotionSource motion(robot.runner, robot.pair);
  sim::StageEncoderSource encoder_source(motion, robotParams());
  sim::EncoderLineEmulator encoder_emu(encoder_source, emu_clock.now_s());
  sim::PtyDeviceRunner encoder_runner(encoder_emu, emu_clock);
  encoder_runner.start();
  SteadyClock clock;
  SerialLineEncoder encoder(std::make_unique<SerialLine>(clock, encoder_runner.slavePath(), 115200));
  ASSERT_EQ(encoder.channelCount(), 3);

  VxmDriver driver(vxmConfig(), serialDeviceOpener(clock, robot.runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  for (Axis a : model::kAllAxes) ASSERT_EQ(driver.home(a).outcome, MoveOutcome::Completed) << driver.errorReason();

  const EncoderSample before = encoder.read();
  const std::array<std::int64_t, 3> steps_before{driver.registerSteps(Axis::Travel), driver.registerSteps(Axis::Twist),
                                                 driver.registerSteps(Axis::Knob)};
  const MoveReport r = driver.moveTo({12.7, 20.0, -5.0});
  ASSERT_EQ(r.outcome, MoveOutcome::Completed) << r.message;
  EXPECT_EQ(robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.positionRegister(1, emu_clock.now_s()); }), 500);
  EXPECT_EQ(robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.positionRegister(2, emu_clock.now_s()); }), 400);
  EXPECT_EQ(robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.positionRegister(3, emu_clock.now_s()); }), -500);
  EXPECT_NEAR(driver.readPositions().knob_deg, -5.0, 1e-12);

  // The measured channel: 4 quadrature counts per step, within a count.
  const EncoderSample after = encoder.read();
  for (Axis a : model::kAllAxes) {
    const int i = static_cast<int>(a);
    const std::int64_t commanded = driver.registerSteps(a) - steps_before[static_cast<std::size_t>(i)];
    EXPECT_NEAR(static_cast<double>(after.counts[static_cast<std::size_t>(i)] - before.counts[static_cast<std::size_t>(i)]),
                4.0 * static_cast<double>(commanded), 1.0)
        << model::axisName(a);
  }
  EXPECT_TRUE(robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.violations().empty(); }));
}

TEST(VxmAgainstEmulator, TheComposedPairMoveRunsSlaveAndMasterAxesAtTheSameTime) {
  // In virtual time, straight on the emulator: feed the driver's program text and look at
  // both registers halfway through the expected duration of the longer move.
  const model::RobotParams robot = robotParams();
  std::array<sim::StageGeometry, 3> stages{sim::StageGeometry::linear(robot.axis(Axis::Travel), 254.0, 0.5, 100.0),
                                           sim::StageGeometry::rotaryTable(robot.axis(Axis::Twist), 10.0, 30.0),
                                           sim::StageGeometry::rotaryTable(robot.axis(Axis::Knob), 10.0, 20.0)};
  sim::VxmPair pair(pairConfig(robot), robot, stages, 0.0);
  double t = 0.0;
  pair.feed("F", t);
  t += 0.01;
  pair.advance(t);
  vxm::VxmProgram program;
  program.speed(1, 1000).acceleration(1, 2).speed(3, 2000).acceleration(3, 2).together({3, 1000, true}, {1, 800, true});
  pair.feed(program.text(), t);
  const double t_travel = vxm::trapezoidMoveTime_s(800, 1000, 2);
  const double t_knob = vxm::trapezoidMoveTime_s(1000, 2000, 2);
  const double mid = t + 0.5 * std::min(t_travel, t_knob) + 0.05;
  pair.advance(mid);
  EXPECT_GT(pair.positionRegister(1, mid), 100);
  EXPECT_GT(pair.positionRegister(3, mid), 100);
  std::string out;
  double end = mid;
  while (out.find('^') == std::string::npos && end < mid + 5.0) {
    end += 0.01;
    out += pair.advance(end);
  }
  EXPECT_NE(out.find('^'), std::string::npos);
  EXPECT_LT(end - t, t_travel + t_knob);  // together, not one after the other
  EXPECT_EQ(pair.positionRegister(1, end), 800);
  EXPECT_EQ(pair.positionRegister(3, end), 1000);
  EXPECT_TRUE(pair.violations().empty());
}

TEST(VxmAgainstEmulator, StopFromTheOperatorThreadKillsALongMoveAndPositionsAgree) {
  TestClock emu_clock;
  SimRobot robot(emu_clock);
  SteadyClock clock;
  VxmDriver driver(vxmConfig(), serialDeviceOpener(clock, robot.runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  ASSERT_EQ(driver.home(Axis::Twist).outcome, MoveOutcome::Completed) << driver.errorReason();
  std::atomic<bool> started{false};
  std::thread operator_thread([&] {
    while (!started.load()) std::this_thread::yield();
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    driver.requestStop();
  });
  started = true;
  const MoveReport r = driver.moveAxisTo(Axis::Twist, 500.0);  // ~5 s at 100°/s
  operator_thread.join();
  EXPECT_EQ(r.outcome, MoveOutcome::Stopped) << r.message;
  EXPECT_LT(r.elapsed_s, r.expected_s);
  const std::int64_t reg = robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.positionRegister(2, emu_clock.now_s()); });
  EXPECT_EQ(driver.registerSteps(Axis::Twist), reg);
  EXPECT_GT(reg, 50);
  EXPECT_LT(reg, 10000);
  EXPECT_FALSE(robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.running(); }));
  EXPECT_EQ(driver.state(), DeviceState::Active);
}

TEST(VxmAgainstEmulator, FrozenControllerIsKilledAtTheDeadlineAndTheDriverFaults) {
  TestClock emu_clock;
  SimRobot robot(emu_clock);
  SteadyClock clock;
  VxmDriverConfig cfg = vxmConfig();
  cfg.kill_timeout_s = 0.1;
  VxmDriver driver(cfg, serialDeviceOpener(clock, robot.runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  ASSERT_EQ(driver.home(Axis::Knob).outcome, MoveOutcome::Completed) << driver.errorReason();
  sim::FaultPlan plan;
  plan.vxm_freeze_after_s = emu_clock.now_s();
  robot.runner.withDevice([&](sim::SerialDevice&) {
    robot.pair.setFaults(plan);
    return 0;
  });
  const auto t0 = std::chrono::steady_clock::now();
  const MoveReport r = driver.moveAxisTo(Axis::Knob, 3.0);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_EQ(r.outcome, MoveOutcome::TimedOut);
  EXPECT_GE(elapsed, r.deadline_s);
  EXPECT_LT(elapsed, r.deadline_s + cfg.kill_timeout_s + 2.0);
  EXPECT_EQ(driver.state(), DeviceState::Error);
  EXPECT_NE(driver.errorReason().find("did not report the end of the move"), std::string::npos) << driver.errorReason();
}

TEST(VxmAgainstEmulator, TheVxmsStopInputDuringAMoveHaltsTheStageAndFaultsTheDriverSayingWhy) {
  // R17: a hardware stop (the VXM's front-panel Stop or an e-stop on its input 4) halts the
  // motors in the controller; the host hears 0xCB 'S' and the driver goes to Error, so the
  // robot faults through the same path as any device error.
  TestClock emu_clock;
  SimRobot robot(emu_clock);
  SteadyClock clock;
  VxmDriver driver(vxmConfig(), serialDeviceOpener(clock, robot.runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  ASSERT_EQ(driver.home(Axis::Travel).outcome, MoveOutcome::Completed) << driver.errorReason();
  auto travel = [&] {
    return robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.actualHandlePosition(emu_clock.now_s()).travel_mm; });
  };
  const double from_mm = travel();
  std::atomic<bool> pressed{false};
  std::thread press([&] {
    // The Stop input goes active once the stage is under way (bounded wait).
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(5);
    while (travel() < from_mm + 2.0 && std::chrono::steady_clock::now() < end) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    robot.runner.withDevice([&](sim::SerialDevice&) {
      robot.pair.pressStopInput(emu_clock.now_s());
      return 0;
    });
    pressed = true;
  });
  std::string what;
  try {
    driver.moveAxisTo(Axis::Travel, from_mm + 60.0);
  } catch (const VxmDeviceError& e) {
    what = e.what();
  }
  press.join();
  ASSERT_TRUE(pressed.load());
  EXPECT_NE(what.find("Stop input"), std::string::npos) << "the move must fail with the reason, got: " << what;
  EXPECT_EQ(driver.state(), DeviceState::Error);
  EXPECT_NE(driver.errorReason().find("Stop input"), std::string::npos) << driver.errorReason();
  // The stage ramps down from where the input came and stops well short of the target.
  const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  while (robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.running(); }) &&
         std::chrono::steady_clock::now() < end) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_FALSE(robot.runner.peekDevice([&](sim::SerialDevice&) { return robot.pair.running(); }));
  EXPECT_LT(travel(), from_mm + 30.0);
}

TEST(VxmAgainstEmulator, RefusedTargetsSendNothingToTheController) {
  TestClock emu_clock;
  SimRobot robot(emu_clock);
  SteadyClock clock;
  VxmDriver driver(vxmConfig(), serialDeviceOpener(clock, robot.runner.slavePath()), clock);
  driver.configure();
  driver.activate();
  ASSERT_EQ(driver.home(Axis::Twist).outcome, MoveOutcome::Completed) << driver.errorReason();
  const std::uint64_t received = robot.runner.bytesReceived();
  EXPECT_THROW(driver.moveAxisTo(Axis::Twist, 541.0), VxmCommandRefused);
  EXPECT_THROW(driver.moveBy({0.0, 1e9, 0.0}), VxmCommandRefused);
  EXPECT_THROW(driver.moveAxisTo(Axis::Knob, std::nan("")), VxmCommandRefused);
  EXPECT_EQ(robot.runner.bytesReceived(), received);
}

// ---------------------------------------------------------------------------------------
// 3-D input
// ---------------------------------------------------------------------------------------

TEST(Input3dAgainstEmulator, StreamedPositionsFollowTheScript) {
  TestClock emu_clock;
  sim::ScriptedInput3dSource script({{0.0, Eigen::Vector3d(0, 0, 0), 0}, {100.0, Eigen::Vector3d(1000, -500, 0), 0}});
  sim::Input3dLineEmulator emu(script, 0.0);
  sim::PtyDeviceRunner runner(emu, emu_clock);
  runner.start();
  SteadyClock clock;
  SerialLineInput3d input(std::make_unique<SerialLine>(clock, runner.slavePath(), 115200), 200);
  std::optional<Input3dSample> first;
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(2);
  while (!first && std::chrono::steady_clock::now() < until) first = input.poll();
  ASSERT_TRUE(first.has_value());
  std::optional<Input3dSample> later;
  while (std::chrono::steady_clock::now() < until) {
    later = input.poll();
    if (later && later->value.x() > first->value.x() + 0.5) break;
  }
  ASSERT_TRUE(later.has_value());
  EXPECT_GT(later->value.x(), first->value.x());
  EXPECT_NEAR(later->value.y(), -0.5 * later->value.x(), 0.01);
  EXPECT_EQ(input.rejectedLines(), 0u);
}
