#include "cathnav/sim/stage_axis.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cathnav/sim/serial_device.hpp"

namespace cathnav::sim {

StageGeometry StageGeometry::linear(const model::AxisParams& axis, double travel_mm, double overtravel_mm,
                                    double initial_mm) {
  if (axis.unitsPerStep() <= 0) throw std::invalid_argument("stage: units per step must be positive");
  StageGeometry g;
  g.rotary = false;
  const double steps_per_mm = 1.0 / axis.unitsPerStep();
  g.minus_limit_steps = 0.0;
  g.plus_limit_steps = std::round(travel_mm * steps_per_mm);
  g.hard_min_steps = -overtravel_mm * steps_per_mm;
  g.hard_max_steps = g.plus_limit_steps + overtravel_mm * steps_per_mm;
  // Handle travel counts from the end of the slide the handle's "0" side is on.
  g.handle_zero_steps = axis.sign_inverted ? g.plus_limit_steps : 0.0;
  g.initial_steps = g.handle_zero_steps + (axis.sign_inverted ? -1.0 : 1.0) * initial_mm * steps_per_mm;
  return g;
}

StageGeometry StageGeometry::rotaryTable(const model::AxisParams& axis, double zone_deg, double initial_deg) {
  if (axis.unitsPerStep() <= 0) throw std::invalid_argument("stage: units per step must be positive");
  StageGeometry g;
  g.rotary = true;
  const double steps_per_deg = 1.0 / axis.unitsPerStep();
  g.steps_per_table_rev = 360.0 * steps_per_deg;
  g.home_edge_steps = 0.0;
  g.home_zone_steps = zone_deg * steps_per_deg;
  g.handle_zero_steps = 0.0;
  g.initial_steps = (axis.sign_inverted ? -1.0 : 1.0) * initial_deg * steps_per_deg;
  return g;
}

std::array<StageGeometry, 3> robotStages(const model::RobotParams& robot, const model::HandlePosition& start) {
  const auto& travel = robot.axis(model::Axis::Travel);
  return {StageGeometry::linear(travel, travel.max_units - travel.min_units, 0.5, start.travel_mm),
          StageGeometry::rotaryTable(robot.axis(model::Axis::Twist), 10.0, start.twist_deg),
          StageGeometry::rotaryTable(robot.axis(model::Axis::Knob), 10.0, start.knob_deg)};
}

StageAxis::StageAxis(model::Axis axis, const model::AxisParams& params, const StageGeometry& geometry)
    : axis_(axis), params_(params), geometry_(geometry), anchor_steps_(geometry.initial_steps) {
  if (geometry_.rotary && (geometry_.steps_per_table_rev <= 0 || geometry_.home_zone_steps < 0 ||
                           geometry_.home_zone_steps >= geometry_.steps_per_table_rev)) {
    throw std::invalid_argument(std::string("stage ") + model::axisName(axis) + ": bad zero-reference switch geometry");
  }
  if (!geometry_.rotary && !(geometry_.hard_min_steps <= geometry_.minus_limit_steps &&
                             geometry_.minus_limit_steps < geometry_.plus_limit_steps &&
                             geometry_.plus_limit_steps <= geometry_.hard_max_steps)) {
    throw std::invalid_argument(std::string("stage ") + model::axisName(axis) + ": limit switches outside the end stops");
  }
}

void StageAxis::setFaults(const std::vector<StageFault>& faults) {
  faults_.clear();
  for (const StageFault& f : faults) {
    if (f.axis == axis_) faults_.push_back(f);
  }
}

double StageAxis::gainAt(double t_s) const {
  double g = 1.0;
  for (const StageFault& f : faults_) {
    if (f.span.contains(t_s)) g *= 1.0 - std::clamp(f.lost_step_fraction, 0.0, 1.0);
  }
  return g;
}

double StageAxis::clampHard(double p) const {
  if (geometry_.rotary) return p;
  return std::clamp(p, geometry_.hard_min_steps, geometry_.hard_max_steps);
}

double StageAxis::integrate(double t_s) const {
  if (!motion_ || t_s <= anchor_t_s_) return anchor_steps_;
  const double t_end = std::min(t_s, std::max(motion_->endTime_s(), anchor_t_s_));
  // Split at the fault edges so the piecewise-constant gain is exact whatever the sampling.
  std::vector<double> cuts{anchor_t_s_, t_end};
  for (const StageFault& f : faults_) {
    for (double e : {f.span.from_s, f.span.to_s}) {
      if (e > anchor_t_s_ && e < t_end) cuts.push_back(e);
    }
  }
  std::sort(cuts.begin(), cuts.end());
  double moved = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double a = cuts[i], b = cuts[i + 1];
    if (b <= a) continue;
    moved += gainAt(0.5 * (a + b)) * (motion_->distanceAt(b) - motion_->distanceAt(a));
  }
  return clampHard(anchor_steps_ + direction_ * moved);
}

double StageAxis::actualSteps(double t_s) const { return integrate(t_s); }

double StageAxis::handleUnits(double t_s) const {
  const double u = (actualSteps(t_s) - geometry_.handle_zero_steps) * params_.unitsPerStep();
  return params_.sign_inverted ? -u : u;
}

void StageAxis::setMotion(double t_s, const MotionProfile& profile, int direction) {
  // Re-anchor on the old motion; the new profile's distances are then differenced from t_s on,
  // so a profile replaced mid-move (D) continues from where the carriage really is.
  anchor_steps_ = integrate(t_s);
  anchor_t_s_ = t_s;
  motion_ = profile;
  direction_ = direction >= 0 ? 1 : -1;
}

void StageAxis::clearMotion(double t_s) {
  anchor_steps_ = integrate(t_s);
  anchor_t_s_ = std::max(anchor_t_s_, t_s);
  motion_.reset();
}

void StageAxis::slip(double t_s, double steps) {
  clearMotion(t_s);
  anchor_steps_ = clampHard(anchor_steps_ + steps);
}

void StageAxis::place(double t_s, double physical_steps) {
  motion_.reset();
  anchor_t_s_ = t_s;
  anchor_steps_ = clampHard(physical_steps);
}

bool StageAxis::tripped(double actual, int direction) const {
  if (!geometry_.rotary) return direction < 0 ? actual <= geometry_.minus_limit_steps : actual >= geometry_.plus_limit_steps;
  const double period = geometry_.steps_per_table_rev;
  const double m = actual - geometry_.home_edge_steps - period * std::floor((actual - geometry_.home_edge_steps) / period);
  return m <= 1e-9 || m >= period - geometry_.home_zone_steps;
}

bool StageAxis::minusInputTripped(double t_s) const { return tripped(actualSteps(t_s), -1); }
bool StageAxis::plusInputTripped(double t_s) const { return tripped(actualSteps(t_s), +1); }

double StageAxis::tripTime(double t_from_s) const {
  if (!motion_) return kNever;
  const double a0 = actualSteps(t_from_s);
  if (tripped(a0, direction_)) return t_from_s;
  const double t_end = motion_->endTime_s();
  if (t_end <= t_from_s) return kNever;

  // A monotone condition on the actual position for this one move.
  double threshold = 0.0;
  if (!geometry_.rotary) {
    threshold = direction_ < 0 ? geometry_.minus_limit_steps : geometry_.plus_limit_steps;
  } else {
    const double period = geometry_.steps_per_table_rev;
    const double m = a0 - geometry_.home_edge_steps - period * std::floor((a0 - geometry_.home_edge_steps) / period);
    threshold = direction_ < 0 ? a0 - m : a0 - m + period - geometry_.home_zone_steps;
  }
  auto reached = [&](double t) {
    const double a = actualSteps(t);
    return direction_ < 0 ? a <= threshold + 1e-9 : a >= threshold - 1e-9;
  };
  if (!reached(t_end)) return kNever;
  double lo = t_from_s, hi = t_end;
  for (int i = 0; i < 80 && hi - lo > 1e-10; ++i) {
    const double mid = 0.5 * (lo + hi);
    (reached(mid) ? hi : lo) = mid;
  }
  return hi;
}

}  // namespace cathnav::sim
