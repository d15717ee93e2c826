// Specifications of the watchdogs and cross-checks, with times and values passed in: every
// threshold edge is tested just inside and just outside.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <algorithm>
#include <cmath>

#include "cathnav/app/device_error_policy.hpp"
#include "cathnav/app/safety_checks.hpp"

using namespace cathnav;
using namespace cathnav::app;
using ::testing::HasSubstr;

// ---- FrameWatchdog (R4) ---------------------------------------------------------------------

TEST(FrameWatchdog, WhenFramesAdvanceEvery25ms_ItNeverTrips) {
  FrameWatchdog w(0.1);
  w.arm(0.0);
  for (int i = 1; i <= 40; ++i) {
    const double t = 0.025 * i;
    EXPECT_TRUE(w.onFrame(static_cast<std::uint32_t>(i), t));
    EXPECT_FALSE(w.stale(t + 0.0249));
  }
}

TEST(FrameWatchdog, WhenTrackerFrameIsStale_ItTripsAfterFourFrames) {
  FrameWatchdog w(0.1);
  w.arm(0.0);
  ASSERT_TRUE(w.onFrame(7, 1.000));
  // The same frame number again is no new data, however recent the host time.
  EXPECT_FALSE(w.onFrame(7, 1.025));
  EXPECT_FALSE(w.onFrame(7, 1.050));
  EXPECT_FALSE(w.onFrame(7, 1.075));
  EXPECT_FALSE(w.stale(1.0999));
  EXPECT_TRUE(w.stale(1.1001));
  EXPECT_EQ(w.repeatedFrames(), 3u);
  EXPECT_NEAR(w.deadline_s(), 1.1, 1e-12);
  // A fresh frame clears it.
  EXPECT_TRUE(w.onFrame(8, 1.2));
  EXPECT_FALSE(w.stale(1.25));
}

TEST(FrameWatchdog, ATrackerThatNeverDeliversTripsOnePeriodAfterArming) {
  FrameWatchdog w(0.1);
  w.arm(5.0);
  EXPECT_FALSE(w.stale(5.1));
  EXPECT_TRUE(w.stale(5.1001));
}

TEST(FrameWatchdog, BackwardFrameNumbersAreNewDataButCounted_WrapIsForward) {
  FrameWatchdog w(0.1);
  w.arm(0.0);
  EXPECT_TRUE(w.onFrame(0xFFFFFFFEu, 0.0));
  EXPECT_TRUE(w.onFrame(1u, 0.025));  // wrapped: 0xFFFFFFFF and 0 skipped
  EXPECT_EQ(w.skippedFrames(), 2u);
  EXPECT_EQ(w.backwardJumps(), 0u);
  EXPECT_TRUE(w.onFrame(0u, 0.05));   // one step back: tracker re-initialised
  EXPECT_EQ(w.backwardJumps(), 1u);
}

TEST(FrameWatchdog, AHostTimeThatJumpsBackDoesNotShortenTheWindow) {
  FrameWatchdog w(0.1);
  w.arm(0.0);
  w.onFrame(1, 1.0);
  w.onFrame(2, 0.5);  // clock glitch: must not make the watchdog think the last fresh frame was at 0.5
  EXPECT_FALSE(w.stale(1.05));
  EXPECT_TRUE(w.stale(1.11));
}

TEST(FrameWatchdog, ANonPositivePeriodIsRejected) {
  EXPECT_THROW(FrameWatchdog(0.0), std::invalid_argument);
  EXPECT_THROW(FrameWatchdog(-1.0), std::invalid_argument);
}

// ---- TrackingQualityMonitor ----------------------------------------------------------------

namespace {
PoseFrame goodFrame(double rms = 0.1) {
  PoseFrame f;
  for (auto& s : f.sensors) {
    s.status = SensorStatus::Ok;
    s.rms_error = rms;
  }
  return f;
}
constexpr std::array<bool, 3> kShaftOnly{true, true, false};
constexpr std::array<bool, 3> kAllThree{true, true, true};
QualityThresholds thresholds() { return {0.5, 1.0, 1.0, 0.3}; }
}  // namespace

TEST(TrackingQuality, AllSensorsOkAndQuietIsFullSpeed) {
  TrackingQualityMonitor m(thresholds());
  const auto v = m.evaluate(goodFrame(), kAllThree, 0.0);
  EXPECT_EQ(v.level, QualityLevel::Good);
  EXPECT_DOUBLE_EQ(v.speed_scale, 1.0);
  EXPECT_TRUE(v.reason.empty());
}

TEST(TrackingQuality, AOneFrameDropoutIsTolerated_ASensorMissingFor100msPausesAndSaysWhich) {
  TrackingQualityMonitor m(thresholds());
  auto f = goodFrame();
  f.sensor(SensorRole::Tip).status = SensorStatus::Missing;
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 0.0).level, QualityLevel::Good);
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 0.0999).level, QualityLevel::Good);
  // Back for one frame: the dropout timer restarts.
  EXPECT_EQ(m.evaluate(goodFrame(), kShaftOnly, 0.12).level, QualityLevel::Good);
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 0.15).level, QualityLevel::Good);
  const auto v = m.evaluate(f, kShaftOnly, 0.2501);
  EXPECT_EQ(v.level, QualityLevel::NotTracked);
  EXPECT_DOUBLE_EQ(v.speed_scale, 0.0);
  ASSERT_TRUE(v.worst_sensor);
  EXPECT_EQ(*v.worst_sensor, SensorRole::Tip);
  EXPECT_THAT(v.reason, HasSubstr("tip sensor MISSING"));
  EXPECT_FALSE(f.usablePose(SensorRole::Tip).has_value());  // never a default pose
}

TEST(TrackingQuality, AReferenceSensorOutOfVolumeMattersOnlyWhenItGivesTheTarget) {
  TrackingQualityMonitor m(thresholds());
  auto f = goodFrame();
  f.sensor(SensorRole::Reference).status = SensorStatus::OutOfVolume;
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 0.0).level, QualityLevel::Good);
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 1.0).level, QualityLevel::Good);
  m.evaluate(f, kAllThree, 1.0);
  const auto v = m.evaluate(f, kAllThree, 1.1);
  EXPECT_EQ(v.level, QualityLevel::NotTracked);
  EXPECT_THAT(v.reason, HasSubstr("reference sensor out of volume"));
}

TEST(TrackingQuality, RmsAboveTheSlowThresholdSlowsAndAboveTheStopThresholdStops) {
  TrackingQualityMonitor m(thresholds());
  auto f = goodFrame();
  f.sensor(SensorRole::Base).rms_error = 0.5;  // at the threshold: still good
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 0.0).level, QualityLevel::Good);
  f.sensor(SensorRole::Base).rms_error = 0.51;
  auto v = m.evaluate(f, kShaftOnly, 0.0);
  EXPECT_EQ(v.level, QualityLevel::Slow);
  EXPECT_DOUBLE_EQ(v.speed_scale, 0.3);
  EXPECT_THAT(v.reason, HasSubstr("base sensor RMS error 0.51 above the slow threshold"));
  f.sensor(SensorRole::Base).rms_error = 1.01;
  v = m.evaluate(f, kShaftOnly, 0.0);
  EXPECT_EQ(v.level, QualityLevel::Stop);
  EXPECT_DOUBLE_EQ(v.speed_scale, 0.0);
  EXPECT_THAT(v.reason, HasSubstr("stop threshold"));
}

TEST(TrackingQuality, PartiallyOutOfVolumeSlowsFirstThenStopsAfterTheConfiguredTime) {
  TrackingQualityMonitor m(thresholds());
  auto f = goodFrame();
  f.sensor(SensorRole::Tip).status = SensorStatus::PartiallyOutOfVolume;
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 10.0).level, QualityLevel::Slow);
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 10.99).level, QualityLevel::Slow);
  const auto v = m.evaluate(f, kShaftOnly, 11.0);
  EXPECT_EQ(v.level, QualityLevel::Stop);
  EXPECT_THAT(v.reason, HasSubstr("tip sensor partially out of volume for 1.00 s: stopped"));
  // Back inside: the timer restarts from zero.
  EXPECT_EQ(m.evaluate(goodFrame(), kShaftOnly, 11.1).level, QualityLevel::Good);
  EXPECT_EQ(m.evaluate(f, kShaftOnly, 11.2).level, QualityLevel::Slow);
}

TEST(TrackingQuality, TheWorstSensorDecides) {
  TrackingQualityMonitor m(thresholds());
  auto f = goodFrame();
  f.sensor(SensorRole::Base).rms_error = 0.7;               // slow
  f.sensor(SensorRole::Tip).status = SensorStatus::Missing;  // not tracked
  m.evaluate(f, kShaftOnly, 0.0);
  const auto v = m.evaluate(f, kShaftOnly, 0.1);
  EXPECT_EQ(v.level, QualityLevel::NotTracked);
  EXPECT_EQ(*v.worst_sensor, SensorRole::Tip);
}

TEST(TrackingQuality, InconsistentThresholdsAreRejected) {
  EXPECT_THROW(TrackingQualityMonitor({1.0, 0.5, 1.0, 0.3}), std::invalid_argument);
  EXPECT_THROW(TrackingQualityMonitor({0.5, 1.0, 0.0, 0.3}), std::invalid_argument);
  EXPECT_THROW(TrackingQualityMonitor({0.5, 1.0, 1.0, 0.0}), std::invalid_argument);
  EXPECT_THROW(TrackingQualityMonitor({0.5, 1.0, 1.0, 0.3, -0.1}), std::invalid_argument);
}

// ---- completion deadline (R1) ----------------------------------------------------------------

TEST(CompletionDeadline, IsStartPlusExpectedDurationWithBothMargins) {
  EXPECT_NEAR(completionDeadline_s(10.0, 2.0, 0.3, 0.25), 10.0 + 2.5 + 0.3, 1e-12);
  EXPECT_NEAR(completionDeadline_s(0.0, 0.0, 0.3, 0.25), 0.3, 1e-12);
  EXPECT_THROW(completionDeadline_s(0.0, -1.0, 0.3, 0.25), std::invalid_argument);
}

// ---- FollowingErrorCheck (R8) ----------------------------------------------------------------

namespace {
model::HandlePosition hp(double t, double w, double k) { return {t, w, k}; }
constexpr std::array<bool, 3> kAllValid{true, true, true};
}  // namespace

TEST(FollowingError, AnErrorBelowTheDistanceNeverTrips) {
  FollowingErrorCheck c({1.0, 2.0, 0.5}, 0.1);
  for (int i = 0; i < 100; ++i) {
    EXPECT_FALSE(c.update(0.01 * i, hp(10.99, 20, 5), hp(10.0, 21.99, 5.49), kAllValid));
  }
}

TEST(FollowingError, WhenAnAxisStalls_ItTripsAfterTheLatencyNamingTheAxis) {
  FollowingErrorCheck c({1.0, 2.0, 0.5}, 0.1);
  EXPECT_FALSE(c.update(1.00, hp(0, 0, 2.0), hp(0, 0, 1.4), kAllValid));  // knob 0.6° apart: timer starts
  EXPECT_FALSE(c.update(1.05, hp(0, 0, 2.0), hp(0, 0, 1.4), kAllValid));
  EXPECT_FALSE(c.update(1.0999, hp(0, 0, 2.0), hp(0, 0, 1.4), kAllValid));  // just inside the latency
  const auto trip = c.update(1.11, hp(0, 0, 2.0), hp(0, 0, 1.4), kAllValid);
  ASSERT_TRUE(trip);
  EXPECT_EQ(trip->axis, model::Axis::Knob);
  EXPECT_NEAR(trip->error_units, 0.6, 1e-12);
  EXPECT_NEAR(trip->duration_s, 0.11, 1e-12);
}

TEST(FollowingError, ABriefExcursionResetsTheTimer) {
  FollowingErrorCheck c({1.0, 2.0, 0.5}, 0.1);
  EXPECT_FALSE(c.update(0.00, hp(2.0, 0, 0), hp(0.5, 0, 0), kAllValid));
  EXPECT_FALSE(c.update(0.08, hp(2.0, 0, 0), hp(1.5, 0, 0), kAllValid));  // caught up
  EXPECT_FALSE(c.update(0.10, hp(2.0, 0, 0), hp(0.5, 0, 0), kAllValid));
  EXPECT_FALSE(c.update(0.19, hp(2.0, 0, 0), hp(0.5, 0, 0), kAllValid));
  EXPECT_TRUE(c.update(0.21, hp(2.0, 0, 0), hp(0.5, 0, 0), kAllValid));
}

TEST(FollowingError, AnAxisWithoutFreshReadingsNeitherStartsNorClearsItsTimer) {
  FollowingErrorCheck c({1.0, 2.0, 0.5}, 0.1);
  const std::array<bool, 3> knob_unreadable{true, true, false};
  EXPECT_FALSE(c.update(0.0, hp(0, 0, 3), hp(0, 0, 0), kAllValid));
  EXPECT_FALSE(c.update(0.05, hp(0, 0, 0), hp(0, 0, 0), knob_unreadable));  // ignored
  EXPECT_TRUE(c.update(0.2, hp(0, 0, 3), hp(0, 0, 0), kAllValid));
}

// ---- TipAgreementCheck (R9) ------------------------------------------------------------------

TEST(TipAgreement, InsideTheBoundItAgrees_OutsideItHoldsThenFaults) {
  TipAgreementCheck c(15.0, 0.5);
  const Eigen::Vector3d p(10, 20, 30);
  EXPECT_EQ(c.update(0.0, p, p + Eigen::Vector3d(15.0, 0, 0)), TipAgreement::Agree);
  EXPECT_EQ(c.update(1.0, p, p + Eigen::Vector3d(0, 15.01, 0)), TipAgreement::Hold);
  EXPECT_NEAR(c.lastDistance_mm(), 15.01, 1e-9);
  EXPECT_EQ(c.update(1.5, p, p + Eigen::Vector3d(0, 15.01, 0)), TipAgreement::Hold);
  EXPECT_EQ(c.update(1.51, p, p + Eigen::Vector3d(0, 15.01, 0)), TipAgreement::Fault);
  EXPECT_EQ(c.update(1.6, p, p), TipAgreement::Agree);
}

TEST(TipAgreement, ANonFinitePredictionIsADisagreement) {
  TipAgreementCheck c(15.0, 0.5);
  const Eigen::Vector3d p(0, 0, 0);
  EXPECT_EQ(c.update(0.0, p, Eigen::Vector3d(std::nan(""), 0, 0)), TipAgreement::Hold);
}

// ---- DeviceErrorPolicy (R14) -----------------------------------------------------------------

TEST(DeviceErrorPolicy, TheFirstErrorReinitialisesASecondWithinTheWindowStaysDown) {
  DeviceErrorPolicy p(30.0);
  EXPECT_EQ(p.onError(100.0, "EIO"), ErrorOutcome::Reinitialize);
  EXPECT_FALSE(p.down());
  EXPECT_EQ(p.onError(129.9, "EIO again"), ErrorOutcome::StayDown);
  EXPECT_TRUE(p.down());
  EXPECT_EQ(p.lastError(), "EIO again");
  // Still down, whatever time passes, until the operator acts.
  EXPECT_EQ(p.onError(1000.0, "x"), ErrorOutcome::StayDown);
  p.operatorReset();
  EXPECT_FALSE(p.down());
  EXPECT_EQ(p.onError(1001.0, "y"), ErrorOutcome::Reinitialize);
  EXPECT_EQ(p.errorCount(), 4u);
}

TEST(DeviceErrorPolicy, ErrorsFurtherApartThanTheWindowEachReinitialise) {
  DeviceErrorPolicy p(30.0);
  EXPECT_EQ(p.onError(0.0, "a"), ErrorOutcome::Reinitialize);
  EXPECT_EQ(p.onError(30.0, "b"), ErrorOutcome::Reinitialize);
  EXPECT_EQ(p.onError(60.5, "c"), ErrorOutcome::Reinitialize);
}

// ---- FrameClockEstimate (AuroraThread's lock on the tracker's frame clock) --------------------

#include "cathnav/app/aurora_thread.hpp"

namespace {
/// A tracker whose tick n is at phase + n·period: the frame current at request time r.
std::uint32_t frameAt(double r, double phase, double period) { return static_cast<std::uint32_t>(std::floor((r - phase) / period)); }
}  // namespace

TEST(FrameClockEstimate, LocksOntoTheTickWithinItsResolutionAndThenNeverRepeats) {
  const double period = 0.025, phase = 0.0137, resolution = 0.002;
  FrameClockEstimate est(period, resolution);
  double r = 1.0;
  std::uint32_t last = 0;
  int repeats = 0, skips = 0;
  std::vector<double> delays;  // how long after its tick each new frame was fetched
  est.onFresh(last = frameAt(r, phase, period), r);
  for (int i = 0; i < 200; ++i) {
    r = est.nextRequest_s();
    std::uint32_t n = frameAt(r, phase, period);
    while (n == last) {  // repeat: retry 23 ms later (reply time + retry delay)
      ++repeats;
      est.onRepeat(n, r);
      r += 0.023;
      n = frameAt(r, phase, period);
    }
    if (n != last + 1) ++skips;
    est.onFresh(n, r);
    delays.push_back(r - (phase + n * period));
    last = n;
  }
  EXPECT_EQ(skips, 0);
  EXPECT_LE(repeats, 8);  // the bisection's probes, at the start only
  // After the first ten frames every frame is fetched within the resolution of its tick.
  for (std::size_t i = 10; i < delays.size(); ++i) {
    ASSERT_GE(delays[i], 0.0);
    ASSERT_LE(delays[i], resolution) << "frame " << i;
  }
}

TEST(FrameClockEstimate, AContradictionRestartsTheEstimateInsteadOfWaitingForever) {
  FrameClockEstimate est(0.025, 0.002);
  est.onFresh(10, 1.0);  // tick 11 in (1.0, 1.025]
  est.onRepeat(10, 1.030);  // still frame 10 after the latest possible tick: the clocks drifted
  EXPECT_NEAR(est.earliest_s(), 1.030, 1e-12);
  EXPECT_NEAR(est.latest_s(), 1.055, 1e-12);
  est.onFresh(11, 1.040);
  EXPECT_GE(est.nextRequest_s(), 1.040);
}

namespace {
/// AuroraThread's poller against a model SCU. The SCU takes the frame current `taken_after_s`
/// after a request goes out, and the reply's last byte arrives `wire_s` after it (a TX:0801 poll
/// for three tools at 115200 Bd: 0.7 ms and 19.5 ms by the wire; the GUI soaks measured
/// exchanges of 22.4-23.4 ms, with the frame taken about 1.2 ms in). The poller requests at the
/// estimate's time (or as soon as the line is free). After a repeat it retries 3 ms after the
/// reply, or with `retry_at_once_when_due` as AuroraThread does: at once when the lock says the
/// tick has come by then. About every 80 frames it is disturbed: the estimate is reset, and the
/// next frame is either seeded with a request time `seed_error_s` later than the moment its frame
/// was taken (what a reply read after a timeout does when its own request time is used) or, with
/// 0, not seeded (the next exchange goes out at once and seeds the lock).
struct PollerModel {
  double wire_s = 0.0195;
  double taken_after_s = 0.0007;
  double seed_error_s = 0.0;
  bool retry_at_once_when_due = true;
};

int skippedFrames(const PollerModel& m) {
  const double period = 0.025, phase = 0.0137, retry = 0.003;
  auto frameAt = [&](double r) { return static_cast<std::uint32_t>(std::floor((r + m.taken_after_s - phase) / period)); };
  FrameClockEstimate est(period, 0.002);
  double r = 1.0;
  std::uint32_t last = frameAt(r);
  est.onFresh(last, r);
  double next = est.nextRequest_s(), line_free = r + m.wire_s;
  int skips = 0;
  for (int i = 0; i < 20000; ++i) {
    r = std::max(next, line_free);
    const std::uint32_t n = frameAt(r);
    line_free = r + m.wire_s;
    if (n == last) {
      est.onRepeat(n, r);
      next = m.retry_at_once_when_due ? std::max(line_free, std::min(line_free + retry, est.nextRequest_s()))
                                      : line_free + retry;
      continue;
    }
    skips += static_cast<int>(n - last - 1);
    last = n;
    if (i % 80 == 79) {
      est.reset();
      if (m.seed_error_s > 0.0) {
        est.onFresh(n, r + m.seed_error_s);
        next = est.nextRequest_s();
      } else {
        next = line_free;
      }
      continue;
    }
    est.onFresh(n, r);
    next = est.nextRequest_s();
  }
  return skips;
}
}  // namespace

TEST(FrameClockEstimate, WithAnExchangeOfNearlyAFrameARetryAtOnceWhenTheTickIsDueSkipsNone) {
  // The skips with no host stall before them in the session-18 soak all followed a repeat whose
  // lock put the tick just after the request: the fixed 3-ms retry went out after the next tick.
  // In this model: 457 skips in 20 000 frames with the fixed retry, none with the new one.
  PollerModel m;
  m.wire_s = 0.0234;
  m.taken_after_s = 0.0012;
  m.retry_at_once_when_due = false;
  EXPECT_GT(skippedFrames(m), 100);
  m.retry_at_once_when_due = true;
  EXPECT_EQ(skippedFrames(m), 0);
}

TEST(FrameClockEstimate, AfterAResetTheLockSeededByTheNextExchangeSkipsNoFrame) {
  EXPECT_EQ(skippedFrames(PollerModel{}), 0);
}

TEST(FrameClockEstimate, ALockSeededByALateRepliesRequestTimeSkipsFrames) {
  // Why AuroraThread does not feed a late reply (one owed to a timed-out poll) to the estimate:
  // its request time can be tens of ms after its frame was taken, and the lock then aims past a
  // tick. This is the single skip seen 80-300 ms after a timeout in the GUI soaks.
  PollerModel m;
  m.seed_error_s = 0.040;
  EXPECT_GT(skippedFrames(m), 100);
}

namespace {
/// A tracker that answers each poll from a script: frame number, request and reply times (the
/// clock is set to the reply time, as a real poll returns when its reply is read), or a timeout.
class ScriptedTracker final : public TrackerDevice {
 public:
  struct Reply {
    std::uint32_t frame = 0;  ///< 0: the poll times out
    double requested_s = 0.0, received_s = 0.0;
    bool late = false;
  };
  ScriptedTracker(VirtualClock& clock, std::vector<Reply> script) : clock_(clock), script_(std::move(script)) {}
  std::string name() const override { return "scripted"; }
  devices::DeviceState state() const override { return state_; }
  std::string errorReason() const override { return {}; }
  void configure() override { state_ = devices::DeviceState::Inactive; }
  void activate() override { state_ = devices::DeviceState::Active; }
  void deactivate() override { state_ = devices::DeviceState::Inactive; }
  void reset() override { state_ = devices::DeviceState::Unconfigured; }
  void shutdown() noexcept override { state_ = devices::DeviceState::Unconfigured; }
  double framePeriod_s() const override { return 0.025; }
  TrackerPoll poll() override {
    TrackerPoll p;
    const Reply r = script_.at(next_++);
    clock_.set(r.received_s);
    if (r.frame == 0) {
      p.status = TrackerPoll::Status::Timeout;
      return p;
    }
    p.status = TrackerPoll::Status::Frame;
    p.frame.frame_number = r.frame;
    p.frame.requested_s = r.requested_s;
    p.frame.received_s = r.received_s;
    p.frame.late_reply = r.late;
    return p;
  }

 private:
  VirtualClock& clock_;
  std::vector<Reply> script_;
  std::size_t next_ = 0;
  devices::DeviceState state_ = devices::DeviceState::Unconfigured;
};

std::vector<LogEvent> skipEvents(const FaultLog& log) {
  std::vector<LogEvent> out;
  for (const LogEvent& e : log.since(0)) {
    if (e.code == EventCode::TrackerFrameSkipped) out.push_back(e);
  }
  return out;
}
}  // namespace

TEST(AuroraThreadSkips, AFrameSkippedWithNoReplyLostIsLoggedWithTheTimingOfTheExchanges) {
  VirtualClock clock(10.0);
  ScriptedTracker tracker(clock, {{100, 10.000, 10.0195},
                                  {101, 10.025, 10.0445},
                                  {103, 10.0755, 10.1020},  // 102 skipped: this reply took 26.5 ms
                                  {104, 10.1020, 10.1215}});
  LatestValueBuffer<PoseFrame> frames;
  LatestValueBuffer<TrackerStatus> status;
  FaultLog log;
  AuroraThreadOptions opt;
  opt.realtime_priority = 0;
  AuroraThread thread(tracker, frames, status, log, clock, opt);
  ASSERT_TRUE(thread.startUp());
  for (int i = 0; i < 4; ++i) thread.pollOnce();
  const auto skips = skipEvents(log);
  ASSERT_EQ(skips.size(), 1u);
  const std::string& m = skips[0].message;
  EXPECT_THAT(m, HasSubstr("frame 102 not fetched (no reply lost)"));
  EXPECT_THAT(m, HasSubstr("this request at +50.5 ms, after an exchange of 19.5 ms"));  // from 101's request
  EXPECT_THAT(m, HasSubstr("this reply took 26.5 ms"));
  EXPECT_THAT(m, HasSubstr("the lock put the next tick in ("));
  EXPECT_STREQ(eventCodeName(skips[0].code), "tracker.frame_skipped");
}

TEST(AuroraThreadSkips, ARepeatWhoseTickHasComeByTheReplyIsRetriedAtOnce) {
  VirtualClock clock(10.0);
  ScriptedTracker tracker(clock, {{100, 10.000, 10.023},
                                  {101, 10.026, 10.049},     // tick 102 in (10.026, 10.050]
                                  {101, 10.049, 10.0724}});  // repeat: tick 102 in (10.049, 10.050]
  LatestValueBuffer<PoseFrame> frames;
  LatestValueBuffer<TrackerStatus> status;
  FaultLog log;
  AuroraThreadOptions opt;
  opt.realtime_priority = 0;
  AuroraThread thread(tracker, frames, status, log, clock, opt);
  ASSERT_TRUE(thread.startUp());
  thread.pollOnce();
  thread.pollOnce();
  const double due = thread.pollOnce();
  // The tick came 22 ms before this reply: waiting repeat_retry_s more would reach the next one.
  EXPECT_DOUBLE_EQ(due, clock.now_s());
  EXPECT_LT(due, clock.now_s() + opt.repeat_retry_s);
}

TEST(AuroraThreadSkips, ARepeatWhoseTickIsStillAheadWaitsAtMostTheRetryDelay) {
  VirtualClock clock(10.0);
  ScriptedTracker tracker(clock, {{100, 10.000, 10.002},
                                  {100, 10.002, 10.004}});  // a short exchange, tick 101 in (10.002, 10.025]
  LatestValueBuffer<PoseFrame> frames;
  LatestValueBuffer<TrackerStatus> status;
  FaultLog log;
  AuroraThreadOptions opt;
  opt.realtime_priority = 0;
  AuroraThread thread(tracker, frames, status, log, clock, opt);
  ASSERT_TRUE(thread.startUp());
  thread.pollOnce();
  const double due = thread.pollOnce();
  EXPECT_NEAR(due, clock.now_s() + opt.repeat_retry_s, 1e-9);
}

TEST(AuroraThreadSkips, ATimeoutsFrameIsNotASkip_AndAFrameMissedWhileTheLateReplyWasReadSaysSo) {
  // The timed-out poll's frame is already a rejected-timeout gap, and the owed reply read after
  // it is the stall's: neither is a skip. The frame that ticked while that late reply was read
  // is one, and the message says what came before it.
  VirtualClock clock(10.0);
  ScriptedTracker tracker(clock, {{200, 10.000, 10.0195},
                                  {0, 10.025, 10.075},                // timeout
                                  {202, 10.075, 10.080, true},        // the owed reply, late
                                  {204, 10.080, 10.0995},             // 203 went while it was read
                                  {205, 10.1045, 10.124}});
  LatestValueBuffer<PoseFrame> frames;
  LatestValueBuffer<TrackerStatus> status;
  FaultLog log;
  AuroraThreadOptions opt;
  opt.realtime_priority = 0;
  AuroraThread thread(tracker, frames, status, log, clock, opt);
  ASSERT_TRUE(thread.startUp());
  for (int i = 0; i < 5; ++i) thread.pollOnce();
  const auto skips = skipEvents(log);
  ASSERT_EQ(skips.size(), 1u);
  EXPECT_THAT(skips[0].message, HasSubstr("frame 203 not fetched"));
  EXPECT_THAT(skips[0].message, HasSubstr("(a late reply)"));
}

// ---- ControlTimingMonitor (R13) -------------------------------------------------------------

TEST(ControlTimingMonitor, RejectsANonPositivePeriodAFactorOfOneOrLessAndAWindowUnderTwoPeriods) {
  EXPECT_THROW(ControlTimingMonitor(0.0, 2.0, 1.0), std::invalid_argument);
  EXPECT_THROW(ControlTimingMonitor(0.025, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(ControlTimingMonitor(0.025, 2.0, 0.04), std::invalid_argument);
  EXPECT_THROW(ControlTimingMonitor(0.025, NAN, 1.0), std::invalid_argument);
  EXPECT_NO_THROW(ControlTimingMonitor(0.025, 2.0, 0.05));
}

TEST(ControlTimingMonitor, CyclesAtTheNominalRateNeverFault) {
  ControlTimingMonitor m(0.025, 2.0, 1.0);
  for (int i = 0; i < 400; ++i) EXPECT_FALSE(m.onCycle(0.025 * i)) << i;
  EXPECT_EQ(m.windowCycles(), 41u);
  EXPECT_NEAR(m.averagePeriod_s(), 0.025, 1e-12);
}

TEST(ControlTimingMonitor, FaultsOnlyOnceTheFullWindowAveragesAboveTwiceNominal) {
  ControlTimingMonitor m(0.025, 2.0, 1.0);  // 40 periods
  // 51 ms apart: just above the 50 ms limit. The first 40 cycles fill the window silently.
  double t = 0.0;
  for (int i = 0; i < 40; ++i, t += 0.051) EXPECT_FALSE(m.onCycle(t)) << i;
  EXPECT_TRUE(m.onCycle(t));
  EXPECT_NEAR(m.averagePeriod_s(), 0.051, 1e-9);
}

TEST(ControlTimingMonitor, AnAverageJustUnderTheLimitDoesNotFault_AndOneLateCycleIsNotEnough) {
  ControlTimingMonitor m(0.025, 2.0, 1.0);
  double t = 0.0;
  for (int i = 0; i < 200; ++i, t += 0.049) EXPECT_FALSE(m.onCycle(t)) << i;
  // One 400 ms gap among 25 ms cycles: the 40-period average is (39 × 25 + 400) / 40 ≈ 34 ms.
  ControlTimingMonitor n(0.025, 2.0, 1.0);
  t = 0.0;
  for (int i = 0; i < 100; ++i, t += 0.025) EXPECT_FALSE(n.onCycle(t));
  t += 0.4;
  for (int i = 0; i < 100; ++i, t += 0.025) EXPECT_FALSE(n.onCycle(t)) << i;
}

TEST(ControlTimingMonitor, ASustainedSlowdownFaultsWithinOneWindowOfItsStart) {
  ControlTimingMonitor m(0.025, 2.0, 1.0);
  double t = 0.0;
  for (int i = 0; i < 100; ++i, t += 0.025) ASSERT_FALSE(m.onCycle(t));
  // From here 100 ms apart: the average passes 50 ms once more than a third of the window is slow.
  int slow_cycles = 0;
  bool fault = false;
  while (!fault && slow_cycles < 100) {
    t += 0.1;
    ++slow_cycles;
    fault = m.onCycle(t);
  }
  EXPECT_TRUE(fault);
  // (40 − k) × 25 + k × 100 > 40 × 50 ⇔ k > 13.3
  EXPECT_EQ(slow_cycles, 14);
}

TEST(ControlTimingMonitor, ResetForgetsTheHistory_SoATrackerGapDoesNotCountAgainstTheLoop) {
  ControlTimingMonitor m(0.025, 2.0, 1.0);
  double t = 0.0;
  for (int i = 0; i < 30; ++i, t += 0.1) ASSERT_FALSE(m.onCycle(t));  // slow, but the window is not full yet
  m.reset();
  EXPECT_EQ(m.averagePeriod_s(), 0.0);
  for (int i = 0; i < 200; ++i, t += 0.025) EXPECT_FALSE(m.onCycle(t)) << i;
}
