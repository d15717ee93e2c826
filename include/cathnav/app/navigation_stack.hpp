#pragma once
// The whole application core in one object: the three threads of the design card, the buffers
// and the queue between them, the interlock, the event log and the recorder hand-over. The GUI
// and `cathnav-cli navigate` build one of these over hardware adapters or the simulation and
// talk to it only through the operator calls and snapshots below; none of them blocks on a
// device.
#include <memory>
#include <optional>

#include "cathnav/app/aurora_thread.hpp"
#include "cathnav/app/control_status.hpp"
#include "cathnav/app/control_thread.hpp"
#include "cathnav/app/devices.hpp"
#include "cathnav/app/encoder_thread.hpp"
#include "cathnav/app/fault_log.hpp"
#include "cathnav/app/latest_value_buffer.hpp"
#include "cathnav/app/motion_interlock.hpp"
#include "cathnav/app/motion_queue.hpp"
#include "cathnav/app/navigation_core.hpp"
#include "cathnav/app/session_sink.hpp"
#include "cathnav/app/vxm_thread.hpp"
#include "cathnav/common/clock.hpp"
#include "cathnav/config/app_config.hpp"

namespace cathnav::app {

struct StackOptions {
  AuroraThreadOptions aurora;
  VxmThreadOptions vxm;          ///< robot params are filled from the config
  ControlThreadOptions control;  ///< from the config by default
  std::size_t queue_capacity = 4;
  double encoder_period_s = 0.01;
  std::size_t log_capacity = 8192;

  static StackOptions fromConfig(const config::AppConfig& cfg);
};

class NavigationStack {
 public:
  /// Every reference must outlive the stack. `recorder` may be null.
  NavigationStack(TrackerDevice& tracker, RobotDevice& robot, EncoderDevice* encoder, NavigationCore& nav, const Clock& clock,
                  StackOptions options, session::SessionRecorder* recorder = nullptr);
  ~NavigationStack();
  NavigationStack(const NavigationStack&) = delete;
  NavigationStack& operator=(const NavigationStack&) = delete;

  /// Starts the three threads (the devices start up on their own threads).
  void start();
  /// Halts motion, stops the threads and shuts the devices down. Idempotent.
  void shutdown();

  // ---- operator ---------------------------------------------------------------------------
  void stop(const std::string& source = "operator") { control_.stopNow(source); }
  void resume() { control_.resume(); }
  void acknowledgeFault() { control_.acknowledgeFault(); }
  void submit(const NavRequest& r) { control_.submit(r); }
  void home() { control_.requestHoming(); }
  /// The operator acted on a device that stayed down.
  void resetTracker() { aurora_.requestDeviceReset(); }
  /// The operator stops or restarts tracking (AuroraThread::requestTracking).
  void setTracking(bool on) { aurora_.requestTracking(on); }
  void resetRobot() { vxm_.requestDeviceReset(); }

  // ---- reading ------------------------------------------------------------------------------
  /// A consistent copy of everything (waits only for pointer swaps).
  AppSnapshot snapshot(std::size_t recent_events = 20) const;
  /// The GUI's timer: nullopt if any buffer is busy at this instant (try again next tick).
  std::optional<AppSnapshot> trySnapshot(std::size_t recent_events = 20) const;

  /// A record from beside the threads (the console's scenario steps, a registration), into the
  /// session and any attached segment. Any thread; never waits for the disk.
  void record(session::Record r) { sink_.push(std::move(r)); }
  /// See SessionSink::attachSegment.
  void attachSegmentRecorder(std::shared_ptr<session::SessionRecorder> r) { sink_.attachSegment(std::move(r)); }
  void detachSegmentRecorder() { sink_.detachSegment(); }

  const FaultLog& log() const { return log_; }
  /// For services beside the threads (the OpenIGTLink server) that add their own events.
  FaultLog& log() { return log_; }
  const LatencyStats& latency() const { return vxm_.latency(); }
  const VxmThread& vxmThread() const { return vxm_; }
  const MotionInterlock& interlock() const { return interlock_; }
  const LatestValueBuffer<PoseFrame>& frames() const { return frames_; }
  const LatestValueBuffer<RobotState>& robotStates() const { return robot_state_; }
  const LatestValueBuffer<ControlStatus>& controlStatus() const { return control_status_; }
  const LatestValueBuffer<TrackerStatus>& trackerStatus() const { return tracker_status_; }

 private:
  RobotDevice& robot_;
  FaultLog log_;
  SessionSink sink_;
  LatestValueBuffer<PoseFrame> frames_;
  LatestValueBuffer<TrackerStatus> tracker_status_;
  LatestValueBuffer<RobotState> robot_state_;
  LatestValueBuffer<ControlStatus> control_status_;
  LatestValueBuffer<EncoderReading> encoder_readings_;
  MotionQueue queue_;
  MotionInterlock interlock_;
  AuroraThread aurora_;
  VxmThread vxm_;
  std::unique_ptr<EncoderThread> encoder_;
  ControlThread control_;
  bool started_ = false;
  bool shut_down_ = false;
};

}  // namespace cathnav::app
