#include "cathnav/common/realtime.hpp"
#include "cathnav/app/aurora_thread.hpp"

#include <algorithm>
#include <chrono>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace cathnav::app {

FrameClockEstimate::FrameClockEstimate(double period_s, double resolution_s)
    : period_s_(period_s), resolution_s_(resolution_s) {
  if (!(period_s_ > 0.0) || !(resolution_s_ > 0.0)) throw std::invalid_argument("FrameClockEstimate: period and resolution must be > 0");
}

void FrameClockEstimate::onFresh(std::uint32_t frame_number, double request_s) {
  const std::uint32_t step = frame_number - last_frame_;
  if (!have_ || step == 0 || step >= 1000) {  // first frame, a restart or a jump: start afresh
    have_ = true;
    last_frame_ = frame_number;
    lo_ = request_s;
    hi_ = request_s + period_s_;
    return;
  }
  const double shift = period_s_ * static_cast<double>(step);
  // The bounds were for tick last+1; tick n+1 is `step` periods later.
  const double lo = std::max(lo_ + shift, request_s);
  const double hi = std::min(hi_ + shift, request_s + period_s_);
  last_frame_ = frame_number;
  if (lo > hi) {  // the bounds contradict each other: the clocks drifted apart
    lo_ = request_s;
    hi_ = request_s + period_s_;
  } else {
    lo_ = lo;
    hi_ = hi;
  }
}

void FrameClockEstimate::onRepeat(std::uint32_t frame_number, double request_s) {
  if (!have_ || frame_number != last_frame_) return;
  if (request_s > hi_) {  // the tick should have come by now: drift
    lo_ = request_s;
    hi_ = request_s + period_s_;
    return;
  }
  lo_ = std::max(lo_, request_s);
}

double FrameClockEstimate::nextRequest_s() const {
  if (hi_ - lo_ > resolution_s_) return 0.5 * (lo_ + hi_);
  return hi_ + 0.25 * resolution_s_;
}

AuroraThread::AuroraThread(TrackerDevice& tracker, LatestValueBuffer<PoseFrame>& frames_out,
                           LatestValueBuffer<TrackerStatus>& status_out, FaultLog& log, const Clock& clock,
                           AuroraThreadOptions options, SessionSink* sink)
    : tracker_(tracker),
      frames_out_(frames_out),
      status_out_(status_out),
      log_(log),
      clock_(clock),
      options_(options),
      sink_(sink),
      policy_(options.error_repeat_window_s) {}

AuroraThread::~AuroraThread() { stop(); }

void AuroraThread::start() {
  if (thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    quit_ = false;
  }
  thread_ = std::thread([this] {
    const RealtimeRequest rt = requestRealtimePriority(options_.realtime_priority);
    logEvent(EventSeverity::Info, EventCode::ThreadScheduling, "tracker thread: " + rt.detail);
    startUp();
    for (;;) {
      {
        std::lock_guard<std::mutex> lock(wake_mutex_);
        if (quit_) break;
      }
      sleepUntil(pollOnce());
    }
    tracker_.shutdown();
    publishStatus();
  });
}

void AuroraThread::stop() {
  if (!thread_.joinable()) return;
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    quit_ = true;
  }
  wake_.notify_all();
  thread_.join();
}

void AuroraThread::requestDeviceReset() {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    want_reset_ = true;
  }
  wake_.notify_all();
}

void AuroraThread::requestTracking(bool on) {
  {
    std::lock_guard<std::mutex> lock(wake_mutex_);
    if (want_tracking_ == on) return;
    want_tracking_ = on;
    tracking_change_ = true;
  }
  wake_.notify_all();
}

void AuroraThread::sleepUntil(double t_s) {
  const double dt = t_s - clock_.now_s();
  if (dt <= 0.0) return;
  std::unique_lock<std::mutex> lock(wake_mutex_);
  wake_.wait_for(lock, std::chrono::duration<double>(dt), [&] { return quit_ || want_reset_ || tracking_change_; });
}

void AuroraThread::logEvent(EventSeverity sev, EventCode code, const std::string& msg) {
  log_.append(clock_.now_s(), sev, EventSource::Tracker, code, msg);
}

void AuroraThread::rememberExchange(const PoseFrame& f) {
  last_exchange_ = Exchange{f.requested_s, f.received_s, f.late_reply, frame_clock_->earliest_s(), frame_clock_->latest_s(),
                            frame_clock_->nextRequest_s()};
}

void AuroraThread::logSkip(const PoseFrame& f, std::uint32_t missed) {
  // Times in ms after the previous exchange's request, so the lines of a soak compare at a glance.
  std::ostringstream m;
  m << std::fixed << std::setprecision(1);
  const std::uint32_t first = *last_frame_number_ + 1;
  m << "frame " << first;
  if (missed > 1) m << "-" << first + missed - 1;
  m << " not fetched (no reply lost): ";
  if (last_exchange_) {
    const Exchange& e = *last_exchange_;
    auto ms = [&](double t) { return 1000.0 * (t - e.requested_s); };
    m << "this request at +" << ms(f.requested_s) << " ms, after an exchange of " << ms(e.received_s) << " ms"
      << (e.late ? " (a late reply)" : "") << "; the lock put the next tick in (" << ms(e.lock_lo_s) << ", "
      << ms(e.lock_hi_s) << "] and aimed at +" << ms(e.aim_s) << " ms; this reply took "
      << 1000.0 * (f.received_s - f.requested_s) << " ms";
  } else {
    m << "no earlier exchange to compare with";
  }
  logEvent(EventSeverity::Info, EventCode::TrackerFrameSkipped, m.str());
}

void AuroraThread::publishStatus() {
  TrackerStatus s;
  s.updated_s = clock_.now_s();
  s.name = tracker_.name();
  s.device = tracker_.state();
  s.down = policy_.down();
  s.stopped_by_operator = stopped_by_operator_;
  s.health = health_;
  status_out_.publish(std::move(s));
}

bool AuroraThread::startUp() { return bringUp(); }

bool AuroraThread::bringUp() {
  try {
    if (tracker_.state() == devices::DeviceState::Error) tracker_.reset();
    if (tracker_.state() == devices::DeviceState::Unconfigured) tracker_.configure();
    if (tracker_.state() == devices::DeviceState::Inactive) tracker_.activate();
  } catch (const std::exception& e) {
    deviceFailed(std::string("start-up failed: ") + e.what());
    return tracker_.state() == devices::DeviceState::Active;
  }
  // A re-initialised tracker restarts its frame counter: do not call its first frame stale.
  last_frame_number_.reset();
  last_exchange_.reset();
  if (frame_clock_) frame_clock_->reset();
  logEvent(EventSeverity::Info, EventCode::TrackerStarted, tracker_.name() + " tracking");
  publishStatus();
  return true;
}

void AuroraThread::deviceFailed(const std::string& what) {
  health_.last_error = what;
  health_.last_error_s = clock_.now_s();
  logEvent(EventSeverity::Fault, EventCode::TrackerLinkError, tracker_.name() + ": " + what);
  if (policy_.onError(clock_.now_s(), what) == ErrorOutcome::StayDown) {
    logEvent(EventSeverity::Fault, EventCode::TrackerDown,
             tracker_.name() + " failed again within " + std::to_string(static_cast<int>(policy_.repeatWindow_s())) +
                 " s: it stays down until the operator resets it (" + what + ")");
    publishStatus();
    return;
  }
  ++health_.reinitializations;
  publishStatus();
  if (bringUp()) logEvent(EventSeverity::Warning, EventCode::TrackerReinitialized, tracker_.name() + " re-initialised after: " + what);
}

double AuroraThread::pollOnce() {
  const double period = tracker_.framePeriod_s();
  bool want_tracking = true;
  {
    std::unique_lock<std::mutex> lock(wake_mutex_);
    want_tracking = want_tracking_;
    tracking_change_ = false;
    if (want_reset_) {
      want_reset_ = false;
      lock.unlock();
      policy_.operatorReset();
      if (want_tracking) bringUp();
    }
  }
  if (!want_tracking) {
    // Stopped by the operator: TSTOP once, then only look for the next request.
    if (!stopped_by_operator_) {
      stopped_by_operator_ = true;
      if (tracker_.state() == devices::DeviceState::Active) {
        try {
          tracker_.deactivate();
        } catch (const std::exception& e) {
          deviceFailed(std::string("TSTOP failed: ") + e.what());
        }
      }
      logEvent(EventSeverity::Info, EventCode::TrackerStopped, tracker_.name() + " tracking stopped by the operator");
      publishStatus();
    }
    return clock_.now_s() + options_.down_idle_s;
  }
  if (stopped_by_operator_) {
    stopped_by_operator_ = false;
    if (!policy_.down()) bringUp();  // TSTART (or the whole start-up if the unit was not set up)
    publishStatus();
  }
  if (tracker_.state() != devices::DeviceState::Active) {
    if (!policy_.down()) bringUp();
    return clock_.now_s() + options_.down_idle_s;
  }

  TrackerPoll r;
  try {
    r = tracker_.poll();
  } catch (const std::exception& e) {
    r.status = TrackerPoll::Status::DeviceError;
    r.problem = e.what();
  }
  const double now = clock_.now_s();
  switch (r.status) {
    case TrackerPoll::Status::Frame: {
      const PoseFrame& f = r.frame;
      if (!frame_clock_) frame_clock_.emplace(period, options_.frame_clock_resolution_s);
      // A reply owed to a timed-out poll was composed at some unknown time before it was read:
      // its request time bounds nothing, so it must not seed the lock. The estimate starts afresh
      // from the next exchange, which goes out at once.
      if (f.late_reply) frame_clock_->reset();
      if (last_frame_number_ && f.frame_number == *last_frame_number_) {
        // The tracker has not produced the next frame yet: we are early on its clock.
        ++health_.frames_repeated;
        frame_clock_->onRepeat(f.frame_number, f.requested_s);
        rememberExchange(f);
        // Retry after repeat_retry_s, or at once when the lock says the tick has come by now.
        // The exchange itself can take nearly a frame (a TX:0801 reply for three tools is
        // 23 ms of the 25): a repeat means the tick came just after the request, and a retry a
        // fixed 3 ms after that reply then went out after the following tick as well, skipping
        // a frame (the session-18 soak: every skip with no host stall before it).
        return std::max(now, std::min(now + options_.repeat_retry_s, frame_clock_->nextRequest_s()));
      }
      if (last_frame_number_) {
        const std::uint32_t step = f.frame_number - *last_frame_number_;
        if (step > 1 && step < 0x80000000u && pending_rejects_ == 0 && !f.late_reply) logSkip(f, step - 1);
      }
      if (!f.late_reply) frame_clock_->onFresh(f.frame_number, f.requested_s);
      if (last_frame_number_) {
        const std::uint32_t step = f.frame_number - *last_frame_number_;
        if (step > 1 && step < 0x80000000u) {
          const std::uint64_t gap = step - 1;
          health_.frame_number_gaps += gap;
          // The rejected replies stand for the first frames of the gap; the recorder itself
          // marks the rest "not received".
          const std::uint64_t rejected = std::min<std::uint64_t>(gap, pending_rejects_);
          if (sink_ && rejected > 0) {
            const std::int64_t first = static_cast<std::int64_t>(*last_frame_number_) + 1;
            sink_->frameGap(first, first + static_cast<std::int64_t>(rejected) - 1, f.received_s, pending_cause_);
          }
        }
      }
      pending_rejects_ = 0;
      last_problem_.clear();
      last_frame_number_ = f.frame_number;
      rememberExchange(f);
      ++health_.frames_published;
      if (sink_) sink_->trackerFrame(f);
      frames_out_.publish(f);
      publishStatus();
      return f.late_reply ? now : frame_clock_->nextRequest_s();
    }
    case TrackerPoll::Status::Rejected:
    case TrackerPoll::Status::Timeout: {
      const bool timeout = r.status == TrackerPoll::Status::Timeout;
      ++(timeout ? health_.reply_timeouts : health_.replies_rejected);
      ++pending_rejects_;
      pending_cause_ = timeout ? "rejected_timeout" : "rejected_reply";
      health_.last_error = r.problem;
      health_.last_error_s = now;
      // One bad frame drops that frame (R6); log the first of a run, not each one.
      if (r.problem != last_problem_) {
        logEvent(EventSeverity::Warning, timeout ? EventCode::TrackerReplyTimeout : EventCode::TrackerReplyRejected,
                 std::string("frame dropped: ") + r.problem);
        last_problem_ = r.problem;
      }
      publishStatus();
      return now;  // ask again at once: the next frame may already be there
    }
    case TrackerPoll::Status::DeviceError:
      deviceFailed(r.problem.empty() ? tracker_.errorReason() : r.problem);
      return clock_.now_s();
  }
  return now + period;
}

}  // namespace cathnav::app
