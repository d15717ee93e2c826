#pragma once
// AuroraThread: the only owner of the tracker. It polls at the tracker's frame rate, locking
// onto the tracker's own frame clock (a poll that returns the previous frame number is retried
// a few milliseconds later), publishes every NEW frame into the latest-frame buffer, counts
// rejected and repeated replies, tells the recorder which frame numbers it had to drop and why,
// and carries out the lifecycle: first error → re-initialise, repeated error → stay down until
// the operator resets the tracker (R14).
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "cathnav/app/device_error_policy.hpp"
#include "cathnav/app/devices.hpp"
#include "cathnav/app/fault_log.hpp"
#include "cathnav/app/latest_value_buffer.hpp"
#include "cathnav/app/pose_frame.hpp"
#include "cathnav/app/session_sink.hpp"
#include "cathnav/common/clock.hpp"

namespace cathnav::app {

/// Where the tracker's frame clock ticks, learnt from the replies: a reply to a request sent at
/// r that carries frame n says that tick n+1 comes after r and at most one period after it; a
/// reply that repeats frame n says again that tick n+1 comes after r. The next request is first
/// aimed at the middle of what is still possible for the next tick (halving the uncertainty each
/// frame), then, once the uncertainty is within `resolution_s`, just after its latest possible
/// time, so that every frame is fetched within about `resolution_s` of its tick and requests
/// that find no new frame stay rare. An inconsistency (the clocks drifted, the tracker was reset)
/// restarts the estimate.
class FrameClockEstimate {
 public:
  FrameClockEstimate(double period_s, double resolution_s);
  void onFresh(std::uint32_t frame_number, double request_s);
  void onRepeat(std::uint32_t frame_number, double request_s);
  /// When to request the frame after the last fresh one.
  double nextRequest_s() const;
  /// Bounds of the next tick (for tests): (earliest, latest].
  double earliest_s() const { return lo_; }
  double latest_s() const { return hi_; }
  void reset() { have_ = false; }

 private:
  double period_s_;
  double resolution_s_;
  bool have_ = false;
  std::uint32_t last_frame_ = 0;
  double lo_ = 0.0, hi_ = 0.0;
};

/// What AuroraThread publishes about the tracker besides frames (GUI status bar, supervisor).
struct TrackerStatus {
  double updated_s = 0.0;
  std::string name;
  devices::DeviceState device = devices::DeviceState::Unconfigured;
  bool down = false;  ///< failed repeatedly: stays down until the operator resets it
  /// The operator stopped tracking (TSTOP; the line and the tool set-up are kept): no frames
  /// come until tracking is started again. Motion needs fresh frames, so nothing moves.
  bool stopped_by_operator = false;
  TrackerHealth health;
};

struct AuroraThreadOptions {
  double repeat_retry_s = 0.003;        ///< a poll that returned the same frame is retried after this at most
  double frame_clock_resolution_s = 0.002;  ///< aim of the frame-clock lock (FrameClockEstimate)
  double error_repeat_window_s = 30.0;  ///< R14
  double down_idle_s = 0.05;            ///< how often a tracker that stays down looks for a reset request
  int realtime_priority = 20;           ///< SCHED_FIFO priority of the thread (0: ordinary scheduling)
};

class AuroraThread {
 public:
  AuroraThread(TrackerDevice& tracker, LatestValueBuffer<PoseFrame>& frames_out, LatestValueBuffer<TrackerStatus>& status_out,
               FaultLog& log, const Clock& clock, AuroraThreadOptions options = {}, SessionSink* sink = nullptr);
  ~AuroraThread();
  AuroraThread(const AuroraThread&) = delete;
  AuroraThread& operator=(const AuroraThread&) = delete;

  void start();
  /// Ends polling, shuts the tracker down (TSTOP, close) and joins.
  void stop();
  /// The operator acted on a tracker that stayed down: try the start-up again.
  void requestDeviceReset();
  /// The operator stops (false) or restarts (true) tracking: the thread sends TSTOP and polls
  /// nothing until tracking is wanted again, then TSTART (a tracker that is not set up yet is
  /// brought up as at start-up). Tracking is wanted from the start.
  void requestTracking(bool on);

  // ---- the loop's parts, public for tests that drive them without the thread ----------------
  /// Configure + activate; true when tracking.
  bool startUp();
  /// One poll (or one recovery attempt); returns the time the next poll is due.
  double pollOnce();

 private:
  bool bringUp();
  void deviceFailed(const std::string& what);
  void publishStatus();
  void sleepUntil(double t_s);
  void logEvent(EventSeverity sev, EventCode code, const std::string& msg);
  /// The last exchange that returned a frame (fresh or repeated) and the lock after it.
  void rememberExchange(const PoseFrame& f);
  /// A fresh frame `missed` numbers past the last with no reply lost in between.
  void logSkip(const PoseFrame& f, std::uint32_t missed);

  TrackerDevice& tracker_;
  LatestValueBuffer<PoseFrame>& frames_out_;
  LatestValueBuffer<TrackerStatus>& status_out_;
  FaultLog& log_;
  const Clock& clock_;
  AuroraThreadOptions options_;
  SessionSink* sink_;
  DeviceErrorPolicy policy_;

  TrackerHealth health_;
  std::optional<std::uint32_t> last_frame_number_;
  std::optional<FrameClockEstimate> frame_clock_;
  struct Exchange {
    double requested_s = 0.0;
    double received_s = 0.0;
    bool late = false;
    double lock_lo_s = 0.0, lock_hi_s = 0.0, aim_s = 0.0;  ///< the lock after this exchange
  };
  std::optional<Exchange> last_exchange_;
  std::uint64_t pending_rejects_ = 0;
  std::string pending_cause_;
  std::string last_problem_;

  std::mutex wake_mutex_;
  std::condition_variable wake_;
  bool quit_ = false;
  bool want_reset_ = false;
  bool want_tracking_ = true;
  bool tracking_change_ = false;  ///< want_tracking_ changed: wake the thread
  bool stopped_by_operator_ = false;  ///< the loop's view (thread-owned)
  std::thread thread_;
};

}  // namespace cathnav::app
