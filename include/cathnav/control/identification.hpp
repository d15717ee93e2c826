#pragma once
// Online identification of the handle actuation maps (thesis §2.4.3: the parameters "shall be
// identified in actual operation by the controller"). Recursive least squares with exponential
// forgetting, fed with (handle position reached, shaft joint measured) pairs.
//
//   twist (2.25), translation (2.26): one RLS per direction of motion on y = k·x + B, so that
//     B_forward and B_backward (and the backlash between them) come out directly.
//   knob (2.23)/(2.24): one RLS on the engaged-branch form of actuation.hpp,
//     θ = a·x + (a·(1−k3))·(Θ_d − Θ_0) − (a·θ0)·sign(θ)
//     which is linear in [a, a(1−k3), aθ0]. The direction enters through Θ_d (the reversal point
//     that set the current branch), so one estimator sees both directions; two per-direction
//     estimators could not separate θ0 from k3 on one-sided strokes (their Θ_d is constant).
//     Θ_d and "engaged" come from a replica DeflectionMap driven by the exact knob commands and
//     the current estimate (pseudo-linear regression), not from the noisy deflection readings;
//     the readings only confirm that the shaft has visibly moved since the reversal.
//
// Samples inside the play (after a reversal, before the shaft has moved by engagement_threshold)
// and inside the knob dead zone lie on no line and are not used. θ2 must be fed unwrapped
// (continuous, e.g. integrated (3.4)), θ3 on the continuous branch [−π/2, 3π/2].
#include <cmath>
#include <deque>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "cathnav/control/actuation.hpp"
#include "cathnav/control/solver_status.hpp"

namespace cathnav::control {

struct RlsParams {
  double forgetting_factor = kUnset;     ///< λ ∈ (0, 1]: memory ≈ 1/(1 − λ) samples
  double initial_covariance = kUnset;    ///< P0 = p0·I, > 0: large means little trust in the guess
  /// ≥ p0·N. When the data stop exciting some direction, forgetting inflates P without bound
  /// (wind-up); P is rescaled so that its trace never exceeds this.
  double max_covariance_trace = kUnset;
};
void validate(const RlsParams& params, int dimension);

/// y ≈ φᵀθ with exponential forgetting. Instantiated for N = 2 and N = 3.
template <int N>
class RecursiveLeastSquares {
 public:
  using Vector = Eigen::Matrix<double, N, 1>;
  using Matrix = Eigen::Matrix<double, N, N>;

  RecursiveLeastSquares(const RlsParams& params, const Vector& initial_estimate);
  /// One update; returns the a-priori prediction error y − φᵀθ. Non-finite input is ignored
  /// (returns NaN) rather than poisoning the estimate.
  double update(const Vector& regressor, double measurement);
  const Vector& estimate() const { return theta_; }
  const Matrix& covariance() const { return P_; }
  int samples() const { return samples_; }

 private:
  RlsParams params_;
  Vector theta_;
  Matrix P_;
  int samples_ = 0;
};
extern template class RecursiveLeastSquares<2>;
extern template class RecursiveLeastSquares<3>;

struct IdentificationParams {
  RlsParams rls;
  /// > 0, handle units: a change smaller than this from the last registered position is not
  /// motion (no direction decision, sample not used).
  double motion_threshold = kUnset;
  /// > 0, shaft units (mm, deg): the shaft must move this far after a reversal before samples
  /// count as engaged; about 3σ of the measurement noise. For the knob it also bounds the dead
  /// zone: |θ| at or below it is treated as "straight" and not used.
  double engagement_threshold = kUnset;
};
void validate(const IdentificationParams& params, int dimension);

/// Per-direction line fit for (2.25) twist (handle deg → θ2 deg) or (2.26) translation (mm → mm).
class LinearPlayIdentifier {
 public:
  LinearPlayIdentifier(const IdentificationParams& params, const LinearPlayParams& initial_guess,
                       double initial_handle, MotionDirection initial_direction);
  /// Returns true when the sample went into one of the fits.
  bool addSample(double handle, double shaft);

  struct Line {
    double slope;
    double intercept;
    int samples;
  };
  Line forward() const;
  Line backward() const;
  /// The two directions merged into one play model: the slope is the sample-weighted mean and
  /// each intercept is moved so its line still passes through that direction's data centroid.
  LinearPlayParams estimate() const;

 private:
  IdentificationParams params_;
  LinearPlayParams initial_;
  RecursiveLeastSquares<2> forward_, backward_;
  double centroid_forward_, centroid_backward_;  ///< forgetting-weighted mean handle position
  double anchor_handle_;
  double shaft_at_reversal_;
  bool shaft_at_reversal_known_;
  bool engaged_;
  MotionDirection direction_;
};

/// Knob slope a, dead zone θ0 and backlash factor k3 from (knob_deg, measured θ3) pairs. Feed
/// every knob position the robot reports (motion_threshold is not used: the replica needs the
/// exact command sequence).
class KnobIdentifier {
 public:
  /// initial_knob_deg is Θ_0 of the DeflectionMap being identified (where it started engaged).
  KnobIdentifier(const IdentificationParams& params, const KnobParams& initial_guess, double initial_knob_deg,
                 MotionDirection initial_direction);
  bool addSample(double knob_deg, double theta3_rad);
  /// Current estimate; k3 is clamped into [0, 1] and θ0 to ≥ 0 (noise can push them outside).
  KnobParams estimate() const;
  int samples() const { return rls_.samples(); }

 private:
  IdentificationParams params_;
  KnobParams initial_;
  RecursiveLeastSquares<3> rls_;
  DeflectionMap replica_;
  double deflection_at_reversal_deg_;
  double last_deflection_deg_ = 0.0;
  bool deflection_at_reversal_known_;
  bool moved_since_reversal_;
};

/// The bending section's length L from the chord the coils measure: |O1O4| is the chord of the
/// bend, L·sinc(φ) with φ = π/2 − θ3 (2.2), so each look gives L = |O1O4| / sinc(φ). On a
/// nearly straight shaft the chord is L itself and the uncertainty of φ does not count; at
/// φ = 30° a 2° error in it moves the estimate by 0.6 %, at 60° by 1.3 %. The estimate is the median of
/// the last `window` samples (a look taken in contact, where the wall bends the section, is an
/// outlier), bounded to ±`max_change` of the nominal length.
class BendingLengthIdentifier {
 public:
  struct Params {
    std::size_t window = 25;
    std::size_t min_samples = 5;
    double max_change = 0.1;  ///< relative to the nominal length
  };
  BendingLengthIdentifier(double nominal_length_mm, Params params);
  explicit BendingLengthIdentifier(double nominal_length_mm) : BendingLengthIdentifier(nominal_length_mm, Params{}) {}
  /// |O1O4| (mm) and θ3 (rad) of one look; non-finite or non-positive input is ignored.
  void addLook(double chord_mm, double theta3_rad);
  /// The estimate once min_samples looks exist; NaN before.
  double lengthMm() const;
  std::size_t samples() const { return samples_.size(); }

 private:
  double nominal_mm_;
  Params params_;
  std::deque<double> samples_;
};

namespace detail {

/// What KnobPlayIdentifier and LinearPlayHypotheses share: replica maps driven by the same
/// handle positions, each charged, at every informative pair of consecutive looks, the absolute
/// error of its predicted change of the measured output. `Output` reads a replica's output in
/// the measurement's units (a stateless functor).
template <class Map, class Output>
class ReplicaBank {
 public:
  explicit ReplicaBank(double initial_input) : last_input_(initial_input) {}
  template <class... Args>
  void add(Args&&... args) {
    replicas_.emplace_back(std::forward<Args>(args)...);
    at_last_look_.push_back(0.0);
    error_sum_.push_back(0.0);
  }
  /// A handle position the robot came to rest at; non-finite input is ignored.
  void reached(double input) {
    if (!std::isfinite(input)) return;
    travel_since_look_ += std::abs(input - last_input_);
    last_input_ = input;
    for (auto& r : replicas_) r.update(input);
  }
  /// A measurement at the current position. The pair it closes is charged when the input moved
  /// at least `min_travel` since the previous look (without motion every replica predicts no
  /// change and the pair tells nothing apart) and some replica explains the change to within
  /// `max_pair_error`; returns whether it was. Non-finite measurements are ignored.
  bool look(double measured, double min_travel, double max_pair_error) {
    if (!std::isfinite(measured)) return false;
    bool charged = false;
    if (have_look_ && travel_since_look_ >= min_travel) {
      const double change = measured - last_look_;
      bool explained = std::isinf(max_pair_error);
      for (std::size_t i = 0; i < replicas_.size() && !explained; ++i) {
        explained = std::abs(change - (Output{}(replicas_[i]) - at_last_look_[i])) <= max_pair_error;
      }
      if (explained) {
        for (std::size_t i = 0; i < replicas_.size(); ++i) {
          error_sum_[i] += std::abs(change - (Output{}(replicas_[i]) - at_last_look_[i]));
        }
        ++pairs_;
        charged = true;
      }
    }
    for (std::size_t i = 0; i < replicas_.size(); ++i) at_last_look_[i] = Output{}(replicas_[i]);
    last_look_ = measured;
    travel_since_look_ = 0.0;
    have_look_ = true;
    return charged;
  }
  /// The next look starts a new pair.
  void breakChain() { have_look_ = false; }
  std::size_t size() const { return replicas_.size(); }
  const Map& replica(std::size_t i) const { return replicas_[i]; }
  const std::vector<double>& errorSums() const { return error_sum_; }
  int pairs() const { return pairs_; }
  /// Mean absolute prediction error of replica i; NaN before any pair or for a bad index.
  double meanError(std::size_t i) const {
    return pairs_ > 0 && i < error_sum_.size() ? error_sum_[i] / pairs_ : std::numeric_limits<double>::quiet_NaN();
  }

 private:
  std::vector<Map> replicas_;
  std::vector<double> at_last_look_;  ///< each replica's output at the previous look
  std::vector<double> error_sum_;
  double travel_since_look_ = 0.0;
  double last_input_;
  double last_look_ = 0.0;
  bool have_look_ = false;
  int pairs_ = 0;
};

struct DeflectionOf {
  double operator()(const DeflectionMap& m) const { return m.deflectionDeg(); }
};
struct PlayOutputOf {
  double operator()(const LinearPlayMap& m) const { return m.output(); }
};

}  // namespace detail

/// The knob's backlash factor k3 of (2.24) for the play model, by competing hypotheses: one
/// replica DeflectionMap per candidate k3, all driven by the same knob positions the robot
/// reached, each scored on how well it predicts the *change* of the measured deflection between
/// consecutive looks (changes, so that an offset between map and shaft does not count; absolute
/// errors, so that a look disturbed by contact or the beat costs no more than its size). The
/// thesis leaves k3 to be "identified by least squares fitting" (§2.4.3); the play model is not
/// linear in it, which is why the regression of KnobIdentifier does not apply.
class KnobPlayIdentifier {
 public:
  struct Params {
    double k3_min = 0.5;          ///< candidate grid [k3_min, k3_max], step k3_step
    double k3_max = 1.0;
    double k3_step = 0.025;
    /// Candidate gaps at zero bend (knob degrees), each paired with every k3.
    std::vector<double> min_backlash_deg{0.0, 0.5, 1.0, 1.5, 2.0};
    /// Candidate knob dead zones θ0 of (2.23), as offsets from the nominal one (degrees), each
    /// paired with every (k3, gap). {0}: the nominal dead zone is taken as known.
    std::vector<double> dead_zone_offsets_deg{0.0};
    /// A dead zone other than the nominal one is taken only when its best candidate predicts
    /// the look-to-look changes better than the best nominal one by this much per pair (deg):
    /// a map whose dead zone jumps on weak evidence moves the handle by the jump.
    double dead_zone_margin_deg = 0.3;
    int min_pairs = 12;           ///< informative look pairs before an estimate is given
    double min_knob_change_deg = 1.0;  ///< knob travel between two looks that makes the pair informative
  };
  /// `nominal`: the play-model parameters (slope, dead zone, cam ratio, gap at zero bend) the
  /// candidates share; initial knob angle and direction as the navigator's map started.
  KnobPlayIdentifier(const KnobParams& nominal, double initial_knob_deg, MotionDirection initial_direction,
                     Params params);
  KnobPlayIdentifier(const KnobParams& nominal, double initial_knob_deg, MotionDirection initial_direction)
      : KnobPlayIdentifier(nominal, initial_knob_deg, initial_direction, Params{}) {}
  /// Every knob position the robot came to rest at, in order.
  void knobReached(double knob_deg);
  /// A measured deflection (degrees, signed on the map's branch) at the current knob position.
  void addLook(double deflection_deg);
  /// The best candidate once min_pairs informative pairs exist; NaN before.
  double k3() const;
  /// Its gap at zero bend (min_backlash_deg); NaN before.
  double minBacklashDeg() const;
  /// Its dead zone θ0 (degrees); NaN before.
  double deadZoneDeg() const;
  int informativePairs() const { return bank_.pairs(); }
  /// Mean absolute prediction error (deg) of candidate i, for diagnostics.
  double meanError(std::size_t i) const { return bank_.meanError(i); }
  std::size_t candidates() const { return bank_.size(); }
  double candidateK3(std::size_t i) const { return k3_[i]; }
  double candidateMinBacklashDeg(std::size_t i) const { return min_backlash_[i]; }
  double candidateDeadZoneDeg(std::size_t i) const { return dead_zone_[i]; }

 private:
  Params params_;
  std::size_t chooseBest() const;
  std::vector<double> k3_;
  std::vector<double> min_backlash_;
  std::vector<double> dead_zone_;
  std::vector<char> nominal_dead_zone_;   ///< the candidate has the nominal θ0 (offset 0)
  std::size_t best_ = 0;                  ///< chooseBest() as of the last look
  detail::ReplicaBank<DeflectionMap, detail::DeflectionOf> bank_;
};

/// Slope and reversal backlash of a twist (2.25) or translation (2.26) map by competing
/// hypotheses, as KnobPlayIdentifier does for the knob: one replica LinearPlayMap per candidate
/// (slope, backlash), all driven by the handle positions the robot reached, each scored on how
/// well it predicts the change of the measured shaft coordinate between consecutive looks.
/// Changes, so that the measurement may carry an unknown offset (d1 is seen only against the
/// reference coil, whose placement is arbitrary); absolute errors, so that a disturbed look costs
/// no more than its size. The candidates share the nominal forward intercept: a constant offset
/// is not observable from changes and does not matter to a map used for increments.
class LinearPlayHypotheses {
 public:
  struct Params {
    double slope_min = 0.7;       ///< candidate slopes [slope_min, slope_max], step slope_step
    double slope_max = 1.0;
    double slope_step = 0.025;
    double backlash_min = 0.0;    ///< candidate reversal backlash, handle units
    double backlash_max = 3.0;
    double backlash_step = 0.25;
    int min_pairs = 8;            ///< informative look pairs before an estimate is given
    double min_handle_change = 0.5;  ///< handle travel between two looks that makes the pair informative
    /// A pair whose measured change is farther than this from every candidate's prediction is
    /// not scored: the measurement jumped (the reference coil was moved), not the shaft.
    double max_pair_error = 3.0;
  };
  LinearPlayHypotheses(const LinearPlayParams& nominal, double initial_handle, MotionDirection initial_direction,
                       Params params);
  /// Every handle position the robot came to rest at, in order.
  void handleReached(double handle);
  /// A measured shaft coordinate (shaft units, any constant offset) at the current handle position.
  void addLook(double shaft);
  /// The next look starts a new pair (the measurement's offset changed between looks).
  void breakChain() { bank_.breakChain(); }
  int informativePairs() const { return bank_.pairs(); }
  /// The best candidate's map (parameters and play state) once min_pairs pairs exist; nullptr before.
  const LinearPlayMap* best() const { return bank_.pairs() < params_.min_pairs ? nullptr : &bank_.replica(best_); }
  std::size_t candidates() const { return bank_.size(); }
  double meanError(std::size_t i) const { return bank_.meanError(i); }

 private:
  Params params_;
  detail::ReplicaBank<LinearPlayMap, detail::PlayOutputOf> bank_;
  std::size_t best_ = 0;
};

}  // namespace cathnav::control
