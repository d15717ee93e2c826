#include "cathnav/control/nav_observer.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "cathnav/common/numbers.hpp"

namespace cathnav::control {
namespace {

bool usable(const TrackedSensor& s, double max_rms) {
  return s.valid && s.pose.position_mm.allFinite() && s.pose.orientation.coeffs().allFinite() &&
         s.pose.orientation.norm() > 0.5 && !(s.rms_error > max_rms);
}

Eigen::Matrix3d rotZ(double a) {
  Eigen::Matrix3d R;
  R << std::cos(a), -std::sin(a), 0, std::sin(a), std::cos(a), 0, 0, 0, 1;
  return R;
}

// Twist angle about z of a relative rotation (swing–twist split): the rotation about z of the
// quaternion's projection onto the z axis.
double twistAboutZ(const Eigen::Matrix3d& R_rel) {
  const Eigen::Quaterniond q(R_rel);
  return 2.0 * std::atan2(q.z(), q.w());
}

}  // namespace

ShaftObserver::ShaftObserver(const model::CalibrationVectors& calibration, ObserverParams params)
    : calibration_(calibration), params_(params) {}

void ShaftObserver::reset() {
  frozen_ = false;
  twist_unwrapped_ = 0.0;
  history_.clear();
}

bool ShaftObserver::ingest(const TrackerFrame& frame) {
  if (!(frame.timestamp_s > last_frame_t_s_)) return false;
  last_frame_t_s_ = frame.timestamp_s;
  const auto& base = frame.coil(TrackedCoil::Base);
  const auto& tip = frame.coil(TrackedCoil::Tip);
  if (!usable(base, params_.max_rms_error) || !usable(tip, params_.max_rms_error)) return false;

  model::SensorPose s1 = base.pose, s2 = tip.pose;
  s1.orientation.normalize();
  s2.orientation.normalize();
  const model::KeyPositions k = model::keyPositions(s1, s2, calibration_);  // Alg 3.3
  const Eigen::Matrix3d R_tracker_S1 = s1.orientation.toRotationMatrix();
  if (!frozen_) {
    R_tracker_S1_frozen_ = R_tracker_S1;
    twist_unwrapped_ = 0.0;
    frozen_ = true;
  }
  // Unwrap the twist so that it stays continuous through ±π and beyond (±540° of handle).
  double phi = twistAboutZ(R_tracker_S1_frozen_.transpose() * R_tracker_S1);
  phi += 2.0 * kPi * std::round((twist_unwrapped_ - phi) / (2.0 * kPi));
  twist_unwrapped_ = phi;

  BaseFrameSample s;
  s.t_s = frame.timestamp_s;
  s.twist_rad = phi;
  s.R_tracker_F = R_tracker_S1 * rotZ(-phi);
  s.observation.o1_tracker_mm = k.o1_mm;
  s.observation.o4_tracker_mm = k.o4_mm;
  s.observation.o6_tracker_mm = k.o6_mm;
  s.observation.R_tracker_base = R_tracker_S1;  // (3.12) for the differential estimates (3.3)–(3.6)
  s.tip_F = s.R_tracker_F.transpose() * (k.o6_mm - k.o1_mm);
  s.o4_F = s.R_tracker_F.transpose() * (k.o4_mm - k.o1_mm);
  const auto& ref = frame.coil(TrackedCoil::Reference);
  if (ref.valid && ref.pose.position_mm.allFinite()) {
    s.has_reference = true;
    s.reference_F = s.R_tracker_F.transpose() * (ref.pose.position_mm - k.o1_mm);
    s.reference_axis_F = s.R_tracker_F.transpose() * (ref.pose.orientation.normalized() * Eigen::Vector3d::UnitZ());
  }
  if (!s.tip_F.allFinite() || !s.o4_F.allFinite()) return false;
  history_.push_back(s);
  last_usable_s_ = s.t_s;
  while (!history_.empty() && history_.front().t_s < s.t_s - params_.history_s) history_.pop_front();
  return true;
}

std::optional<BaseFrameSample> ShaftObserver::latest() const {
  if (history_.empty()) return std::nullopt;
  return history_.back();
}

WindowMean ShaftObserver::mean(double t_from_s, double t_to_s) const {
  WindowMean m;
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (it->t_s > t_to_s) continue;
    if (it->t_s < t_from_s) break;
    if (m.samples == 0) m.last_t_s = it->t_s;
    m.first_t_s = it->t_s;
    ++m.samples;
    m.tip_F += it->tip_F;
    m.o4_F += it->o4_F;
    m.twist_rad += it->twist_rad;
    if (it->has_reference) {
      ++m.reference_samples;
      m.reference_F += it->reference_F;
      // A coil axis has no preferred sign for this purpose: align each with the first one.
      const double sign = m.reference_axis_F.dot(it->reference_axis_F) < 0.0 ? -1.0 : 1.0;
      m.reference_axis_F += sign * it->reference_axis_F;
    }
  }
  if (m.samples > 0) {
    m.tip_F /= m.samples;
    m.o4_F /= m.samples;
    m.twist_rad /= m.samples;
  }
  if (m.reference_samples > 0) {
    m.reference_F /= m.reference_samples;
    if (m.reference_axis_F.norm() > 0.0) m.reference_axis_F.normalize();
  }
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (it->t_s > t_to_s) continue;
    if (it->t_s < t_from_s) break;
    m.tip_spread_mm = std::max(m.tip_spread_mm, (it->tip_F - m.tip_F).norm());
    if (it->has_reference) m.reference_spread_mm = std::max(m.reference_spread_mm, (it->reference_F - m.reference_F).norm());
  }
  return m;
}

ShaftObserver::RelativeBand ShaftObserver::relativeBand(double t_from_s, double t_to_s, const Eigen::Vector3d& direction,
                                                        int smooth_frames, double quantile) const {
  std::vector<double> r;
  for (const BaseFrameSample& s : history_) {
    if (s.t_s < t_from_s || s.t_s > t_to_s || !s.has_reference) continue;
    r.push_back((s.tip_F - s.reference_F).dot(direction));
  }
  RelativeBand band;
  const int n = static_cast<int>(r.size());
  const int w = std::max(1, smooth_frames);
  if (n < w) return band;
  std::vector<double> smooth;
  smooth.reserve(static_cast<std::size_t>(n - w + 1));
  double sum = 0.0;
  for (int i = 0; i < n; ++i) {
    sum += r[static_cast<std::size_t>(i)];
    if (i >= w) sum -= r[static_cast<std::size_t>(i - w)];
    if (i >= w - 1) smooth.push_back(sum / w);
  }
  std::sort(smooth.begin(), smooth.end());
  const double qn = std::clamp(quantile, 0.0, 0.5);
  const auto at = [&](double q) {
    const std::size_t k = static_cast<std::size_t>(std::lround(q * static_cast<double>(smooth.size() - 1)));
    return smooth[k];
  };
  band.samples = static_cast<int>(smooth.size());
  band.low_mm = at(qn);
  band.high_mm = at(1.0 - qn);
  return band;
}

double ShaftObserver::referenceSteadySince(double t_from_s, double t_to_s, double jump_mm) const {
  const BaseFrameSample* later = nullptr;  // the next newer sample with a reference
  for (auto it = history_.rbegin(); it != history_.rend(); ++it) {
    if (it->t_s > t_to_s || !it->has_reference) continue;
    if (it->t_s < t_from_s) break;
    if (later && (later->reference_F - it->reference_F).norm() > jump_mm) return later->t_s;
    later = &*it;
  }
  return t_from_s;
}

Eigen::Vector3d ShaftObserver::trackerPointInF(const Eigen::Vector3d& p_tracker_mm) const {
  if (history_.empty()) return Eigen::Vector3d::Constant(std::nan(""));
  const auto& s = history_.back();
  return s.R_tracker_F.transpose() * (p_tracker_mm - s.observation.o1_tracker_mm);
}

Eigen::Vector3d ShaftObserver::trackerVectorInF(const Eigen::Vector3d& v_tracker) const {
  if (history_.empty()) return Eigen::Vector3d::Constant(std::nan(""));
  return history_.back().R_tracker_F.transpose() * v_tracker;
}

double ShaftObserver::cardiacPeriod(double now_s, double fallback_s) const {
  // Uniformly spaced samples are assumed (a 40 Hz tracker); dropped frames only blur the peak.
  std::vector<Eigen::Vector3d> x;
  std::vector<double> t;
  bool use_reference = false;
  int with_ref = 0, total = 0;
  for (const auto& s : history_) {
    if (s.t_s < now_s - params_.period_search_span_s || s.t_s > now_s) continue;
    ++total;
    if (s.has_reference) ++with_ref;
  }
  use_reference = total > 0 && with_ref == total;
  for (const auto& s : history_) {
    if (s.t_s < now_s - params_.period_search_span_s || s.t_s > now_s) continue;
    x.push_back(use_reference ? s.reference_F : s.tip_F);
    t.push_back(s.t_s);
  }
  const std::size_t n = x.size();
  if (n < 16) return fallback_s;
  const double dt = (t.back() - t.front()) / static_cast<double>(n - 1);
  if (!(dt > 0.0)) return fallback_s;
  // At least two cycles of the fastest heart; lags are searched up to half the span only.
  if (t.back() - t.front() < 2.0 * params_.min_period_s) return fallback_s;
  // Remove a linear trend (breathing residue, slow motion) per coordinate.
  const double tm = 0.5 * (t.front() + t.back());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), slope = Eigen::Vector3d::Zero();
  double stt = 0.0;
  for (std::size_t i = 0; i < n; ++i) mean += x[i];
  mean /= static_cast<double>(n);
  for (std::size_t i = 0; i < n; ++i) {
    slope += (t[i] - tm) * (x[i] - mean);
    stt += (t[i] - tm) * (t[i] - tm);
  }
  if (stt > 0.0) slope /= stt;
  for (std::size_t i = 0; i < n; ++i) x[i] -= mean + slope * (t[i] - tm);

  const int lag_min = std::max(1, static_cast<int>(std::floor(params_.min_period_s / dt)));
  const int lag_max = std::min(static_cast<int>(n) / 2, static_cast<int>(std::ceil(params_.max_period_s / dt)));
  if (lag_max <= lag_min + 1) return fallback_s;
  std::vector<double> r(static_cast<std::size_t>(lag_max + 2), 0.0);
  double r0 = 0.0;
  for (std::size_t i = 0; i < n; ++i) r0 += x[i].squaredNorm();
  if (!(r0 > 0.0)) return fallback_s;
  for (int lag = lag_min - 1; lag <= lag_max + 1; ++lag) {
    if (lag < 0 || lag >= static_cast<int>(n)) continue;
    double acc = 0.0;
    for (std::size_t i = 0; i + static_cast<std::size_t>(lag) < n; ++i) acc += x[i].dot(x[i + lag]);
    // Unbiased normalisation so that long lags are not penalised.
    r[static_cast<std::size_t>(lag)] = acc / static_cast<double>(n - lag) / (r0 / static_cast<double>(n));
  }
  // Local maxima of the autocorrelation; multiples of the period give peaks about as high as
  // the fundamental, so the earliest peak close to the highest one is the period.
  std::vector<int> peaks;
  double r_max = 0.0;
  for (int lag = lag_min; lag <= lag_max; ++lag) {
    const double c = r[static_cast<std::size_t>(lag)];
    if (c > 0.3 && c > r[static_cast<std::size_t>(lag - 1)] && c >= r[static_cast<std::size_t>(lag + 1)]) {
      peaks.push_back(lag);
      r_max = std::max(r_max, c);
    }
  }
  int best = -1;
  for (int lag : peaks) {
    if (r[static_cast<std::size_t>(lag)] >= 0.85 * r_max) {
      best = lag;
      break;
    }
  }
  if (best < 0) return fallback_s;
  // Parabolic interpolation of the peak for sub-sample resolution.
  const double ym = r[static_cast<std::size_t>(best - 1)], y0 = r[static_cast<std::size_t>(best)],
               yp = r[static_cast<std::size_t>(best + 1)];
  const double denom = ym - 2.0 * y0 + yp;
  const double shift = denom < 0.0 ? 0.5 * (ym - yp) / denom : 0.0;
  return (static_cast<double>(best) + std::clamp(shift, -0.5, 0.5)) * dt;
}

}  // namespace cathnav::control
