#pragma once
// The one code path from a recorded tracker frame to a navigator decision and its session
// records. A virtual-time session (virtual_session.hpp: scenarios, navigation runs) and the
// replay (replay.hpp) both run every cycle through the same functions:
//
//   tracker frame ──trackerFrameRecord──▶ recorded row ──navigatorFrame──▶ control::TrackerFrame
//   recorded robot rows ──RobotStateInputs::at──▶ control::RobotState
//   recorded user_actions (nav_request, estop, acknowledge) ──▶ NavigationCycle::request/stop/…
//   NavigationCycle::step ──▶ MotionCommand (the decision) + ControlCycleRecord (calibration
//                             Alg 3.3, filtering, estimation (3.8)/(3.9), δq_a, λ, δq_d, target)
//
// A session records its navigator inputs as the navigator saw them, so that the replay, fed
// the same rows, reproduces every decision bit for bit:
//   * `tracker_frames`: the frame the cycle used; its coils in TrackedCoil order (ports 1, 2, 3);
//   * `stage_positions` with source "robot_state": the robot position handed to the navigator,
//     one row per cycle at the cycle's time;
//   * `motion_commands`: a Move with command_id = the navigator's id at the cycle's time; a
//     Halt with command_id 0 and program "K"/"D";
//   * `vxm_replies` with a command_id: that move ended (the robot is idle) at t_s; sessions
//     recorded by the threads also have rows with source "robot_state" (reply "retired"): the
//     highest move id the navigator was told had ended, at that cycle's time — where present,
//     only these feed the replay;
//   * `faults` with source "robot_state", code "fault" / "fault_cleared": the fault flag the
//     navigator was handed (source "robot" rows are events of the robot thread);
//   * `user_actions` "nav_request" (detail = encodeNavRequest), "estop", "acknowledge": the
//     operator calls, applied before the step of the cycle at the same t_s. Sessions recorded by
//     the threads also have "navigator.request" / "navigator.stop" / "navigator.acknowledge":
//     every call the control loop made on the navigator (refused requests are not among them;
//     pauses, faults, quality stops and re-engagements after a resume are), the "@after_step"
//     ones after the step of their cycle. Where present, only these feed the replay;
//   * `control_cycles`: one row per step (its t_s and frame_number drive the replay);
//   * meta `control.frame_watchdog_s` and `control.frame_watchdog_armed_s` (sessions recorded
//     by the threads): the navigator was handed a frame without valid poses whenever the frame
//     watchdog (R4) judged tracking stale; the replay runs the same FrameWatchdog over the
//     recorded frame numbers and times to hand over the same frames.
// The "O1 frame" of the cycle records is the navigator's base frame F (nav_observer.hpp):
// origin O1, the base sensor's axes with its twist since the first frame removed, so that θ2
// is the shaft twist accumulated since the session started.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cathnav/app/navigation_core.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/control/navigator.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/session/records.hpp"

namespace cathnav::app {

// ---- tracker frames ---------------------------------------------------------------------------

/// The coils in TrackedCoil order, ports 1..3; valid → "ok" with its pose, else "missing".
session::TrackerFrameRecord trackerFrameRecord(const control::TrackerFrame& frame);
/// The navigator's frame from a recorded one: sensor i of the row is coil i; a coil is valid
/// when its status is ok and its pose finite. Signed zeros are made positive (SQLite stores
/// −0.0 as 0), so a frame and its round trip through a session file are the same frame.
control::TrackerFrame navigatorFrame(const session::TrackerFrameRecord& record);

// ---- operator calls -----------------------------------------------------------------------------

inline constexpr const char* kMetaFrameWatchdogPeriod = "control.frame_watchdog_s";
inline constexpr const char* kMetaFrameWatchdogArmed = "control.frame_watchdog_armed_s";
/// "1" in sessions whose control loop records its navigator calls (SessionAction::kNavigator*).
inline constexpr const char* kMetaNavigatorCalls = "control.navigator_calls";

namespace SessionAction {
inline constexpr const char* kNavRequest = "nav_request";
inline constexpr const char* kStop = "estop";            ///< the name ControlThread records too
inline constexpr const char* kAcknowledge = "acknowledge";
/// What the threads' control loop actually called on the navigator (ControlThread): where a
/// session has these rows they alone drive the replay's navigator, and the three rows above are
/// the operator's log. A name with kAfterStepSuffix was called after the step of its cycle.
inline constexpr const char* kNavigatorStop = "navigator.stop";
inline constexpr const char* kNavigatorAcknowledge = "navigator.acknowledge";
inline constexpr const char* kNavigatorRequest = "navigator.request";  ///< detail = encodeNavRequest
inline constexpr const char* kAfterStepSuffix = "@after_step";
}  // namespace SessionAction

/// One line of text, doubles to 17 significant digits (they parse back to the same value), e.g.
/// "automatic_goal source=reference on_tissue=1 target=1.5,-2,30".
std::string encodeNavRequest(const NavRequest& request);
/// Inverse of encodeNavRequest; throws std::invalid_argument naming the offending word.
NavRequest decodeNavRequest(const std::string& text);

// ---- calibration ------------------------------------------------------------------------------

/// `meta.calibration_text` of a session: TOML with v1_mm, v4_mm, v6_mm (sensor frames, mm, 17 digits).
std::string calibrationText(const model::CalibrationVectors& c);
/// Reads it back through the one TOML reader; throws config::ConfigError.
model::CalibrationVectors parseCalibrationText(const std::string& text, const std::string& name);

// ---- robot state --------------------------------------------------------------------------------

/// The robot state the navigator got, rebuilt from recorded rows. Rows must be added in time
/// order and at() asked for non-decreasing times (both hold for a recording in progress and
/// for a replay that adds every row first).
class RobotStateInputs {
 public:
  /// `position_source`: which stage_positions rows carry the position ("robot_state" for
  /// sessions recorded by this path; "encoder" or "vxm" for the threaded application's).
  explicit RobotStateInputs(std::string position_source = "robot_state") : source_(std::move(position_source)) {}

  void addPosition(const session::StagePositionRecord& r);
  void addCommand(const session::MotionCommandRecord& r);
  void addReply(const session::VxmReplyRecord& r);
  void addFault(const session::FaultRecord& r);

  /// State at the step at t_s: position = the last position row at or before t_s; the last
  /// move issued = the highest command_id decided before t_s; completed = the highest id whose
  /// reply came at or before t_s; busy = issued > completed. `navigator_last_issued` is the id
  /// the stepping navigator issued last: while the recorded robot is idle it is reported as
  /// completed, so a navigator with another configuration (other ids, other timing) sees its own
  /// moves end whenever the recorded robot was idle. With the recorded configuration the two
  /// ids coincide and the state is exactly the recorded one.
  control::RobotState at(double t_s, std::uint64_t navigator_last_issued);

  const std::string& positionSource() const { return source_; }

 private:
  std::string source_;
  std::vector<session::StagePositionRecord> positions_;
  std::vector<session::MotionCommandRecord> commands_;
  std::vector<session::VxmReplyRecord> replies_;
  std::vector<session::FaultRecord> faults_;
  std::size_t pos_i_ = 0, cmd_i_ = 0, reply_i_ = 0, fault_i_ = 0;
  model::HandlePosition position_;
  std::uint64_t issued_ = 0, completed_ = 0;
  bool fault_ = false;
  std::string fault_reason_;
};

// ---- decisions --------------------------------------------------------------------------------

/// A navigator decision as a motion_commands row: a Move keeps its id and target; a Halt has
/// id 0, NaN targets and program "K" (kill) or "D" (decelerate) unless `program` says otherwise.
session::MotionCommandRecord motionCommandRecord(const control::MotionCommand& cmd, double t_s, const std::string& program);

// ---- the cycle ----------------------------------------------------------------------------------

struct CycleOutput {
  control::MotionCommand command;
  session::ControlCycleRecord cycle;
  bool state_changed = false;  ///< navigator state or message changed in this step
};

/// The navigator of the live application (NavigatorCore over control::Navigator) plus the
/// per-frame estimate that fills the control_cycles row. The threads (ControlThread) drive it
/// through NavigationCore; the virtual-time sessions and the replay call cycle() directly: one
/// navigator, one record, whichever clock runs it.
class NavigationCycle final : public NavigationCore {
 public:
  NavigationCycle(const config::AppConfig& cfg, control::ControllerKind kind, const model::CalibrationVectors& calibration);

  /// Operator calls; they take effect at the next step().
  void request(const NavRequest& r) override;
  void stop() override { core_.stop(); }
  void acknowledge() override { core_.acknowledge(); }

  /// One control cycle at now_s: the decision and its record.
  CycleOutput cycle(const control::TrackerFrame& frame, const control::RobotState& robot, double now_s);

  // ---- NavigationCore (the threads' view) ----
  control::MotionCommand step(const control::TrackerFrame& frame, const control::RobotState& robot, double now_s) override;
  control::NavStatus status() const override { return core_.status(); }
  control::NavMode mode() const override { return core_.mode(); }
  std::optional<TipPair> tipCrossCheck() const override { return core_.tipCrossCheck(); }
  const session::ControlCycleRecord* lastCycleRecord() const override { return have_last_ ? &last_cycle_ : nullptr; }

  const control::Navigator& navigator() const { return core_.navigator(); }
  /// The id of the last Move issued (0 before the first).
  std::uint64_t lastIssuedId() const { return last_issued_; }

 private:
  void estimate(const control::TrackerFrame& frame, session::ControlCycleRecord& rec);
  void target(double now_s, session::ControlCycleRecord& rec) const;

  model::CatheterParams catheter_;
  control::NavigatorParams params_;
  NavigatorCore core_;
  std::optional<control::AutomaticGoal> goal_;
  std::uint64_t last_issued_ = 0;
  bool have_last_ = false;
  session::ControlCycleRecord last_cycle_;
  std::string last_state_;
  std::string last_message_;
  // Per-frame estimate (3.8)/(3.9), independent of the navigator's own (heart-cycle) estimate.
  bool have_q_ = false;
  model::ShaftJoints q_;
  bool have_obs_ = false;
  control::ShaftObservation prev_obs_;
  double last_sample_t_s_ = -1e300;
  session::ControlCycleRecord last_estimate_row_;  ///< the estimate columns of the last new frame
  bool have_estimate_row_ = false;
};

}  // namespace cathnav::app
