#include "cathnav/sim/plant_transfer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cathnav/common/numbers.hpp"

namespace cathnav::sim {

PlayOperator::PlayOperator(double base_half_width, double growth) : h0_(base_half_width), beta_(growth) {
  if (!(h0_ >= 0.0) || !(beta_ >= 0.0) || !(beta_ < 1.0)) {
    throw std::invalid_argument("PlayOperator: need half width >= 0 and 0 <= growth < 1");
  }
}

double PlayOperator::halfWidth(double output) const { return h0_ + beta_ * std::abs(output); }

double PlayOperator::step(double x) {
  // The band edges are the outputs y with y + h(y) = x (pushed from below) and
  // y − h(y) = x (pushed from above). Both are monotone in x and lower ≤ upper because
  // h ≥ 0, so clamping keeps the output continuous and path independent on monotone input.
  const double a = x - h0_;
  const double lower = a >= 0.0 ? a / (1.0 + beta_) : a / (1.0 - beta_);
  const double b = x + h0_;
  const double upper = b >= 0.0 ? b / (1.0 - beta_) : b / (1.0 + beta_);
  y_ = std::clamp(y_, lower, upper);
  return y_;
}

// ---- knob ------------------------------------------------------------------------------

KnobTransfer::KnobTransfer(const KnobTransferParams& p)
    : p_(p), play_(0.5 * p.min_backlash_deg, 0.5 * p.cam_ratio * (1.0 - p.k3)) {}

double KnobTransfer::deflectionForCam(double cam_deg) const {
  // (2.23) with the dead zone taken as an offset of the knob angle: θ = slope·(θknob − θ0) for
  // θknob > θ0 (the printed "+ θ0" would deflect a knob at rest). The slope softens
  // quadratically towards the end of the range, which is what gives the line fits of §4.2
  // an RMSE of about a degree.
  const double full = std::max(p_.range_deg - p_.dead_zone_deg, 1e-9);
  const double u = std::clamp(std::abs(cam_deg) - p_.dead_zone_deg, 0.0, full);
  const double theta = p_.slope * (u - p_.end_softening * u * u / (2.0 * full));
  return cam_deg < 0.0 ? -theta : theta;
}

double KnobTransfer::step(double knob_deg) {
  const double knob = std::clamp(knob_deg, -p_.range_deg, p_.range_deg);  // the knob's stop
  deflection_deg_ = deflectionForCam(play_.step(knob));
  return deflection_deg_;
}

void KnobTransfer::reset(double knob_deg) {
  play_.reset(0.0);
  step(knob_deg);
}

// ---- twist -----------------------------------------------------------------------------

TwistTransfer::TwistTransfer(const TwistTransferParams& p) : p_(p), play_(0.5 * p.backlash_deg, p.windup_per_deg) {
  if (p_.stick_slip_deg < 0.0 || !(p_.stick_slip_period_deg > 0.0))
    throw std::invalid_argument("TwistTransfer: stick-slip height must be >= 0 and its period > 0");
  free_deg_ = theta2_deg_ = p_.offset_deg;
}

double TwistTransfer::step(double twist_deg) {
  free_deg_ = p_.k2 * play_.step(twist_deg) + p_.offset_deg;  // (2.25)
  theta2_deg_ = p_.stick_slip_deg > 0.0 ? stickSlip(free_deg_) : free_deg_;
  return theta2_deg_;
}

double TwistTransfer::stickSlip(double free_deg) const {
  const double D = p_.stick_slip_deg, P = p_.stick_slip_period_deg, th = theta2_deg_;
  const double c = 1.0 + D / P;  // slope of θ ± h(θ) inside one cell
  // A non-finite angle passes through as it did without the element (and cannot spin the loops).
  if (!std::isfinite(free_deg) || !std::isfinite(th)) return free_deg;
  auto cellOf = [&](double x) { return std::floor(x / P); };
  const double frac = th / P - cellOf(th);  // where the shaft is inside its cell of the texture
  if (free_deg > th + D * frac) {
    // Forward: the least θ' ≥ θ with θ' + h₊(θ') ≥ free. Inside cell k, θ' + h₊ = c·θ' − D·k.
    for (double k = cellOf(th);; k += 1.0) {
      const double x = (free_deg + D * k) / c;
      if (x < (k + 1.0) * P) return std::max(x, std::max(th, k * P));
    }
  }
  if (free_deg < th - D * (1.0 - frac)) {
    // Backward: the greatest θ' ≤ θ with θ' − h₋(θ') ≤ free. Inside cell k, θ' − h₋ = c·θ' − D·(k + 1).
    for (double k = cellOf(th);; k -= 1.0) {
      const double x = (free_deg + D * (k + 1.0)) / c;
      if (x >= k * P) return std::min(x, th);
    }
  }
  return th;  // inside the band: the shaft sticks
}

void TwistTransfer::reset(double twist_deg) {
  play_.reset(0.0);
  free_deg_ = theta2_deg_ = p_.offset_deg;  // relaxed at the handle zero, then moved to twist_deg
  step(twist_deg);
}

// ---- translation -----------------------------------------------------------------------

TranslationTransfer::TranslationTransfer(const TranslationTransferParams& p) : p_(p), play_(0.5 * p.backlash_mm, 0.0) {}

double TranslationTransfer::step(double travel_mm) {
  d1_mm_ = p_.k1 * play_.step(travel_mm - p_.zero_travel_mm);  // (2.26)
  return d1_mm_;
}

void TranslationTransfer::reset(double travel_mm) {
  play_.reset(0.0);
  step(travel_mm);
}

// ---- all three -------------------------------------------------------------------------

HandleToShaftTransfer::HandleToShaftTransfer(const KnobTransferParams& knob, const TwistTransferParams& twist,
                                             const TranslationTransferParams& translation)
    : knob_(knob), twist_(twist), translation_(translation) {}

model::ShaftJoints HandleToShaftTransfer::step(const model::HandlePosition& h) {
  translation_.step(h.travel_mm);
  twist_.step(h.twist_deg);
  knob_.step(h.knob_deg);
  return joints();
}

model::ShaftJoints HandleToShaftTransfer::joints() const {
  model::ShaftJoints q;
  q.d1_mm = translation_.d1_mm();
  q.theta2_rad = twist_.theta2_deg() * kDegToRad;
  q.theta3_rad = (90.0 - knob_.deflection_deg()) * kDegToRad;  // (2.22) θ = π/2 − θ3
  return q;
}

void HandleToShaftTransfer::placeAt(const model::HandlePosition& h) {
  translation_.reset(h.travel_mm);
  twist_.reset(h.twist_deg);
  knob_.reset(h.knob_deg);
}

}  // namespace cathnav::sim
