#pragma once
// The watchdogs and cross-checks of the application threads, as small pure classes: each
// takes the times and values of one cycle as arguments and returns its verdict, so every
// threshold and every timing edge is tested with a handful of numbers (no threads, no clock).
// The threads wire them together in SafetySupervisor (safety_supervisor.hpp).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cathnav/app/pose_frame.hpp"
#include "cathnav/model/robot.hpp"
#include "cathnav/model/types.hpp"

namespace cathnav::app {

// ---- tracker freshness (R4) ----------------------------------------------------------------

/// A frame is fresh when its tracker frame number differs from the previous frame's; the
/// watchdog trips when no fresh frame arrived for `stale_after_s` (100 ms = four 40 Hz frames).
/// Host time only measures how long; it never makes an old frame new.
class FrameWatchdog {
 public:
  explicit FrameWatchdog(double stale_after_s);

  /// Starts (or restarts) the watch at now_s, e.g. when tracking is activated: a tracker that
  /// never delivers trips the watchdog stale_after_s later.
  void arm(double now_s);
  /// A reply with `frame_number` was read at received_s. Returns true when it is new data.
  bool onFrame(std::uint32_t frame_number, double received_s);
  /// No fresh frame since arm() or the last fresh frame, for longer than the period.
  bool stale(double now_s) const;
  /// Seconds since the last fresh frame (or since arm()).
  double sinceFresh_s(double now_s) const;
  /// The time at which stale() becomes true if nothing fresh arrives.
  double deadline_s() const { return last_fresh_s_ + stale_after_s_; }
  std::uint64_t repeatedFrames() const { return repeated_; }
  std::uint64_t backwardJumps() const { return backward_; }
  std::uint64_t skippedFrames() const { return skipped_; }

 private:
  double stale_after_s_;
  double last_fresh_s_ = 0.0;
  bool have_frame_ = false;
  std::uint32_t last_frame_ = 0;
  std::uint64_t repeated_ = 0, backward_ = 0, skipped_ = 0;
};

// ---- tracking quality (the Aurora's own quality signals) -----------------------------------

enum class QualityLevel : int {
  Good,       ///< full speed
  Slow,       ///< RMS above the slow threshold, or partially out of volume / disturbed
  Stop,       ///< RMS above the stop threshold, or degraded for too long: halt until resumed
  NotTracked, ///< a required sensor is MISSING, out of volume or unplugged: halt (pause)
};
const char* qualityLevelName(QualityLevel q);

struct QualityThresholds {
  double rms_slow = 0.5;
  double rms_stop = 1.0;
  double degraded_stop_after_s = 1.0;
  double slow_speed_fraction = 0.3;
  /// A required sensor without a pose for this long is "not tracked" (pause). Shorter dropouts
  /// (the Aurora reports an occasional MISSING frame) only cost the frames themselves, which the
  /// navigator never sees as valid — the same tolerance as the frame watchdog's.
  double not_tracked_after_s = 0.1;
};

struct QualityVerdict {
  QualityLevel level = QualityLevel::Good;
  double speed_scale = 1.0;              ///< 1 for Good, slow_speed_fraction for Slow, 0 otherwise
  std::optional<SensorRole> worst_sensor;
  std::string reason;                    ///< words for the operator; empty when Good
};

/// Judges the sensors a task needs in one frame. The worst sensor decides.
class TrackingQualityMonitor {
 public:
  explicit TrackingQualityMonitor(QualityThresholds thresholds);
  /// `required[r]`: whether role r matters for the current task (the reference coil only when
  /// it provides the target). Degradation is timed per sensor from its first degraded frame.
  QualityVerdict evaluate(const PoseFrame& frame, const std::array<bool, kSensorRoleCount>& required, double now_s);
  void reset();
  const QualityThresholds& thresholds() const { return thresholds_; }

 private:
  QualityThresholds thresholds_;
  std::array<std::optional<double>, kSensorRoleCount> degraded_since_s_{};
  std::array<std::optional<double>, kSensorRoleCount> untracked_since_s_{};
};

// ---- VXM completion (R1 for the VXM link) ---------------------------------------------------

/// When a move started at start_s with the given expected duration must have answered `^`.
double completionDeadline_s(double start_s, double expected_duration_s, double margin_s, double margin_fraction);

// ---- following error (R8): VXM registers vs encoders ---------------------------------------

struct FollowingErrorTrip {
  model::Axis axis = model::Axis::Travel;
  double error_units = 0.0;   ///< commanded − encoder, handle units
  double duration_s = 0.0;    ///< how long it had been above the distance
};

class FollowingErrorCheck {
 public:
  /// `distance_units` per axis (mm, °, °), indexed by model::Axis.
  FollowingErrorCheck(std::array<double, 3> distance_units, double latency_s);
  /// One comparison at now_s. `valid[a]` false means axis a has no fresh pair of readings
  /// (e.g. the slave VXM's register cannot be read while it moves): its timer holds.
  /// Returns the first axis that has been above its distance for longer than the latency.
  std::optional<FollowingErrorTrip> update(double now_s, const model::HandlePosition& commanded,
                                           const model::HandlePosition& encoder, const std::array<bool, 3>& valid);
  void reset();

 private:
  std::array<double, 3> distance_;
  double latency_s_;
  std::array<std::optional<double>, 3> above_since_s_{};
};

// ---- tip agreement (R9): tracker vs model -------------------------------------------------

enum class TipAgreement : int { Agree, Hold, Fault };
const char* tipAgreementName(TipAgreement t);

class TipAgreementCheck {
 public:
  TipAgreementCheck(double distance_mm, double fault_after_s);
  /// Compares the tracked tip with the tip the model predicts from the robot's positions (same
  /// frame). Beyond the distance: Hold at once, Fault when it lasts longer than fault_after_s.
  TipAgreement update(double now_s, const Eigen::Vector3d& tracked_mm, const Eigen::Vector3d& predicted_mm);
  void reset();
  double lastDistance_mm() const { return last_distance_mm_; }

 private:
  double distance_mm_;
  double fault_after_s_;
  std::optional<double> apart_since_s_;
  double last_distance_mm_ = 0.0;
};

// ---- control timing health (R13) -----------------------------------------------------------

/// The control loop is paced by the tracker's frames. If, on average over a window, the cycles
/// that handle fresh frames come further apart than `fault_factor` × the nominal frame period,
/// the loop cannot keep up with the tracker (an overloaded computer, a starved thread) and every
/// watchdog figure built on the nominal period is wrong: that is a Fault. A single late cycle is
/// not: its compute overrun is a rate-limited warning, and a tracker that stops delivering is
/// the frame watchdog's case (R4). Gaps that are the tracker's doing (a stale period, a
/// re-initialisation) are not the loop's: the owner calls reset() when freshness returns.
class ControlTimingMonitor {
 public:
  /// window_s: how much nominal time the average spans (≥ 2 periods).
  ControlTimingMonitor(double nominal_period_s, double fault_factor, double window_s);

  /// A cycle that handled a fresh frame started at now_s. Returns true when the window is full
  /// and its average period exceeds fault_factor × nominal.
  bool onCycle(double now_s);
  void reset();
  /// Average period over the retained cycles; 0 until two cycles were seen.
  double averagePeriod_s() const;
  double limit_s() const { return nominal_s_ * factor_; }
  std::size_t windowCycles() const { return times_.size(); }

 private:
  double nominal_s_;
  double factor_;
  std::vector<double> times_;  ///< ring of the last window+1 cycle start times
  std::size_t next_ = 0;
  std::size_t count_ = 0;
};

}  // namespace cathnav::app
