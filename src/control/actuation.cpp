#include "cathnav/control/actuation.hpp"

#include <algorithm>
#include <cmath>

#include "cathnav/common/numbers.hpp"
#include "param_checks.hpp"

namespace cathnav::control {


// ---------------------------------------------------------------------------------------------
// Knob

void validate(const KnobParams& p) {
  detail::requirePositive(p.slope, "KnobParams.slope");
  detail::requireNonNegative(p.dead_zone_deg, "KnobParams.dead_zone_deg");
  detail::requireInRange(p.backlash_factor_k3, 0.0, 1.0, "KnobParams.backlash_factor_k3");
  if (p.hysteresis != KnobHysteresis::ReversalLines && p.hysteresis != KnobHysteresis::Play)
    detail::badParam("KnobParams.hysteresis", "is not a known model", static_cast<double>(static_cast<int>(p.hysteresis)));
  detail::requireNonNegative(p.cam_ratio, "KnobParams.cam_ratio");
  detail::requireNonNegative(p.min_backlash_deg, "KnobParams.min_backlash_deg");
  // The band's half-width grows by β = r_cam(1 − k3)/2 per degree of u; β ≥ 1 would let the band
  // outrun the knob and the engaged angle could never be pushed.
  if (p.hysteresis == KnobHysteresis::Play && 0.5 * p.cam_ratio * (1.0 - p.backlash_factor_k3) >= 1.0)
    detail::badParam("KnobParams.cam_ratio", "r_cam(1 − k3)/2 must be < 1 for the play model", p.cam_ratio);
}

double DeflectionMap::playHalfWidth(double u) const {
  return 0.5 * (params_.min_backlash_deg + params_.cam_ratio * (1.0 - params_.backlash_factor_k3) * std::abs(u));
}

double DeflectionMap::playPushed(double x, MotionDirection d) const {
  // Lower edge pushed (Positive): u + h(u) = x; upper edge (Negative): u − h(u) = x, with
  // h(u) = h0 + β|u|. Each is linear on either side of u = 0; the side is the sign of the result.
  const double h0 = 0.5 * params_.min_backlash_deg;
  const double beta = 0.5 * params_.cam_ratio * (1.0 - params_.backlash_factor_k3);
  if (d == MotionDirection::Positive) {
    const double up = (x - h0) / (1.0 + beta);
    return up >= 0.0 ? up : (x - h0) / (1.0 - beta);
  }
  const double down = (x + h0) / (1.0 + beta);
  return down <= 0.0 ? down : (x + h0) / (1.0 - beta);
}

DeflectionMap::DeflectionMap(const KnobParams& params, double initial_knob_deg, MotionDirection initial_direction)
    : params_(params),
      knob_deg_(initial_knob_deg),
      engaged_deg_(initial_knob_deg),
      reference_deg_(initial_knob_deg),
      last_reversal_deg_(initial_knob_deg),
      line_positive_{0.0, initial_knob_deg, true},
      line_negative_{0.0, initial_knob_deg, true},
      stroke_engaged_(true),
      following_line_(true),
      direction_(initial_direction) {
  validate(params_);
  detail::requireFinite(initial_knob_deg, "DeflectionMap initial_knob_deg");
  // Play: the knob reached its angle moving in initial_direction, so it pushes that band edge.
  if (params_.hysteresis == KnobHysteresis::Play) engaged_deg_ = playPushed(initial_knob_deg, initial_direction);
}

void DeflectionMap::setParams(const KnobParams& params) {
  validate(params);
  params_ = params;
}

double DeflectionMap::deflectionDegForEngaged(const KnobParams& p, double u) {
  const double beyond = std::max(std::abs(u) - p.dead_zone_deg, 0.0);  // dead zone θ0 of (2.23)
  return std::copysign(p.slope * beyond, u);
}

DeflectionMap::Line DeflectionMap::candidateLine(MotionDirection d) const {
  if (d == direction_) return line(d);
  Line next = line(d);
  if (stroke_engaged_) {
    // A reversal now: the stroke just finished took up its play, so the slack the other wire
    // has accumulated is (1 − k3) × that stroke, written as a line offset measured from Θ_0.
    next = {(1.0 - params_.backlash_factor_k3) * (knob_deg_ - reference_deg_), knob_deg_, true};
  }
  // The new line must not cut through the current u (that would be a jump in deflection).
  const double through_u = engaged_deg_ - knob_deg_;
  const double guarded =
      d == MotionDirection::Positive ? std::min(next.offset_deg, through_u) : std::max(next.offset_deg, through_u);
  if (guarded != next.offset_deg) next = {guarded, next.reversal_deg, false};
  return next;
}

double DeflectionMap::lineOffsetDeg(MotionDirection d) const { return candidateLine(d).offset_deg; }
double DeflectionMap::lineReversalDeg(MotionDirection d) const { return candidateLine(d).reversal_deg; }
bool DeflectionMap::lineFollowsReversalRule(MotionDirection d) const { return candidateLine(d).regular; }

double DeflectionMap::update(double knob_deg) {
  if (!std::isfinite(knob_deg)) detail::badParam("DeflectionMap::update knob_deg", "must be finite", knob_deg);
  if (knob_deg == knob_deg_) return theta3Rad();
  const MotionDirection d = knob_deg > knob_deg_ ? MotionDirection::Positive : MotionDirection::Negative;
  if (params_.hysteresis == KnobHysteresis::Play) {
    const double pushed = playPushed(knob_deg, d);
    const double u = d == MotionDirection::Positive ? std::max(engaged_deg_, pushed) : std::min(engaged_deg_, pushed);
    following_line_ = u == pushed;
    if (d != direction_) last_reversal_deg_ = knob_deg_;
    direction_ = d;
    engaged_deg_ = u;
    knob_deg_ = knob_deg;
    return theta3Rad();
  }
  if (d != direction_) {
    line(d) = candidateLine(d);
    last_reversal_deg_ = knob_deg_;
    direction_ = d;
    stroke_engaged_ = false;
  }
  const double on_line = knob_deg + line(d).offset_deg;
  const double u = d == MotionDirection::Positive ? std::max(engaged_deg_, on_line) : std::min(engaged_deg_, on_line);
  following_line_ = u == on_line;
  if (u != engaged_deg_) stroke_engaged_ = true;
  engaged_deg_ = u;
  knob_deg_ = knob_deg;
  return theta3Rad();
}

double DeflectionMap::knobForTheta3(double theta3_rad) const {
  if (!std::isfinite(theta3_rad)) detail::badParam("DeflectionMap::knobForTheta3 theta3_rad", "must be finite", theta3_rad);
  const double theta_deg = (kHalfPi - theta3_rad) * kRadToDeg;  // (2.22)
  double u_target;
  if (theta_deg == 0.0) {
    u_target = std::clamp(engaged_deg_, -params_.dead_zone_deg, params_.dead_zone_deg);
  } else {
    u_target = std::copysign(std::abs(theta_deg) / params_.slope + params_.dead_zone_deg, theta_deg);
  }
  if (u_target == engaged_deg_) return knob_deg_;
  const MotionDirection d = u_target > engaged_deg_ ? MotionDirection::Positive : MotionDirection::Negative;
  if (params_.hysteresis == KnobHysteresis::Play) {
    // The knob angle whose band edge sits at u_target.
    return d == MotionDirection::Positive ? u_target + playHalfWidth(u_target) : u_target - playHalfWidth(u_target);
  }
  return u_target - lineOffsetDeg(d);
}

double DeflectionMap::deflectionDeg() const { return deflectionDegForEngaged(params_, engaged_deg_); }
double DeflectionMap::theta3Rad() const { return kHalfPi - deflectionDeg() * kDegToRad; }

// ---------------------------------------------------------------------------------------------
// Twist and translation

void validate(const LinearPlayParams& p, const char* which) {
  const std::string w(which);
  const auto field = [&](const char* f) { return w + "." + f; };
  const std::string slope = field("slope"), fwd = field("intercept_forward"), bwd = field("intercept_backward");
  detail::requirePositive(p.slope, slope.c_str());
  detail::requireFinite(p.intercept_forward, fwd.c_str());
  detail::requireFinite(p.intercept_backward, bwd.c_str());
  if (p.intercept_backward < p.intercept_forward)
    detail::badParam(bwd.c_str(), "must be >= " + fwd + " (a play operator cannot lead)", p.intercept_backward);
}

LinearPlayMap::LinearPlayMap(const LinearPlayParams& params, double initial_input, MotionDirection initial_direction)
    : params_(params), input_(initial_input), output_(0.0), direction_(initial_direction) {
  validate(params_, "LinearPlayParams");
  detail::requireFinite(initial_input, "LinearPlayMap initial_input");
  output_ = params_.slope * input_ +
            (direction_ == MotionDirection::Positive ? params_.intercept_forward : params_.intercept_backward);
}

void LinearPlayMap::setParams(const LinearPlayParams& params) {
  validate(params, "LinearPlayParams");
  params_ = params;
}

double LinearPlayMap::update(double input) {
  if (!std::isfinite(input)) detail::badParam("LinearPlayMap::update input", "must be finite", input);
  if (input == input_) return output_;
  direction_ = input > input_ ? MotionDirection::Positive : MotionDirection::Negative;
  // (2.25)/(2.26) on the line of the current direction; the shaft stays put inside the play.
  if (direction_ == MotionDirection::Positive)
    output_ = std::max(output_, params_.slope * input + params_.intercept_forward);
  else
    output_ = std::min(output_, params_.slope * input + params_.intercept_backward);
  input_ = input;
  return output_;
}

double LinearPlayMap::inputFor(double desired_output) const {
  if (!std::isfinite(desired_output))
    detail::badParam("LinearPlayMap::inputFor desired_output", "must be finite", desired_output);
  if (desired_output > output_) return (desired_output - params_.intercept_forward) / params_.slope;
  if (desired_output < output_) return (desired_output - params_.intercept_backward) / params_.slope;
  return input_;
}

// ---------------------------------------------------------------------------------------------
// All three

void validate(const ActuationParams& p) {
  validate(p.translation, "ActuationParams.translation");
  validate(p.twist, "ActuationParams.twist");
  validate(p.knob);
}

HandleActuation::HandleActuation(const ActuationParams& params, const model::HandlePosition& initial,
                                 MotionDirection initial_direction)
    : translation_(params.translation, initial.travel_mm, initial_direction),
      twist_(params.twist, initial.twist_deg, initial_direction),
      knob_(params.knob, initial.knob_deg, initial_direction) {}

model::ShaftJoints HandleActuation::update(const model::HandlePosition& h) {
  translation_.update(h.travel_mm);
  twist_.update(h.twist_deg);
  knob_.update(h.knob_deg);
  return shaft();
}

model::ShaftJoints HandleActuation::shaft() const {
  return {translation_.output(), twist_.output() * kDegToRad, knob_.theta3Rad()};
}

model::HandlePosition HandleActuation::handleFor(const model::ShaftJoints& desired) const {
  return {translation_.inputFor(desired.d1_mm), twist_.inputFor(desired.theta2_rad * kRadToDeg),
          knob_.knobForTheta3(desired.theta3_rad)};
}

void HandleActuation::setParams(const ActuationParams& p) {
  translation_.setParams(p.translation);
  twist_.setParams(p.twist);
  knob_.setParams(p.knob);
}

}  // namespace cathnav::control
