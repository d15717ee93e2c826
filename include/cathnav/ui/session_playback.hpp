#pragma once
// Playing a recorded session back in the console (no widgets, no Qt: unit-tested on its own).
//
// SessionPlayback loads a session file once through session::SessionReader, sorts each stream
// by t_s and answers "what did the console know at session time t": the latest record of each
// stream at or before t (binary search), assembled into the same app::AppSnapshot the live
// console hands its panels, so every panel, plot and the 3D view show the recording through
// their normal code path. PlaybackTransport is the play / pause / speed / seek state, driven by
// times the caller passes in (an injected clock), so that it is tested without sleeping.
//
// What the snapshot can and cannot hold (a session records less than the live snapshot has):
//   filled: the tracker frame (sensor i of the recorded frame is role i: base, tip, reference,
//     the order both the live recorder and app::VirtualSession write), its frame number and
//     statuses; the navigator's state and message; from control_cycles (scenario and replay
//     sessions): q_a, its residual, δq_d, and the navigator's filtered target distance, with the
//     task and mode taken as automatic while a cycle has a target; the tracker as active once it
//     has delivered a frame; moves issued (motion commands with an
//     id); the robot's position (stage_positions "vxm", else "robot_state") and the encoder
//     ("encoder" rows); the last recorded faults as events.
//   left default: the robot's device state, homing, limit switches, safety state, latency and
//     the console's counters, the navigator's mode without a target, the tracker's counters except
//     frames_published (the frame's index + 1).
#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cathnav/app/control_status.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/session/reader.hpp"
#include "cathnav/session/records.hpp"

namespace cathnav::ui {

class SessionPlayback {
 public:
  /// Opens and loads `path`; throws session::SessionError if it is missing, not a CathNav
  /// session, of another format version, or holds no timed record at all.
  static SessionPlayback open(const std::string& path);
  explicit SessionPlayback(const session::SessionReader& reader);

  const std::string& path() const { return path_; }
  /// Session time span: the first and the last t_s of any loaded stream.
  double start_s() const { return start_s_; }
  double end_s() const { return end_s_; }
  double duration_s() const { return end_s_ - start_s_; }
  /// The calibration recorded in meta.calibration_text (nullopt when absent or unreadable; the
  /// console then draws with its own).
  const std::optional<model::CalibrationVectors>& calibration() const { return calibration_; }
  /// The configuration recorded in meta.config_text (nullopt when absent or not a valid
  /// configuration; the console then uses its own, and configError() says why).
  const std::optional<config::AppConfig>& config() const { return config_; }
  const std::string& configError() const { return config_error_; }
  std::string metaValue(const std::string& key) const;

  // ---- latest record at or before t (nullptr before the stream's first record) ----------------
  const session::TrackerFrameRecord* frameAt(double t_s) const;
  const session::ControlCycleRecord* cycleAt(double t_s) const;
  const session::NavigatorStateRecord* navigatorStateAt(double t_s) const;
  /// Latest row of the given source ("vxm", "robot_state", "encoder", …).
  const session::StagePositionRecord* stagePositionAt(double t_s, const std::string& source) const;

  std::size_t frameCount() const { return frames_.size(); }
  const session::TrackerFrameRecord& frame(std::size_t i) const { return frames_.at(i); }
  /// Index of frameAt(t) (nullopt before the first frame).
  std::optional<std::size_t> frameIndexAt(double t_s) const;
  /// Time of the first frame after the one shown at t (t itself after the last frame).
  double nextFrameTime_s(double t_s) const;
  /// Time of the frame before the one shown at t (the first frame's time at or before it).
  double previousFrameTime_s(double t_s) const;

  /// Everything the console shows at session time t, as the live console would have had it.
  app::AppSnapshot snapshotAt(double t_s) const;

 private:
  std::string path_;
  std::vector<session::TrackerFrameRecord> frames_;
  std::vector<session::ControlCycleRecord> cycles_;
  std::vector<session::NavigatorStateRecord> nav_states_;
  std::map<std::string, std::vector<session::StagePositionRecord>> stages_;  ///< by source
  std::vector<double> move_times_s_;  ///< motion commands with an id (moves, not halts)
  std::vector<session::FaultRecord> faults_;
  std::vector<std::pair<std::string, std::string>> meta_;
  std::optional<model::CalibrationVectors> calibration_;
  std::optional<config::AppConfig> config_;
  std::string config_error_;
  double start_s_ = 0.0;
  double end_s_ = 0.0;
};

/// Play / pause / speed / seek over [start_s, end_s]. Every call takes the caller's clock time
/// now_s; the position moves at `speed` session seconds per clock second while playing and
/// stops at the end (update() then pauses).
class PlaybackTransport {
 public:
  static constexpr double kMinSpeed = 0.1;
  static constexpr double kMaxSpeed = 100.0;

  /// Starts paused at start_s; throws std::invalid_argument unless start_s ≤ end_s (finite).
  PlaybackTransport(double start_s, double end_s);

  double position_s(double now_s) const;
  bool playing() const { return playing_; }
  double speed() const { return speed_; }
  double start_s() const { return start_s_; }
  double end_s() const { return end_s_; }

  /// Play from the current position (from the start again when at the end).
  void play(double now_s);
  void pause(double now_s);
  /// Moves to t (clamped to the span); keeps playing or paused as it was.
  void seek(double t_s, double now_s);
  /// Throws std::invalid_argument outside [kMinSpeed, kMaxSpeed]; the position is continuous.
  void setSpeed(double speed, double now_s);
  /// Pauses at the end once reached; returns the position.
  double update(double now_s);

 private:
  double start_s_, end_s_;
  double anchor_position_s_;
  double anchor_now_s_ = 0.0;
  double speed_ = 1.0;
  bool playing_ = false;
};

/// "12.3 s / 60.0 s" style text of a position within a session (times relative to its start).
std::string playbackTimeText(double position_s, double start_s, double end_s);

}  // namespace cathnav::ui
