// Specification of the Aurora driver's start-up, tracking, resynchronization, retry and
// shutdown behaviour, against a scripted SCU on an in-memory line with virtual time.
#include <gtest/gtest.h>

#include <algorithm>
#include <memory>

#include "cathnav/devices/aurora_driver.hpp"
#include "devices/fake_line.hpp"
#include "devices/scripted_scu.hpp"

using namespace cathnav;
using namespace cathnav::devices;
using cathnav::devices::testing::FakeLine;
using cathnav::devices::testing::ScriptedScu;
using cathnav::devices::testing::ScuSensor;

namespace {

class AuroraDriverTest : public ::testing::Test {
 protected:
  AuroraDriverTest() {
    ScuSensor base;
    base.handle = 0x0A;
    base.t_mm[0] = 10.0;
    ScuSensor tip;
    tip.handle = 0x0B;
    tip.t_mm[0] = 20.0;
    ScuSensor reference;
    reference.handle = 0x0C;
    reference.t_mm[0] = 30.0;
    scu.sensors = {base, tip, reference};
    config.reset_timeout_s = 0.5;
    config.init_timeout_s = 1.0;
    config.pinit_timeout_s = 1.0;
    config.command_timeout_s = 0.2;
  }

  std::unique_ptr<AuroraDriver> makeDriver() {
    auto opener = [this](unsigned baud) -> std::unique_ptr<ByteChannel> {
      ++opens;
      auto line = std::make_unique<FakeLine>(
          clock,
          [this](FakeLine& l, std::string_view bytes) {
            const std::string reply = scu.handle(bytes);
            if (!reply.empty()) l.deliver(reply, reply_delay_s);
          },
          baud);
      if (on_open) on_open(*line);
      line->on_break = [this] {
        if (answer_break) lines.back()->deliver("RESETBE6F\r", 0.05);
      };
      lines.push_back(line.get());
      return line;
    };
    return std::make_unique<AuroraDriver>(config, opener, clock);
  }

  std::unique_ptr<AuroraDriver> startTracking() {
    auto d = makeDriver();
    d->configure();
    d->activate();
    return d;
  }

  VirtualClock clock{100.0};
  ScriptedScu scu;
  AuroraDriverConfig config;
  std::vector<FakeLine*> lines;
  int opens = 0;
  bool answer_break = false;
  double reply_delay_s = 0.002;
  std::function<void(FakeLine&)> on_open;  ///< called on every line the driver opens
};

}  // namespace

TEST_F(AuroraDriverTest, StartUpFollowsTheNdiClientSequenceAndSwitchesTheHostBaud) {
  scu.stale_handles = {0x01};
  auto d = makeDriver();
  d->configure();
  EXPECT_EQ(d->state(), DeviceState::Inactive);
  const std::vector<std::string> expected = {
      "INIT:", "VER:0", "COMM:50000", "PHSR:01", "PHF:01",
      "PHSR:02", "PINIT:0A", "PINIT:0B", "PINIT:0C", "PHSR:02",
      "PHSR:03", "PHINF:0A0001", "PENA:0AD", "PHINF:0B0001", "PENA:0BD", "PHINF:0C0001", "PENA:0CD",
      "PHSR:04", "PHINF:0A0001", "PHINF:0A0020", "PHINF:0B0001", "PHINF:0B0020", "PHINF:0C0001", "PHINF:0C0020",
  };
  EXPECT_EQ(scu.commands, expected);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]->breaks, 1);
  EXPECT_EQ(lines[0]->reopens, 1);
  EXPECT_EQ(lines[0]->baud_changes, std::vector<unsigned>{115200});
  EXPECT_EQ(d->currentBaud(), 115200u);
  ASSERT_EQ(d->tools().size(), 3u);
  EXPECT_EQ(d->tools()[1].handle, 0x0B);
  EXPECT_EQ(d->tools()[1].info.tool_type, "0B000000");
  ASSERT_TRUE(d->tools()[1].location.has_value());
  EXPECT_EQ(d->tools()[1].location->port, 2);
  EXPECT_EQ(d->firmware().freeze_tag, "AURORA Rev 008");

  d->activate();
  EXPECT_TRUE(scu.sawCommand("TSTART:"));
  EXPECT_EQ(d->state(), DeviceState::Active);
}

TEST_F(AuroraDriverTest, WhenNoResetArrivesAfterTheBreak_FallsBackToInitAfterTheResetTimeout) {
  const double t0 = clock.now_s();
  auto d = makeDriver();
  d->configure();
  EXPECT_EQ(scu.commands.front(), "INIT:");
  EXPECT_GE(clock.now_s() - t0, config.reset_timeout_s);
}

TEST_F(AuroraDriverTest, WhenTheUnitAnswersTheBreak_InitFollowsWithoutWaitingOutTheTimeout) {
  answer_break = true;
  config.reset_timeout_s = 5.0;
  const double t0 = clock.now_s();
  auto d = makeDriver();
  d->configure();
  EXPECT_LT(clock.now_s() - t0, 1.0);
  EXPECT_EQ(scu.commands.front(), "INIT:");
}

TEST_F(AuroraDriverTest, UnitStillTrackingFromAnEarlierSessionIsStoppedBeforeInit) {
  scu.tracking = true;  // the break that would have reset it never arrived
  auto d = makeDriver();
  d->configure();
  ASSERT_GE(scu.commands.size(), 3u);
  EXPECT_EQ(scu.commands[0], "INIT:");
  EXPECT_EQ(scu.commands[1], "TSTOP:");
  EXPECT_EQ(scu.commands[2], "INIT:");
  EXPECT_EQ(d->state(), DeviceState::Inactive);
}

TEST_F(AuroraDriverTest, SplitterSecondChannelIsInitializedInALaterPhsrRound) {
  scu.sensors[1].appears_after = 0x0A;  // 0B shows up only after 0A is initialized
  auto d = makeDriver();
  d->configure();
  const auto& c = scu.commands;
  const auto first_pinit_b = std::find(c.begin(), c.end(), "PINIT:0B");
  ASSERT_NE(first_pinit_b, c.end());
  const long phsr02_before = std::count(c.begin(), first_pinit_b, "PHSR:02");
  EXPECT_EQ(phsr02_before, 2);  // 0B appeared in the second round
  EXPECT_EQ(d->tools().size(), 3u);
}

TEST_F(AuroraDriverTest, CommRefusedWithError06_FallsBackToTheNextLowerRate) {
  config.fast_baud = 230400;
  scu.refuse_comm_codes[0] = 'A';
  auto d = makeDriver();
  d->configure();
  EXPECT_TRUE(scu.sawCommand("COMM:50000"));
  EXPECT_EQ(d->currentBaud(), 115200u);
}

TEST_F(AuroraDriverTest, InPlaceBaudSwitchUsesTcsetattrInsteadOfReopening) {
  config.reopen_on_baud_change = false;
  auto d = makeDriver();
  d->configure();
  EXPECT_EQ(lines[0]->reopens, 0);
  EXPECT_EQ(lines[0]->baud_changes, std::vector<unsigned>{115200});
}

TEST_F(AuroraDriverTest, CorruptSetUpReplyIsRetriedAndCounted) {
  scu.corrupt_next = 1;  // the INIT reply
  auto d = makeDriver();
  d->configure();
  EXPECT_EQ(d->state(), DeviceState::Inactive);
  EXPECT_EQ(d->stats().retries, 1u);
  EXPECT_EQ(std::count(scu.commands.begin(), scu.commands.end(), "INIT:"), 2);
}

TEST_F(AuroraDriverTest, ErrorReplyStopsStartUpWithTheNdiMeaningAndIsNotRetried) {
  scu.error_command = "PINIT";
  scu.error_code = 0x13;
  auto d = makeDriver();
  try {
    d->configure();
    FAIL() << "PINIT failure must stop start-up";
  } catch (const AuroraError& e) {
    EXPECT_EQ(e.ndiCode(), 0x13);
    EXPECT_NE(std::string(e.what()).find("ERROR13 (tool or SROM fault, PINIT failed)"), std::string::npos) << e.what();
  }
  EXPECT_EQ(d->state(), DeviceState::Error);
  EXPECT_NE(d->errorReason().find("PINIT 0A"), std::string::npos) << d->errorReason();
  EXPECT_EQ(std::count(scu.commands.begin(), scu.commands.end(), "PINIT:0A"), 1);
  // The unit was left at 9600 baud on the way out.
  EXPECT_EQ(scu.commands.back(), "COMM:00000");
  EXPECT_THROW(d->configure(), DeviceStateError);
  d->reset();
  EXPECT_EQ(d->state(), DeviceState::Unconfigured);
}

TEST_F(AuroraDriverTest, SilentUnitFailsStartUpWithinTheBoundedRetries) {
  scu.drop_next = 1000;
  const double t0 = clock.now_s();
  auto d = makeDriver();
  EXPECT_THROW(d->configure(), AuroraError);
  const double elapsed = clock.now_s() - t0;
  // Reset wait + 3 INIT attempts and the drains between them; nothing close to NDI's 5 s.
  const double bound = config.reset_timeout_s + 3 * config.init_timeout_s + 2 * 0.2 + 0.1;
  EXPECT_LE(elapsed, bound);
  EXPECT_GE(elapsed, config.reset_timeout_s + 3 * config.init_timeout_s);
  EXPECT_NE(d->errorReason().find("no valid reply to INIT after 3 attempts"), std::string::npos) << d->errorReason();
}

TEST_F(AuroraDriverTest, NoSensorPluggedInIsAClearStartUpError) {
  for (auto& s : scu.sensors) s.occupied = false;
  auto d = makeDriver();
  EXPECT_THROW(d->configure(), AuroraError);
  EXPECT_NE(d->errorReason().find("plugged in"), std::string::npos);
}

TEST_F(AuroraDriverTest, OlderFirmwareWithoutPortLocationStillConfigures) {
  scu.supports_port_location = false;
  auto d = makeDriver();
  d->configure();
  ASSERT_EQ(d->tools().size(), 3u);
  EXPECT_FALSE(d->tools()[0].location.has_value());
}

TEST_F(AuroraDriverTest, PollingIsRefusedBeforeTrackingStarts) {
  auto d = makeDriver();
  EXPECT_THROW(d->poll(), DeviceStateError);
  d->configure();
  EXPECT_THROW(d->poll(), DeviceStateError);
}

TEST_F(AuroraDriverTest, BinaryPollGivesEveryHandleWithPoseFrameNumberAndFreshness) {
  scu.sensors[1].missing = true;
  scu.sensors[2].extra_port_status = 0x40;
  auto d = startTracking();
  const PollResult r = d->poll();
  ASSERT_EQ(r.status, PollStatus::Frame) << r.problem;
  EXPECT_EQ(scu.commands.back(), "BX:0801");
  ASSERT_EQ(r.frame.reply.records.size(), 3u);
  const auto* base = r.frame.reply.find(0x0A);
  ASSERT_TRUE(base && base->pose);
  EXPECT_NEAR(base->pose->position_mm.x(), 10.0, 1e-5);
  EXPECT_TRUE(base->trackedInVolume());
  const auto* tip = r.frame.reply.find(0x0B);
  ASSERT_TRUE(tip);
  EXPECT_EQ(tip->status, aurora::HandleStatus::Missing);
  EXPECT_FALSE(tip->pose);
  const auto* ref = r.frame.reply.find(0x0C);
  ASSERT_TRUE(ref);
  EXPECT_TRUE(ref->outOfVolume());
  EXPECT_FALSE(ref->trackedInVolume());
  EXPECT_EQ(r.frame.frame_number, 0x100u);
  EXPECT_TRUE(r.frame.fresh);
  EXPECT_DOUBLE_EQ(r.frame.host_time_s, clock.now_s());
}

TEST_F(AuroraDriverTest, TextPollParsesTheSameFrame) {
  config.reply_format = AuroraReplyFormat::Text;
  auto d = startTracking();
  const PollResult r = d->poll();
  ASSERT_EQ(r.status, PollStatus::Frame) << r.problem;
  EXPECT_EQ(scu.commands.back(), "TX:0801");
  ASSERT_EQ(r.frame.reply.records.size(), 3u);
  EXPECT_NEAR(r.frame.reply.find(0x0C)->pose->position_mm.x(), 30.0, 1e-9);
}

TEST_F(AuroraDriverTest, RepeatedFrameNumberMarksEveryRecordStale) {
  auto d = startTracking();
  ASSERT_EQ(d->poll().status, PollStatus::Frame);
  scu.advance_frame = false;
  const PollResult second = d->poll();  // frame 0x101
  ASSERT_EQ(second.status, PollStatus::Frame);
  EXPECT_TRUE(second.frame.fresh);
  const PollResult repeat = d->poll();  // 0x101 again
  ASSERT_EQ(repeat.status, PollStatus::Frame);
  EXPECT_FALSE(repeat.frame.fresh);
  for (const auto& rec : repeat.frame.reply.records) {
    EXPECT_TRUE(rec.stale);
    EXPECT_FALSE(rec.trackedInVolume());
  }
}

TEST_F(AuroraDriverTest, FrameCounterWrapIsStillFresh) {
  scu.frame = 0xFFFFFFFF;
  auto d = startTracking();
  ASSERT_TRUE(d->poll().frame.fresh);
  const PollResult wrapped = d->poll();  // frame 0
  ASSERT_EQ(wrapped.status, PollStatus::Frame);
  EXPECT_EQ(wrapped.frame.frame_number, 0u);
  EXPECT_TRUE(wrapped.frame.fresh);
  EXPECT_FALSE(wrapped.frame.reply.records[0].stale);
}

TEST_F(AuroraDriverTest, CorruptTrackingReplyDropsOneFrameAndTheNextPollResynchronizes) {
  auto d = startTracking();
  scu.corrupt_next = 1;
  const PollResult bad = d->poll();
  EXPECT_EQ(bad.status, PollStatus::BadReply);
  EXPECT_NE(bad.problem.find("CRC"), std::string::npos) << bad.problem;
  scu.garbage_before_next = std::string("\x01\xFE\x0D garbage", 11);
  const PollResult good = d->poll();
  ASSERT_EQ(good.status, PollStatus::Frame) << good.problem;
  EXPECT_EQ(d->stats().frames_bad, 1u);
  EXPECT_EQ(d->stats().frames_ok, 1u);
  EXPECT_GE(d->stats().garbage_bytes, 11u);
  EXPECT_EQ(d->stats().consecutive_bad, 0);
}

TEST_F(AuroraDriverTest, PollTimeoutIsBoundedByTheTrackingDeadline) {
  auto d = startTracking();
  scu.drop_next = 1;
  const double t0 = clock.now_s();
  const PollResult r = d->poll();
  EXPECT_EQ(r.status, PollStatus::Timeout);
  const double elapsed = clock.now_s() - t0;
  EXPECT_NEAR(elapsed, d->trackingReplyTimeout_s(), 1e-6);
  // 50 ms + the bytes of 3 BX records at 115200 baud.
  EXPECT_NEAR(d->trackingReplyTimeout_s(), 0.05 + (11 + 3 * 42 + 12) * 10.0 / 115200.0, 1e-9);
  EXPECT_EQ(d->poll().status, PollStatus::Frame);
}

TEST_F(AuroraDriverTest, TheTailOfALateReplyBeforeTheNextReplyIsSkippedNotCountedAsABadFrame) {
  // On a loaded host a TX reply can miss its deadline while still on the wire: its tail then
  // arrives after the next poll went out, just before that poll's own reply.
  config.reply_format = AuroraReplyFormat::Text;
  auto d = startTracking();
  scu.drop_next = 1;
  ASSERT_EQ(d->poll().status, PollStatus::Timeout);
  const std::string tail = "4-000016-005918-018755+00480000000310000BEEF\r";
  lines.back()->on_read = [this, tail, sent = false]() mutable {
    if (sent) return;
    sent = true;
    lines.back()->deliver(tail, 0.0);
  };
  const PollResult r = d->poll();
  ASSERT_EQ(r.status, PollStatus::Frame) << r.problem;
  EXPECT_EQ(d->stats().stale_tails_skipped, 1u);
  EXPECT_EQ(d->stats().frames_bad, 0u);
  EXPECT_GE(d->stats().garbage_bytes, tail.size());
}

TEST_F(AuroraDriverTest, AfterATimeoutTheNextPollReadsTheOwedReplyInsteadOfSendingASecondCommand) {
  // A device (or host) stalled past the deadline still answers the command it was sent. A second
  // command would queue a second reply behind it, and the polls after it would each read their
  // predecessor's reply until a discard caught up. So the poll after a timeout reads first.
  config.reply_format = AuroraReplyFormat::Text;
  auto d = startTracking();
  const std::size_t writes_before = lines.back()->writes.size();
  const std::uint64_t garbage_before = d->stats().garbage_bytes;
  reply_delay_s = d->trackingReplyTimeout_s() + 0.010;  // 10 ms past the deadline
  ASSERT_EQ(d->poll().status, PollStatus::Timeout);
  reply_delay_s = 0.002;
  const PollResult late = d->poll();
  ASSERT_EQ(late.status, PollStatus::Frame) << late.problem;
  EXPECT_TRUE(late.frame.late);
  EXPECT_EQ(lines.back()->writes.size(), writes_before + 1);  // still one command for one reply
  EXPECT_EQ(d->stats().late_replies_used, 1u);
  EXPECT_EQ(d->stats().consecutive_bad, 0);

  const PollResult next = d->poll();
  ASSERT_EQ(next.status, PollStatus::Frame) << next.problem;
  EXPECT_FALSE(next.frame.late);
  EXPECT_EQ(lines.back()->writes.size(), writes_before + 2);
  EXPECT_EQ(d->stats().stale_tails_skipped, 0u);
  EXPECT_EQ(d->stats().garbage_bytes, garbage_before);
}

TEST_F(AuroraDriverTest, AnOwedReplyThatNeverComesDelaysTheNextCommandByOneReplyTimeOnly) {
  auto d = startTracking();
  scu.drop_next = 1;  // the reply is lost, not late
  ASSERT_EQ(d->poll().status, PollStatus::Timeout);
  const std::size_t writes_before = lines.back()->writes.size();
  const double t0 = clock.now_s();
  const PollResult r = d->poll();
  ASSERT_EQ(r.status, PollStatus::Frame) << r.problem;
  EXPECT_FALSE(r.frame.late);
  EXPECT_EQ(lines.back()->writes.size(), writes_before + 1);
  // The wait: one BX reply of three tools on the wire at 115200 Bd plus 5 ms, then the exchange.
  const double reply_wire_s = (11 + 3 * 42) * 10.0 / 115200.0;
  EXPECT_LE(clock.now_s() - t0, 0.005 + reply_wire_s + reply_delay_s + 1e-9);
  EXPECT_EQ(d->stats().late_replies_used, 0u);
}

TEST_F(AuroraDriverTest, ACorruptReplyWithNothingAfterItIsStillABadFrameWithinTheResyncGrace) {
  config.reply_format = AuroraReplyFormat::Text;
  auto d = startTracking();
  scu.corrupt_next = 1;
  const double t0 = clock.now_s();
  const PollResult r = d->poll();
  EXPECT_EQ(r.status, PollStatus::BadReply);
  EXPECT_NE(r.problem.find("CRC"), std::string::npos) << r.problem;
  // It waited no longer than the reply deadline for a frame that might follow.
  EXPECT_LE(clock.now_s() - t0, d->trackingReplyTimeout_s() + 0.5 * 0.025 + 1e-9);
  EXPECT_EQ(d->stats().stale_tails_skipped, 0u);
}

TEST_F(AuroraDriverTest, ALateTrackingReplyAheadOfTheOkayToInitDoesNotFailTheReinitialisation) {
  // Re-initialising after tracking errors: a TX reply that missed its deadline is still on the
  // line when INIT goes out, and arrives just before INIT's OKAY.
  config.reply_format = AuroraReplyFormat::Text;
  bool sent = false;
  on_open = [this, &sent](FakeLine& l) {
    l.on_read = [this, &l, &sent] {
      if (sent || l.writes.empty() || l.writes.back().rfind("INIT", 0) != 0) return;
      sent = true;
      l.deliver(cathnav::devices::testing::asciiReply(scu.txReply()), 0.0);
    };
  };
  auto d = makeDriver();
  ASSERT_NO_THROW(d->configure());
  EXPECT_TRUE(sent);
  EXPECT_EQ(d->stats().stale_replies_skipped, 1u);
  d->activate();
  EXPECT_EQ(d->poll().status, PollStatus::Frame);
}

TEST_F(AuroraDriverTest, ErrorReplyToAPollIsABadFrameWithItsMeaning) {
  auto d = startTracking();
  scu.tracking = false;  // the unit dropped out of tracking mode
  const PollResult r = d->poll();
  EXPECT_EQ(r.status, PollStatus::BadReply);
  EXPECT_NE(r.problem.find("ERROR0C"), std::string::npos) << r.problem;
}

TEST_F(AuroraDriverTest, ThreeConsecutiveBadFramesPutTheDriverInError) {
  auto d = startTracking();
  scu.corrupt_next = 3;
  EXPECT_EQ(d->poll().status, PollStatus::BadReply);
  EXPECT_EQ(d->poll().status, PollStatus::BadReply);
  const PollResult third = d->poll();
  EXPECT_EQ(third.status, PollStatus::DeviceError);
  EXPECT_NE(third.problem.find("3 bad tracking replies in a row"), std::string::npos) << third.problem;
  EXPECT_EQ(d->state(), DeviceState::Error);
  EXPECT_THROW(d->poll(), DeviceStateError);
}

TEST_F(AuroraDriverTest, BadFrameRateAboveTenPercentOfTheWindowPutsTheDriverInError) {
  auto d = startTracking();
  int polls = 0;
  PollResult r;
  do {
    if (polls % 5 == 0) scu.corrupt_next = 1;  // 20 % bad, never two in a row
    r = d->poll();
    ++polls;
  } while (r.status != PollStatus::DeviceError && polls < 200);
  EXPECT_EQ(r.status, PollStatus::DeviceError);
  EXPECT_NE(r.problem.find("in the last 80 polls"), std::string::npos) << r.problem;
  EXPECT_EQ(polls, 41);  // the 9th bad frame, at poll 41
}

TEST_F(AuroraDriverTest, OnePercentCorruptionNeverPutsTheDriverInError) {
  auto d = startTracking();
  for (int i = 0; i < 2000; ++i) {
    if (i % 100 == 37) scu.corrupt_next = 1;
    const PollResult r = d->poll();
    ASSERT_NE(r.status, PollStatus::DeviceError) << "poll " << i << ": " << r.problem;
  }
  EXPECT_EQ(d->stats().frames_bad, 20u);
  EXPECT_EQ(d->stats().frames_ok, 1980u);
}

TEST_F(AuroraDriverTest, LineFailureDuringTrackingIsADeviceErrorNotACrash) {
  auto d = startTracking();
  lines.back()->hangUp();
  const PollResult r = d->poll();
  EXPECT_EQ(r.status, PollStatus::DeviceError);
  EXPECT_NE(r.problem.find("line failed"), std::string::npos) << r.problem;
  EXPECT_EQ(d->state(), DeviceState::Error);
  d->shutdown();
  EXPECT_EQ(d->state(), DeviceState::Unconfigured);
}

TEST_F(AuroraDriverTest, CleanCloseStopsTrackingAndReturnsTheUnitTo9600) {
  auto d = startTracking();
  ASSERT_EQ(d->poll().status, PollStatus::Frame);
  d->deactivate();
  EXPECT_EQ(scu.commands.back(), "TSTOP:");
  EXPECT_FALSE(scu.tracking);
  const auto line_alive = lines.back()->aliveFlag();
  d->cleanup();
  EXPECT_EQ(scu.commands.back(), "COMM:00000");
  EXPECT_EQ(scu.comm_codes.back(), '0');
  EXPECT_FALSE(*line_alive);  // closed and released
  EXPECT_EQ(d->state(), DeviceState::Unconfigured);
  // And it can start again from scratch.
  d->configure();
  EXPECT_EQ(d->state(), DeviceState::Inactive);
}

TEST_F(AuroraDriverTest, ShutdownFromTrackingSendsTstopThenComm00000) {
  auto d = startTracking();
  const std::size_t before = scu.commands.size();
  d->shutdown();
  ASSERT_EQ(scu.commands.size(), before + 2);
  EXPECT_EQ(scu.commands[before], "TSTOP:");
  EXPECT_EQ(scu.commands[before + 1], "COMM:00000");
  EXPECT_EQ(d->state(), DeviceState::Unconfigured);
}

TEST_F(AuroraDriverTest, HotPlugRescanEnablesANewToolAndResumesTracking) {
  scu.sensors[2].occupied = false;
  auto d = startTracking();
  ASSERT_EQ(d->tools().size(), 2u);
  scu.sensors[2].occupied = true;
  d->rescanTools();
  EXPECT_EQ(d->tools().size(), 3u);
  EXPECT_TRUE(scu.tracking);
  const PollResult r = d->poll();
  ASSERT_EQ(r.status, PollStatus::Frame);
  EXPECT_EQ(r.frame.reply.records.size(), 3u);
}

TEST(AuroraDriverConfig, RejectsRatesLinuxCannotSetAndNonsenseFigures) {
  AuroraDriverConfig c;
  c.fast_baud = 14400;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.poll_rate_hz = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.tracking_timeout_s = -1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.max_bad_frames_in_window = 80;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_NO_THROW(AuroraDriverConfig{}.validate());
}
