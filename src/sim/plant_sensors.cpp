#include "cathnav/sim/plant_sensors.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cathnav/common/numbers.hpp"


namespace cathnav::sim {

namespace {
const double kInvSqrt3 = 1.0 / std::sqrt(3.0);

Eigen::Quaterniond rotationFromVector(const Eigen::Vector3d& v_rad) {
  const double angle = v_rad.norm();
  if (angle < 1e-300) return Eigen::Quaterniond::Identity();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, v_rad / angle));
}

Eigen::Vector3d gaussianVector(std::mt19937_64& rng, double sigma) {
  std::normal_distribution<double> n(0.0, sigma);
  const double x = n(rng);
  const double y = n(rng);
  const double z = n(rng);
  return {x, y, z};
}

int index(SensorSlot s) { return static_cast<int>(s); }
}  // namespace

TrackerErrorModel::TrackerErrorModel(const TrackerErrorParams& p, const Eigen::Vector3d& bias_center_mm,
                                     std::uint64_t seed)
    : p_(p), bias_center_mm_(bias_center_mm), noise_rng_(seed ^ 0x6e6f697365303031ULL) {
  // Accuracy and precision are 3-D RMS figures: each axis gets σ/√3.
  std::mt19937_64 bias_rng(seed ^ 0x6269617330303031ULL);
  bias_translation_mm_ = gaussianVector(bias_rng, p_.accuracy_mm * kInvSqrt3);
  bias_rotation_ = rotationFromVector(gaussianVector(bias_rng, p_.accuracy_deg * kDegToRad * kInvSqrt3));
  for (int r = 0; r < 3; ++r) {
    bias_gradient_.row(r) = gaussianVector(bias_rng, p_.bias_gradient * kInvSqrt3).transpose();
  }
  drift_direction_ = gaussianVector(bias_rng, 1.0).normalized();
  std::uniform_real_distribution<double> phase(0.0, 2.0 * kPi);
  drift_phase_rad_ = phase(bias_rng);
  for (auto& d : distortion_direction_) d = gaussianVector(bias_rng, 1.0).normalized();
}

model::SensorPose TrackerErrorModel::biased(SensorSlot slot, const model::SensorPose& truth, double t_s) const {
  const Eigen::Vector3d rel = truth.position_mm - bias_center_mm_;
  const double drift = p_.bias_drift_period_s > 0.0
                           ? p_.bias_drift_mm * std::sin(2.0 * kPi * t_s / p_.bias_drift_period_s + drift_phase_rad_)
                           : 0.0;
  model::SensorPose out;
  out.position_mm = bias_center_mm_ + bias_rotation_ * rel + bias_translation_mm_ + bias_gradient_ * rel +
                    drift * drift_direction_ +
                    distortion_ * p_.bias_mm_per_distortion * distortion_direction_[index(slot)];
  out.orientation = (bias_rotation_ * truth.orientation).normalized();
  return out;
}

SimulatedSensorReading TrackerErrorModel::read(SensorSlot slot, const model::SensorPose& truth, double t_s) {
  const double scale = 1.0 + p_.noise_per_distortion * distortion_;
  const Eigen::Vector3d dp = gaussianVector(noise_rng_, p_.precision_mm * kInvSqrt3 * scale);
  const Eigen::Vector3d dr = gaussianVector(noise_rng_, p_.precision_deg * kDegToRad * kInvSqrt3 * scale);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const bool dropped = uniform(noise_rng_) < p_.missing_probability;
  std::normal_distribution<double> unit(0.0, 1.0);
  const double rms_jitter = unit(noise_rng_);

  SimulatedSensorReading r;
  const model::SensorPose b = biased(slot, truth, t_s);
  r.pose.position_mm = b.position_mm + dp;
  r.pose.orientation = (rotationFromVector(dr) * b.orientation).normalized();
  r.rms_error =
      std::max(0.0, p_.rms_error_nominal * (1.0 + 0.1 * rms_jitter) + p_.rms_error_per_distortion * distortion_);

  // The characterized volume, judged on the true coil position.
  const Eigen::Vector3d& x = truth.position_mm;
  const Eigen::Vector3d below = p_.volume_min_mm - x;
  const Eigen::Vector3d above = x - p_.volume_max_mm;
  const double outside_by = std::max(below.maxCoeff(), above.maxCoeff());  // > 0: outside
  r.out_of_volume = outside_by > 0.0;
  r.partially_out_of_volume = !r.out_of_volume && outside_by > -p_.partial_margin_mm;

  bool forced = false;
  for (const Span& s : forced_missing_) {
    if (s.slot == slot && t_s >= s.t_begin_s && t_s < s.t_end_s) forced = true;
  }
  r.plugged_in = plugged_in_[index(slot)];
  r.missing = !r.plugged_in || dropped || forced || outside_by > p_.lost_margin_mm;
  return r;
}

void TrackerErrorModel::forceMissing(SensorSlot slot, double t_begin_s, double t_end_s) {
  if (!(t_end_s >= t_begin_s)) throw std::invalid_argument("forceMissing: end before begin");
  forced_missing_.push_back({slot, t_begin_s, t_end_s});
}

void TrackerErrorModel::setDistortion(double level) {
  if (!(level >= 0.0) || !std::isfinite(level)) throw std::invalid_argument("setDistortion: level must be >= 0");
  distortion_ = level;
}

void TrackerErrorModel::setPluggedIn(SensorSlot slot, bool plugged_in) { plugged_in_[index(slot)] = plugged_in; }

}  // namespace cathnav::sim
