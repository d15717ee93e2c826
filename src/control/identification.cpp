#include "cathnav/control/identification.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "cathnav/common/numbers.hpp"
#include "cathnav/model/kinematics.hpp"
#include "param_checks.hpp"

namespace cathnav::control {

namespace {
int sign(MotionDirection d) { return static_cast<int>(d); }
MotionDirection directionOf(double delta) { return delta > 0.0 ? MotionDirection::Positive : MotionDirection::Negative; }
}  // namespace

void validate(const RlsParams& p, int dimension) {
  detail::requireFinite(p.forgetting_factor, "RlsParams.forgetting_factor");
  if (!(p.forgetting_factor > 0.0 && p.forgetting_factor <= 1.0))
    detail::badParam("RlsParams.forgetting_factor", "must lie in (0, 1]", p.forgetting_factor);
  detail::requirePositive(p.initial_covariance, "RlsParams.initial_covariance");
  detail::requireFinite(p.max_covariance_trace, "RlsParams.max_covariance_trace");
  if (p.max_covariance_trace < p.initial_covariance * dimension)
    detail::badParam("RlsParams.max_covariance_trace", "must be >= initial_covariance x dimension",
                     p.max_covariance_trace);
}

template <int N>
RecursiveLeastSquares<N>::RecursiveLeastSquares(const RlsParams& params, const Vector& initial_estimate)
    : params_(params), theta_(initial_estimate), P_(Matrix::Identity() * params.initial_covariance) {
  validate(params_, N);
  if (!initial_estimate.allFinite())
    throw std::invalid_argument("RecursiveLeastSquares: initial estimate must be finite");
}

template <int N>
double RecursiveLeastSquares<N>::update(const Vector& phi, double y) {
  if (!phi.allFinite() || !std::isfinite(y)) return std::numeric_limits<double>::quiet_NaN();
  const double error = y - phi.dot(theta_);
  const Vector P_phi = P_ * phi;
  const double lambda = params_.forgetting_factor;
  const Vector gain = P_phi / (lambda + phi.dot(P_phi));
  theta_ += gain * error;
  P_ = (P_ - gain * P_phi.transpose()) / lambda;
  P_ = 0.5 * (P_ + P_.transpose());  // keep it symmetric against round-off
  const double trace = P_.trace();
  if (trace > params_.max_covariance_trace) P_ *= params_.max_covariance_trace / trace;
  ++samples_;
  return error;
}

template class RecursiveLeastSquares<2>;
template class RecursiveLeastSquares<3>;

void validate(const IdentificationParams& p, int dimension) {
  validate(p.rls, dimension);
  detail::requirePositive(p.motion_threshold, "IdentificationParams.motion_threshold");
  detail::requirePositive(p.engagement_threshold, "IdentificationParams.engagement_threshold");
}

// ---------------------------------------------------------------------------------------------

LinearPlayIdentifier::LinearPlayIdentifier(const IdentificationParams& params, const LinearPlayParams& guess,
                                           double initial_handle, MotionDirection initial_direction)
    : params_(params),
      initial_(guess),
      forward_(params.rls, Eigen::Vector2d(guess.slope, guess.intercept_forward)),
      backward_(params.rls, Eigen::Vector2d(guess.slope, guess.intercept_backward)),
      centroid_forward_(initial_handle),
      centroid_backward_(initial_handle),
      anchor_handle_(initial_handle),
      shaft_at_reversal_(0.0),
      shaft_at_reversal_known_(false),
      engaged_(true),
      direction_(initial_direction) {
  validate(params_, 2);
  validate(guess, "LinearPlayIdentifier initial_guess");
  detail::requireFinite(initial_handle, "LinearPlayIdentifier initial_handle");
}

bool LinearPlayIdentifier::addSample(double handle, double shaft) {
  if (!std::isfinite(handle) || !std::isfinite(shaft)) return false;
  const double delta = handle - anchor_handle_;
  if (std::abs(delta) < params_.motion_threshold) return false;
  const MotionDirection d = directionOf(delta);
  anchor_handle_ = handle;
  if (d != direction_) {
    direction_ = d;
    engaged_ = false;
  }
  if (!shaft_at_reversal_known_) {  // first sample ever: the play (if any) starts here
    shaft_at_reversal_ = shaft;
    shaft_at_reversal_known_ = true;
  }
  if (!engaged_) {
    // Inside the play the shaft does not follow: wait until it has visibly moved the new way.
    if ((shaft - shaft_at_reversal_) * sign(d) <= params_.engagement_threshold) return false;
    engaged_ = true;
  }
  // The latest engaged shaft value is where the next reversal's play starts from.
  shaft_at_reversal_ = shaft;
  shaft_at_reversal_known_ = true;
  const double forget = 1.0 - params_.rls.forgetting_factor;
  if (d == MotionDirection::Positive) {
    forward_.update(Eigen::Vector2d(handle, 1.0), shaft);
    centroid_forward_ = forward_.samples() == 1 ? handle : centroid_forward_ + forget * (handle - centroid_forward_);
  } else {
    backward_.update(Eigen::Vector2d(handle, 1.0), shaft);
    centroid_backward_ =
        backward_.samples() == 1 ? handle : centroid_backward_ + forget * (handle - centroid_backward_);
  }
  return true;
}

LinearPlayIdentifier::Line LinearPlayIdentifier::forward() const {
  return {forward_.estimate()(0), forward_.estimate()(1), forward_.samples()};
}
LinearPlayIdentifier::Line LinearPlayIdentifier::backward() const {
  return {backward_.estimate()(0), backward_.estimate()(1), backward_.samples()};
}

LinearPlayParams LinearPlayIdentifier::estimate() const {
  const Line f = forward(), b = backward();
  const double initial_width = initial_.intercept_backward - initial_.intercept_forward;
  LinearPlayParams out = initial_;
  if (f.samples == 0 && b.samples == 0) return out;
  if (f.samples > 0 && b.samples > 0) {
    out.slope = (f.samples * f.slope + b.samples * b.slope) / (f.samples + b.samples);
    // Re-anchor each line at its data centroid so a common slope does not tilt it off the data.
    out.intercept_forward = f.intercept + (f.slope - out.slope) * centroid_forward_;
    out.intercept_backward = b.intercept + (b.slope - out.slope) * centroid_backward_;
  } else if (f.samples > 0) {
    out.slope = f.slope;
    out.intercept_forward = f.intercept;
    out.intercept_backward = f.intercept + initial_width;
  } else {
    out.slope = b.slope;
    out.intercept_backward = b.intercept;
    out.intercept_forward = b.intercept - initial_width;
  }
  if (!(out.slope > 0.0)) return initial_;
  if (out.intercept_backward < out.intercept_forward) {
    // Noise on a backlash-free axis can cross the lines; a play operator needs width ≥ 0.
    const double mid = 0.5 * (out.intercept_backward + out.intercept_forward);
    out.intercept_forward = out.intercept_backward = mid;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------

KnobIdentifier::KnobIdentifier(const IdentificationParams& params, const KnobParams& guess, double initial_knob_deg,
                               MotionDirection initial_direction)
    : params_(params),
      initial_(guess),
      rls_(params.rls, Eigen::Vector3d(guess.slope, guess.slope * (1.0 - guess.backlash_factor_k3),
                                       guess.slope * guess.dead_zone_deg)),
      replica_(guess, initial_knob_deg, initial_direction),
      deflection_at_reversal_deg_(0.0),
      deflection_at_reversal_known_(false),
      moved_since_reversal_(true) {
  validate(params_, 3);
}

bool KnobIdentifier::addSample(double knob_deg, double theta3_rad) {
  if (!std::isfinite(knob_deg) || !std::isfinite(theta3_rad)) return false;
  const double theta_deg = (kHalfPi - theta3_rad) * detail::kRadToDeg;  // (2.22)
  const MotionDirection before = replica_.direction();
  replica_.update(knob_deg);
  const MotionDirection d = replica_.direction();
  if (d != before || !deflection_at_reversal_known_) {
    // The reading at the reversal is the reference the shaft must visibly leave.
    deflection_at_reversal_deg_ = deflection_at_reversal_known_ ? last_deflection_deg_ : theta_deg;
    deflection_at_reversal_known_ = true;
    moved_since_reversal_ = false;
  }
  last_deflection_deg_ = theta_deg;
  if (!moved_since_reversal_ &&
      (theta_deg - deflection_at_reversal_deg_) * sign(d) > params_.engagement_threshold)
    moved_since_reversal_ = true;
  // Only samples on a line of the model: engaged (replica and reading agree), outside the dead
  // zone (θ ≡ 0 carries no slope), on a line placed by the reversal rule. The dead-zone test
  // uses the replica's noise-free deflection: selecting on the noisy reading would keep the
  // samples near the dead-zone edge whose noise happens to be positive and bias the slope.
  const double predicted_deg = replica_.deflectionDeg();
  if (!replica_.followingLine() || !moved_since_reversal_ || std::abs(predicted_deg) <= params_.engagement_threshold ||
      std::abs(theta_deg) <= params_.engagement_threshold ||
      !replica_.lineFollowsReversalRule(d))
    return false;
  const Eigen::Vector3d phi(knob_deg, replica_.lineReversalDeg(d) - replica_.referenceKnobDeg(),
                            -std::copysign(1.0, predicted_deg));
  rls_.update(phi, theta_deg);
  replica_.setParams(estimate());
  return true;
}

KnobParams KnobIdentifier::estimate() const {
  const Eigen::Vector3d& p = rls_.estimate();
  if (!(p(0) > 0.0) || !p.allFinite()) return initial_;  // not enough excitation yet
  KnobParams out;
  out.slope = p(0);
  out.backlash_factor_k3 = std::clamp(1.0 - p(1) / out.slope, 0.0, 1.0);
  out.dead_zone_deg = std::max(p(2) / out.slope, 0.0);
  return out;
}

// ---- BendingLengthIdentifier -------------------------------------------------------------------

BendingLengthIdentifier::BendingLengthIdentifier(double nominal_length_mm, Params params)
    : nominal_mm_(nominal_length_mm), params_(params) {
  if (!(std::isfinite(nominal_length_mm) && nominal_length_mm > 0.0)) {
    throw std::invalid_argument("BendingLengthIdentifier: the nominal length must be > 0");
  }
  if (params_.window < 1 || params_.min_samples < 1 || params_.min_samples > params_.window ||
      !(params_.max_change > 0.0 && params_.max_change < 1.0)) {
    throw std::invalid_argument("BendingLengthIdentifier: 1 ≤ min_samples ≤ window and 0 < max_change < 1 required");
  }
}

void BendingLengthIdentifier::addLook(double chord_mm, double theta3_rad) {
  if (!std::isfinite(chord_mm) || !(chord_mm > 0.0) || !std::isfinite(theta3_rad)) return;
  const double unit_chord = model::chordLength(1.0, theta3_rad);  // sinc of the deflection
  if (!(unit_chord > 0.2)) return;  // past ≈ 150° of deflection the chord says little
  samples_.push_back(chord_mm / unit_chord);
  while (samples_.size() > params_.window) samples_.pop_front();
}

double BendingLengthIdentifier::lengthMm() const {
  if (samples_.size() < params_.min_samples) return std::numeric_limits<double>::quiet_NaN();
  std::vector<double> v(samples_.begin(), samples_.end());
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
  return std::clamp(v[v.size() / 2], nominal_mm_ * (1.0 - params_.max_change), nominal_mm_ * (1.0 + params_.max_change));
}

// ---- KnobPlayIdentifier ------------------------------------------------------------------------

KnobPlayIdentifier::KnobPlayIdentifier(const KnobParams& nominal, double initial_knob_deg,
                                       MotionDirection initial_direction, Params params)
    : params_(params), bank_(initial_knob_deg) {
  if (!(params_.k3_min >= 0.0 && params_.k3_max <= 1.0 && params_.k3_min <= params_.k3_max && params_.k3_step > 0.0)) {
    throw std::invalid_argument("KnobPlayIdentifier: the k3 grid must lie in [0, 1] with a positive step");
  }
  if (params_.min_pairs < 1 || !(params_.min_knob_change_deg >= 0.0)) {
    throw std::invalid_argument("KnobPlayIdentifier: min_pairs ≥ 1 and min_knob_change_deg ≥ 0 required");
  }
  if (nominal.hysteresis != KnobHysteresis::Play) {
    throw std::invalid_argument("KnobPlayIdentifier: identifies the play model's k3 only");
  }
  if (params_.min_backlash_deg.empty()) throw std::invalid_argument("KnobPlayIdentifier: no candidate min_backlash_deg");
  if (params_.dead_zone_offsets_deg.empty()) throw std::invalid_argument("KnobPlayIdentifier: no candidate dead zone");
  if (!(params_.dead_zone_margin_deg >= 0.0) || !std::isfinite(params_.dead_zone_margin_deg)) {
    throw std::invalid_argument("KnobPlayIdentifier: the dead-zone margin must be finite and ≥ 0");
  }
  const int n = static_cast<int>(std::floor((params_.k3_max - params_.k3_min) / params_.k3_step + 1e-9)) + 1;
  for (double dz : params_.dead_zone_offsets_deg) {
    if (!std::isfinite(dz) || nominal.dead_zone_deg + dz < 0.0) {
      throw std::invalid_argument("KnobPlayIdentifier: a candidate dead zone must be finite and ≥ 0");
    }
    for (double gap0 : params_.min_backlash_deg) {
      for (int i = 0; i < n; ++i) {
        KnobParams p = nominal;
        p.backlash_factor_k3 = params_.k3_min + i * params_.k3_step;
        p.min_backlash_deg = gap0;
        p.dead_zone_deg = nominal.dead_zone_deg + dz;
        validate(p);
        k3_.push_back(p.backlash_factor_k3);
        min_backlash_.push_back(gap0);
        dead_zone_.push_back(p.dead_zone_deg);
        nominal_dead_zone_.push_back(dz == 0.0 ? 1 : 0);
        bank_.add(p, initial_knob_deg, initial_direction);
      }
    }
  }
}

void KnobPlayIdentifier::knobReached(double knob_deg) { bank_.reached(knob_deg); }

void KnobPlayIdentifier::addLook(double deflection_deg) {
  if (!std::isfinite(deflection_deg)) return;
  bank_.look(deflection_deg, params_.min_knob_change_deg, std::numeric_limits<double>::infinity());
  best_ = chooseBest();  // the sums change only here
}

std::size_t KnobPlayIdentifier::chooseBest() const {
  const std::vector<double>& sums = bank_.errorSums();
  std::size_t b = 0, b_nominal = sums.size();
  for (std::size_t i = 0; i < sums.size(); ++i) {
    if (sums[i] < sums[b]) b = i;
    if (nominal_dead_zone_[i] && (b_nominal == sums.size() || sums[i] < sums[b_nominal])) {
      b_nominal = i;
    }
  }
  if (b_nominal < sums.size() && !nominal_dead_zone_[b] &&
      sums[b_nominal] - sums[b] < params_.dead_zone_margin_deg * bank_.pairs()) {
    return b_nominal;
  }
  return b;
}

double KnobPlayIdentifier::k3() const {
  return bank_.pairs() < params_.min_pairs ? std::numeric_limits<double>::quiet_NaN() : k3_[best_];
}

double KnobPlayIdentifier::minBacklashDeg() const {
  return bank_.pairs() < params_.min_pairs ? std::numeric_limits<double>::quiet_NaN() : min_backlash_[best_];
}

double KnobPlayIdentifier::deadZoneDeg() const {
  return bank_.pairs() < params_.min_pairs ? std::numeric_limits<double>::quiet_NaN() : dead_zone_[best_];
}

// ---- LinearPlayHypotheses ----------------------------------------------------------------------

LinearPlayHypotheses::LinearPlayHypotheses(const LinearPlayParams& nominal, double initial_handle,
                                           MotionDirection initial_direction, Params params)
    : params_(params), bank_(initial_handle) {
  if (!(params_.slope_min > 0.0 && params_.slope_min <= params_.slope_max && params_.slope_step > 0.0) ||
      !std::isfinite(params_.slope_max)) {
    throw std::invalid_argument("LinearPlayHypotheses: the slope grid must be positive with a positive step");
  }
  if (!(params_.backlash_min >= 0.0 && params_.backlash_min <= params_.backlash_max && params_.backlash_step > 0.0) ||
      !std::isfinite(params_.backlash_max)) {
    throw std::invalid_argument("LinearPlayHypotheses: the backlash grid must be ≥ 0 with a positive step");
  }
  if (params_.min_pairs < 1 || !(params_.min_handle_change >= 0.0) || !(params_.max_pair_error > 0.0)) {
    throw std::invalid_argument("LinearPlayHypotheses: min_pairs ≥ 1, min_handle_change ≥ 0, max_pair_error > 0 required");
  }
  validate(nominal, "LinearPlayHypotheses nominal");
  const int ns = static_cast<int>(std::floor((params_.slope_max - params_.slope_min) / params_.slope_step + 1e-9)) + 1;
  const int nb =
      static_cast<int>(std::floor((params_.backlash_max - params_.backlash_min) / params_.backlash_step + 1e-9)) + 1;
  for (int b = 0; b < nb; ++b) {
    for (int k = 0; k < ns; ++k) {
      LinearPlayParams p = nominal;
      p.slope = params_.slope_min + k * params_.slope_step;
      p.intercept_backward = p.intercept_forward + (params_.backlash_min + b * params_.backlash_step) * p.slope;
      bank_.add(p, initial_handle, initial_direction);
    }
  }
}

void LinearPlayHypotheses::handleReached(double handle) { bank_.reached(handle); }

void LinearPlayHypotheses::addLook(double shaft) {
  if (bank_.look(shaft, params_.min_handle_change, params_.max_pair_error)) {
    const std::vector<double>& sums = bank_.errorSums();
    best_ = static_cast<std::size_t>(std::min_element(sums.begin(), sums.end()) - sums.begin());
  }
}

}  // namespace cathnav::control
