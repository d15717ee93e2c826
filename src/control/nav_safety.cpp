#include "cathnav/control/nav_safety.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cathnav/common/numbers.hpp"

namespace cathnav::control {
namespace {

bool finite(const model::HandlePosition& h) {
  return std::isfinite(h.travel_mm) && std::isfinite(h.twist_deg) && std::isfinite(h.knob_deg);
}

double phaseTipSpeed(const MotionCommand& cmd, const TipSensitivity& s, int phase) {
  std::array<double, 3> a{0.0, 0.0, 0.0};
  for (int i = 0; i < 3; ++i) {
    if (cmd.phase[i] == phase) a[i] = std::abs(cmd.speed_units_s[i]) * std::abs(s.per_unit[i]);
  }
  double v2 = 0.0;
  for (int i = 0; i < 3; ++i) {
    v2 += a[i] * a[i];
    for (int j = i + 1; j < 3; ++j) v2 += 2.0 * s.couplingOf(i, j) * a[i] * a[j];
  }
  return std::sqrt(v2);
}

}  // namespace

double TipSensitivity::couplingOf(int axis_a, int axis_b) const {
  if (axis_a == axis_b) return 1.0;
  const int lo = std::min(axis_a, axis_b), hi = std::max(axis_a, axis_b);
  // Pairs in the order (0,1), (0,2), (1,2). A value outside [0, 1] (or NaN) counts as unknown.
  const double c = coupling[static_cast<std::size_t>(lo + hi - 1)];
  return c >= 0.0 && c <= 1.0 ? c : 1.0;
}

SafetyLimits SafetyLimits::fromRobot(const model::RobotParams& robot, double max_tip_speed_mm_s,
                                     double workspace_radius_mm) {
  SafetyLimits l;
  for (auto a : model::kAllAxes) {
    const auto& p = robot.axis(a);
    const int i = static_cast<int>(a);
    if (!(p.max_units > p.min_units) || !(p.max_speed_units_s > 0.0)) {
      throw std::invalid_argument(std::string("SafetyLimits: axis ") + model::axisName(a) +
                                  " needs max > min and a positive speed limit");
    }
    l.min_units[i] = p.min_units;
    l.max_units[i] = p.max_units;
    l.max_speed_units_s[i] = p.max_speed_units_s;
  }
  if (!(max_tip_speed_mm_s > 0.0) || !(workspace_radius_mm > 0.0)) {
    throw std::invalid_argument("SafetyLimits: tip speed and workspace radius must be positive");
  }
  l.max_tip_speed_mm_s = max_tip_speed_mm_s;
  l.workspace_radius_mm = workspace_radius_mm;
  return l;
}

bool SafetyLimits::inRange(const model::HandlePosition& h) const {
  if (!finite(h)) return false;
  for (auto a : model::kAllAxes) {
    const int i = static_cast<int>(a);
    const double v = model::handleValue(h, a);
    if (v < min_units[i] || v > max_units[i]) return false;
  }
  return true;
}

model::HandlePosition SafetyLimits::clampToRange(const model::HandlePosition& h) const {
  model::HandlePosition out = h;
  for (auto a : model::kAllAxes) {
    const int i = static_cast<int>(a);
    model::setHandleValue(out, a, std::clamp(model::handleValue(h, a), min_units[i], max_units[i]));
  }
  return out;
}

TipSensitivity conservativeTipSensitivity(double reach_mm, double twist_slope, double deflection_per_knob,
                                          double arm_mm) {
  TipSensitivity s{};
  s[static_cast<int>(model::Axis::Travel)] = 1.0;  // d_handle ≥ d1: the tip never outruns the stage
  s[static_cast<int>(model::Axis::Twist)] = std::abs(reach_mm * twist_slope) * kDegToRad;
  s[static_cast<int>(model::Axis::Knob)] = std::abs(arm_mm * deflection_per_knob) * kDegToRad;
  return s;
}

MotionCommand clampCommand(const MotionCommand& cmd, const SafetyLimits& limits, const TipSensitivity& sensitivity,
                           ClampReport* report) {
  ClampReport rep;
  MotionCommand out = cmd;
  if (cmd.kind != MotionCommand::Kind::Move) {
    if (report) *report = rep;
    return out;
  }
  if (!finite(cmd.target)) {
    rep.rejected = true;
    if (report) *report = rep;
    return MotionCommand::none();
  }
  const model::HandlePosition clamped = limits.clampToRange(cmd.target);
  rep.target_clamped = !(clamped.asVector() == cmd.target.asVector());
  out.target = clamped;
  for (int i = 0; i < 3; ++i) {
    const double vmax = limits.max_speed_units_s[i];
    const double vmin = vmax * limits.min_speed_units_fraction;
    double v = cmd.speed_units_s[i];
    if (!std::isfinite(v) || v <= 0.0) {
      v = vmax;
      rep.speed_clamped = true;
    }
    if (v > vmax) {
      v = vmax;
      rep.speed_clamped = true;
    }
    out.speed_units_s[i] = std::max(v, vmin);
    if (out.phase[i] < -1 || out.phase[i] > 2) out.phase[i] = 2;  // at most three phases
  }
  // Scale each phase's speeds together so their axes still arrive together.
  for (int ph = 0; ph < 3; ++ph) {
    const double v_tip = phaseTipSpeed(out, sensitivity, ph);
    if (!std::isfinite(v_tip)) {
      // No bound on the tip speed (a non-finite sensitivity): the move cannot be made safe.
      rep.rejected = true;
      if (report) *report = rep;
      return MotionCommand::none();
    }
    if (v_tip > limits.max_tip_speed_mm_s && v_tip > 0.0) {
      const double scale = limits.max_tip_speed_mm_s / v_tip;
      for (int i = 0; i < 3; ++i) {
        if (out.phase[i] == ph) out.speed_units_s[i] *= scale;
      }
      rep.tip_speed_scaled = true;
    }
  }
  if (report) *report = rep;
  return out;
}

bool commandWithinLimits(const MotionCommand& cmd, const SafetyLimits& limits, const TipSensitivity& sensitivity,
                         double tolerance) {
  if (cmd.kind != MotionCommand::Kind::Move) return true;
  if (!limits.inRange(cmd.target)) return false;
  for (int i = 0; i < 3; ++i) {
    const double v = cmd.speed_units_s[i];
    if (!std::isfinite(v) || v <= 0.0 || v > limits.max_speed_units_s[i] * (1.0 + tolerance)) return false;
  }
  for (int ph = 0; ph < 3; ++ph) {
    const double v_tip = phaseTipSpeed(cmd, sensitivity, ph);
    if (!std::isfinite(v_tip) || v_tip > limits.max_tip_speed_mm_s * (1.0 + tolerance)) return false;
  }
  return true;
}

Eigen::Vector3d clampToWorkspace(const Eigen::Vector3d& p_O1_mm, double radius_mm) {
  if (!p_O1_mm.allFinite()) return Eigen::Vector3d::Zero();
  const double n = p_O1_mm.norm();
  if (n <= radius_mm) return p_O1_mm;
  return p_O1_mm * (radius_mm / n);
}

}  // namespace cathnav::control
