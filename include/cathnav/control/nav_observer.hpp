#pragma once
// Turns tracker frames into what navigation works with: the tip, the end of the bending section
// and the target in the navigator's base frame F, kept as a short time-stamped history that the
// controllers average over (a heart cycle, a settle window) and from which the heart period is
// measured.
//
// Frame F: origin O1 (Alg 3.3, from S1 and v1), axes those of the base sensor S1 (3.12) with the
// sensor's own twist since F was frozen taken out. The base coil twists with the shaft, so its
// raw axes would rotate the bending plane away whenever the handle twists and the θ2 column of
// J_p would be meaningless; with the twist removed (swing–twist split of R_S1(t0)ᵀ·R_S1(t)
// about z) θ2 measured in F is the shaft twist accumulated since t0, and the remaining tilt
// and sway of the base still follow the sensor. Breathing, which moves the base, the chamber
// and the landmarks alike, cancels in the differences taken relative to O1.
#include <cstddef>
#include <deque>
#include <optional>

#include <Eigen/Core>

#include "cathnav/control/estimation.hpp"
#include "cathnav/control/nav_types.hpp"
#include "cathnav/model/calibration.hpp"

namespace cathnav::control {

/// One usable frame, expressed in F.
struct BaseFrameSample {
  double t_s = 0.0;
  Eigen::Vector3d tip_F = Eigen::Vector3d::Zero();  ///< p_a = O1→O6
  Eigen::Vector3d o4_F = Eigen::Vector3d::Zero();   ///< O1→O4
  bool has_reference = false;
  Eigen::Vector3d reference_F = Eigen::Vector3d::Zero();  ///< O1→S3 (the reference coil)
  Eigen::Vector3d reference_axis_F = Eigen::Vector3d::UnitZ();  ///< the coil's axis (its z) in F
  double twist_rad = 0.0;                           ///< base-sensor twist since F was frozen (unwrapped)
  ShaftObservation observation;                     ///< tracker-frame key positions (3.3)–(3.6)
  Eigen::Matrix3d R_tracker_F = Eigen::Matrix3d::Identity();
};

/// Mean of the samples inside a time window.
struct WindowMean {
  int samples = 0;
  int reference_samples = 0;
  Eigen::Vector3d tip_F = Eigen::Vector3d::Zero();
  Eigen::Vector3d o4_F = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference_F = Eigen::Vector3d::Zero();
  Eigen::Vector3d reference_axis_F = Eigen::Vector3d::Zero();  ///< mean axis, sign-aligned, unit
  double twist_rad = 0.0;
  /// Largest distance of a sample from its window mean: how far the tip and the reference coil
  /// wandered in the window (heart motion and noise when they rest, more when they were moved).
  double tip_spread_mm = 0.0;
  double reference_spread_mm = 0.0;
  double first_t_s = 0.0;
  double last_t_s = 0.0;
};

struct ObserverParams {
  double history_s = 8.0;            ///< how much history is kept
  double max_rms_error = 1.0;        ///< frames whose base or tip RMS exceeds this are not used
  double min_period_s = 0.25;        ///< heart-period search range (240 … 30 bpm)
  double max_period_s = 2.0;
  double period_search_span_s = 5.0; ///< history used for the period estimate
};

class ShaftObserver {
 public:
  ShaftObserver(const model::CalibrationVectors& calibration, ObserverParams params = {});

  /// Processes a frame; false if it was not usable (base or tip coil invalid, RMS too high,
  /// non-finite, or not newer than the last one). The first usable frame freezes F.
  bool ingest(const TrackerFrame& frame);
  bool frozen() const { return frozen_; }
  /// Forgets F and the history (e.g. after the base coil was lost for long).
  void reset();

  const std::deque<BaseFrameSample>& history() const { return history_; }
  std::optional<BaseFrameSample> latest() const;
  /// Time of the last usable frame (−∞ before any).
  double lastUsableTime() const { return last_usable_s_; }
  /// Mean over samples with t_from ≤ t ≤ t_to.
  WindowMean mean(double t_from_s, double t_to_s) const;
  /// Time of the first reference-coil sample in [t_from_s, t_to_s] after the last step of more
  /// than `jump_mm` between consecutive reference samples (the coil was moved); t_from_s if none.
  double referenceSteadySince(double t_from_s, double t_to_s, double jump_mm) const;
  /// How the tip moved against the reference coil along `direction` (unit, in F) in a window:
  /// the low and high quantiles of (tip − coil)·direction after a centred moving average of
  /// `smooth_frames` frames, which takes the tracker noise of single frames out and leaves the
  /// heart's motion. A tip stuck to the wall the coil lies on moves with it (a narrow band); a
  /// tip in front of the wall, or touching it for part of the beat only, does not.
  struct RelativeBand {
    int samples = 0;
    double low_mm = 0.0;
    double high_mm = 0.0;
  };
  RelativeBand relativeBand(double t_from_s, double t_to_s, const Eigen::Vector3d& direction, int smooth_frames,
                            double quantile) const;
  /// A tracker-frame point in F at the latest frame.
  Eigen::Vector3d trackerPointInF(const Eigen::Vector3d& p_tracker_mm) const;
  /// A tracker-frame direction in F at the latest frame.
  Eigen::Vector3d trackerVectorInF(const Eigen::Vector3d& v_tracker) const;

  /// Heart period from the autocorrelation of the reference coil (or, without one, the tip) over
  /// the last period_search_span_s before now_s; `fallback_s` when the history is too short or no
  /// clear peak exists.
  double cardiacPeriod(double now_s, double fallback_s) const;

 private:
  model::CalibrationVectors calibration_;
  ObserverParams params_;
  bool frozen_ = false;
  Eigen::Matrix3d R_tracker_S1_frozen_ = Eigen::Matrix3d::Identity();
  double twist_unwrapped_ = 0.0;
  double last_frame_t_s_ = -1e300;
  double last_usable_s_ = -1e300;
  std::deque<BaseFrameSample> history_;
};

}  // namespace cathnav::control
