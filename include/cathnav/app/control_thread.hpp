#pragma once
// ControlThread: waits for fresh tracker frames, runs the watchdogs, the tracking-quality
// reactions and the cross-checks, steps the navigator and queues its moves. It is the
// application's supervisor: it owns the SafetyState (Normal, Slowed, Paused, AwaitingResume,
// Stopped, Fault) and every transition between them, and it is the only thread that talks to
// the navigator (the encoders are read by EncoderThread; this thread zeroes and checks them).
//
// Operator calls (any thread, never blocking on a device): stopNow() engages the interlock in
// the caller's thread before returning, so STOP does not wait for the next cycle; the others
// are queued and applied at the start of the next cycle.
#include <array>
#include <atomic>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "cathnav/app/aurora_thread.hpp"
#include "cathnav/app/control_status.hpp"
#include "cathnav/app/devices.hpp"
#include "cathnav/app/fault_log.hpp"
#include "cathnav/app/latest_value_buffer.hpp"
#include "cathnav/app/motion_interlock.hpp"
#include "cathnav/app/motion_queue.hpp"
#include "cathnav/app/navigation_core.hpp"
#include "cathnav/app/safety_checks.hpp"
#include "cathnav/app/session_sink.hpp"
#include "cathnav/app/vxm_thread.hpp"
#include "cathnav/common/clock.hpp"
#include "cathnav/config/app_config.hpp"

namespace cathnav::app {

struct ControlThreadOptions {
  double frame_period_s = 0.025;
  int realtime_priority = 20;             ///< SCHED_FIFO priority of the thread (0: ordinary scheduling)
  double stale_after_s = 0.1;             ///< R4: no fresh frame for this long → pause
  QualityThresholds quality;
  std::array<double, 3> following_distance_units{1.0, 2.0, 0.5};
  double following_latency_s = 0.1;
  double tip_disagreement_mm = 20.0;
  double tip_disagreement_fault_s = 0.5;
  /// The driver's own completion deadline (factor × expected + margin); the thread's backstop
  /// fires `backstop_margin_s` after it, in case the VXM thread itself is stuck.
  double completion_factor = 1.25;
  double completion_margin_s = 0.5;
  double backstop_margin_s = 0.25;
  double overrun_warning_interval_s = 120.0;  ///< R13: a compute overrun is a rate-limited warning
  double timing_fault_factor = 2.0;           ///< R13: average cycle period above this × frame period → Fault
  double timing_window_s = 1.0;
  double encoder_max_age_s = 0.1;             ///< an older encoder reading is not used

  /// Every figure from the loaded configuration ([tracker], [safety]).
  static ControlThreadOptions fromConfig(const config::AppConfig& cfg);
};

class ControlThread {
 public:
  ControlThread(NavigationCore& nav, LatestValueBuffer<PoseFrame>& frames, LatestValueBuffer<TrackerStatus>& tracker_status,
                LatestValueBuffer<RobotState>& robot_state, MotionQueue& queue, MotionInterlock& interlock, VxmThread& vxm,
                FaultLog& log, const Clock& clock, LatestValueBuffer<ControlStatus>& status_out, ControlThreadOptions options,
                const LatestValueBuffer<EncoderReading>* encoder_readings = nullptr, SessionSink* sink = nullptr);
  ~ControlThread();
  ControlThread(const ControlThread&) = delete;
  ControlThread& operator=(const ControlThread&) = delete;

  void start();
  void stop();

  // ---- operator (any thread) ----------------------------------------------------------------
  /// STOP: the robot's stop is latched and the queue flushed before this returns.
  void stopNow(const std::string& source = "operator");
  /// Continue after STOP, a quality stop or a pause in automatic mode (refused while a cause
  /// persists or a fault is latched).
  void resume();
  /// Acknowledge a latched fault (refused while its cause persists).
  void acknowledgeFault();
  /// Forward a navigation request (mode, goal, jog, …); refused while in Fault.
  void submit(const NavRequest& request);
  /// Home the robot (refused by VXMThread while motion is halted).
  void requestHoming();

  // ---- one cycle, public for tests that drive it without the thread ---------------------------
  /// Evaluates everything at the clock's current time with the newest frame, if it is new.
  void cycle(const std::optional<Stamped<PoseFrame>>& fresh);
  /// Starts the frame watchdog (the thread does this when it starts).
  void arm();
  ControlStatus status() const { return status_; }

 private:
  struct Operator {
    bool stop = false, resume = false, ack = false, homing = false;
    std::string stop_source;
    std::deque<NavRequest> requests;
  };

  void applyOperator(double now);
  void evaluateSafety(double now, bool fresh_frame);
  void checkTiming(double now, bool fresh_frame);
  void enterFault(double now, EventCode code, const std::string& reason, bool robot_related);
  void enterPause(double now, EventCode code, const std::string& reason);
  void enterQualityStop(double now, const std::string& reason);
  void leavePauseIfClear(double now);
  void reengage(double now);
  // The navigator's operator calls, each recorded for the replay (recordNavigatorCall).
  void navStop(double now);
  void navAcknowledge(double now);
  void navRequest(double now, const NavRequest& r);
  void recordNavigatorCall(double now, const char* action, const std::string& detail);
  void readEncoder(double now);
  void checkFollowingError(double now, const RobotState& robot);
  void stepNavigator(double now, const PoseFrame* frame, const RobotState& robot);
  void forwardEvents();
  void publish(double now);
  bool pauseConditionActive() const { return !pause_causes_.empty(); }
  void logEvent(EventSeverity sev, EventSource src, EventCode code, const std::string& msg);
  control::TrackerFrame toNavFrame(const PoseFrame& f, bool usable) const;
  std::array<bool, kSensorRoleCount> requiredSensors() const;

  NavigationCore& nav_;
  LatestValueBuffer<PoseFrame>& frames_;
  LatestValueBuffer<TrackerStatus>& tracker_status_;
  LatestValueBuffer<RobotState>& robot_state_;
  MotionQueue& queue_;
  MotionInterlock& interlock_;
  VxmThread& vxm_;
  FaultLog& log_;
  const Clock& clock_;
  LatestValueBuffer<ControlStatus>& status_out_;
  ControlThreadOptions options_;
  const LatestValueBuffer<EncoderReading>* encoder_readings_;
  SessionSink* sink_;

  FrameWatchdog frame_watchdog_;
  ControlTimingMonitor timing_;
  TrackingQualityMonitor quality_;
  FollowingErrorCheck following_;
  TipAgreementCheck tip_check_;

  // Supervisor state (this thread only).
  ControlStatus status_;
  std::uint64_t last_frame_seq_ = 0;
  std::optional<PoseFrame> last_frame_;
  bool fresh_frame_this_cycle_ = false;
  bool stepped_ = false;  // this cycle's navigator step has run: calls now act from the next one
  std::string fault_reason_;
  bool fault_ = false;
  bool fault_robot_related_ = false;
  EventCode fault_code_ = EventCode::FaultRaised;
  std::uint64_t acked_robot_fault_generation_ = 0;
  bool recorded_robot_fault_ = false;
  std::uint64_t recorded_retired_id_ = 0;
  std::string stop_reason_;         // operator STOP or quality stop (needs resume)
  std::string pause_causes_;        // current pause conditions, in words (empty: none)
  std::string awaiting_reason_;     // automatic mode: resume needed even after the cause cleared
  bool paused_ = false;
  bool interrupted_task_ = false;   // a pause stopped a task that may be re-engaged
  std::optional<NavRequest> last_task_;
  std::uint64_t last_queued_id_ = 0;
  std::uint64_t dropped_locally_id_ = 0;
  std::uint64_t seen_homing_count_ = 0;
  model::HandlePosition encoder_offset_;
  bool encoder_zeroed_ = false;
  std::string last_nav_message_;
  control::NavState last_nav_state_ = control::NavState::Idle;
  bool nav_state_recorded_ = false;
  std::uint64_t forwarded_events_ = 0;
  double last_overrun_warning_s_ = -1e300;

  mutable std::mutex operator_mutex_;
  Operator operator_;
  std::atomic<bool> quit_{false};
  std::thread thread_;
};

}  // namespace cathnav::app
