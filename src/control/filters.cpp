#include "cathnav/control/filters.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>

#include "cathnav/common/numbers.hpp"
#include "param_checks.hpp"

namespace cathnav::control {

namespace {

void requireBelowNyquist(double f, double fs, const char* field) {
  detail::requirePositive(fs, "sample_rate_hz");
  detail::requirePositive(f, field);
  if (!(f < 0.5 * fs)) detail::badParam(field, "must be below the Nyquist frequency " + std::to_string(0.5 * fs), f);
}

BiquadCoefficients normalised(double b0, double b1, double b2, double a0, double a1, double a2) {
  return {b0 / a0, b1 / a0, b2 / a0, a1 / a0, a2 / a0};
}

bool stable(const BiquadCoefficients& c) { return std::abs(c.a2) < 1.0 && std::abs(c.a1) < 1.0 + c.a2; }

std::vector<BiquadCoefficients> sectionsFor(const DisturbanceFilterParams& p) {
  switch (p.kind) {
    case DisturbanceFilterKind::MovingAverage: return {{1.0, 0.0, 0.0, 0.0, 0.0}};  // pass-through, unused
    case DisturbanceFilterKind::ButterworthLowPass: return {designButterworthLowPass(p.cutoff_hz, p.sample_rate_hz)};
    case DisturbanceFilterKind::Notch: return {designNotch(p.notch_center_hz, p.notch_quality, p.sample_rate_hz)};
    case DisturbanceFilterKind::NotchThenLowPass:
      return {designNotch(p.notch_center_hz, p.notch_quality, p.sample_rate_hz),
              designButterworthLowPass(p.cutoff_hz, p.sample_rate_hz)};
  }
  throw std::invalid_argument("DisturbanceFilterParams.kind is not a known filter");
}
}  // namespace

// ---------------------------------------------------------------------------------------------

MovingAverageFilter::MovingAverageFilter(int window) {
  detail::requirePositiveInt(window, "MovingAverageFilter window");
  buffer_.assign(static_cast<std::size_t>(window), Eigen::Vector3d::Zero());
}

Eigen::Vector3d MovingAverageFilter::update(const Eigen::Vector3d& sample) {
  const int n = window();
  buffer_[static_cast<std::size_t>(next_)] = sample;
  next_ = (next_ + 1) % n;
  if (filled_ < n) ++filled_;
  // Summing the window afresh each time (≤ a few dozen adds) avoids the drift of a running sum.
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (int i = 0; i < filled_; ++i) sum += buffer_[static_cast<std::size_t>(i)];
  return sum / static_cast<double>(filled_);
}

void MovingAverageFilter::reset() {
  next_ = 0;
  filled_ = 0;
}

// ---------------------------------------------------------------------------------------------

BiquadCoefficients designButterworthLowPass(double cutoff_hz, double fs) {
  requireBelowNyquist(cutoff_hz, fs, "cutoff_hz");
  const double w0 = 2.0 * kPi * cutoff_hz / fs;
  const double cw = std::cos(w0);
  const double alpha = std::sin(w0) / (2.0 * (1.0 / std::sqrt(2.0)));  // Q = 1/√2: maximally flat
  return normalised((1.0 - cw) / 2.0, 1.0 - cw, (1.0 - cw) / 2.0, 1.0 + alpha, -2.0 * cw, 1.0 - alpha);
}

BiquadCoefficients designNotch(double center_hz, double quality_factor, double fs) {
  requireBelowNyquist(center_hz, fs, "center_hz");
  detail::requirePositive(quality_factor, "quality_factor");
  const double w0 = 2.0 * kPi * center_hz / fs;
  const double cw = std::cos(w0);
  const double alpha = std::sin(w0) / (2.0 * quality_factor);
  return normalised(1.0, -2.0 * cw, 1.0, 1.0 + alpha, -2.0 * cw, 1.0 - alpha);
}

std::complex<double> frequencyResponse(const BiquadCoefficients& c, double f, double fs) {
  const std::complex<double> z1 = std::polar(1.0, -2.0 * kPi * f / fs);  // z⁻¹ on the unit circle
  const std::complex<double> z2 = z1 * z1;
  return (c.b0 + c.b1 * z1 + c.b2 * z2) / (1.0 + c.a1 * z1 + c.a2 * z2);
}

double groupDelaySeconds(const BiquadCoefficients& c, double f, double fs) {
  const double h = 1e-4 * fs;  // Hz; the phase is smooth on this scale away from a notch centre
  const double lo = std::max(f - h, 0.0), hi = f + h;
  const double dphi = std::arg(frequencyResponse(c, hi, fs) / frequencyResponse(c, lo, fs));
  return -dphi / (2.0 * kPi * (hi - lo));
}

BiquadCascade::BiquadCascade(std::vector<BiquadCoefficients> sections) : sections_(std::move(sections)) {
  if (sections_.empty()) throw std::invalid_argument("BiquadCascade needs at least one section");
  for (const auto& c : sections_) {
    if (!stable(c)) throw std::invalid_argument("BiquadCascade: a section has poles on or outside the unit circle");
  }
  s1_.assign(sections_.size(), Eigen::Vector3d::Zero());
  s2_.assign(sections_.size(), Eigen::Vector3d::Zero());
}

Eigen::Vector3d BiquadCascade::update(const Eigen::Vector3d& sample) {
  Eigen::Vector3d x = sample;
  for (std::size_t k = 0; k < sections_.size(); ++k) {
    const BiquadCoefficients& c = sections_[k];
    const Eigen::Vector3d y = c.b0 * x + s1_[k];
    s1_[k] = c.b1 * x - c.a1 * y + s2_[k];
    s2_[k] = c.b2 * x - c.a2 * y;
    x = y;
  }
  primed_ = true;
  return x;
}

void BiquadCascade::reset(const Eigen::Vector3d& steady_input) {
  Eigen::Vector3d x = steady_input;
  for (std::size_t k = 0; k < sections_.size(); ++k) {
    const BiquadCoefficients& c = sections_[k];
    const Eigen::Vector3d y = c.dcGain() * x;
    // Fixed point of the DF-II-T recursion for a constant input x with output y.
    s2_[k] = c.b2 * x - c.a2 * y;
    s1_[k] = c.b1 * x - c.a1 * y + s2_[k];
    x = y;
  }
  primed_ = true;
}

// ---------------------------------------------------------------------------------------------

void validate(const DisturbanceFilterParams& p) {
  detail::requirePositive(p.sample_rate_hz, "DisturbanceFilterParams.sample_rate_hz");
  switch (p.kind) {
    case DisturbanceFilterKind::MovingAverage:
      detail::requirePositiveInt(p.window, "DisturbanceFilterParams.window");
      return;
    case DisturbanceFilterKind::NotchThenLowPass:
    case DisturbanceFilterKind::ButterworthLowPass:
      requireBelowNyquist(p.cutoff_hz, p.sample_rate_hz, "DisturbanceFilterParams.cutoff_hz");
      if (p.kind == DisturbanceFilterKind::ButterworthLowPass) return;
      [[fallthrough]];
    case DisturbanceFilterKind::Notch:
      requireBelowNyquist(p.notch_center_hz, p.sample_rate_hz, "DisturbanceFilterParams.notch_center_hz");
      detail::requirePositive(p.notch_quality, "DisturbanceFilterParams.notch_quality");
      return;
  }
  throw std::invalid_argument("DisturbanceFilterParams.kind is not a known filter");
}

namespace {
const DisturbanceFilterParams& validated(const DisturbanceFilterParams& p) {
  validate(p);
  return p;
}
}  // namespace

DisturbanceFilter::DisturbanceFilter(const DisturbanceFilterParams& params)
    : params_(validated(params)),
      moving_average_(params.kind == DisturbanceFilterKind::MovingAverage ? params.window : 1),
      biquads_(sectionsFor(params)) {}

Eigen::Vector3d DisturbanceFilter::update(const Eigen::Vector3d& sample) {
  if (params_.kind == DisturbanceFilterKind::MovingAverage) return moving_average_.update(sample);
  if (!biquads_.primed()) biquads_.reset(sample);
  return biquads_.update(sample);
}

void DisturbanceFilter::reset() {
  moving_average_.reset();
  biquads_ = BiquadCascade(sectionsFor(params_));
}

}  // namespace cathnav::control
