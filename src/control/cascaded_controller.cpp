#include "cathnav/control/cascaded_controller.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "cathnav/common/numbers.hpp"

namespace cathnav::control {
namespace {

void require(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("CascadedGains.") + field + ": " + what);
}

}  // namespace

void validate(const CascadedGains& g) {
  require(std::isfinite(g.task_gain) && g.task_gain > 0.0 && g.task_gain <= 2.0, "task_gain", "must be in (0, 2]");
  require(std::isfinite(g.joint_gain) && g.joint_gain > 0.0 && g.joint_gain <= 2.0, "joint_gain", "must be in (0, 2]");
  require(std::isfinite(g.joint_integral_gain) && g.joint_integral_gain >= 0.0, "joint_integral_gain", "must be ≥ 0");
  require(std::isfinite(g.integral_limit) && g.integral_limit > 0.0, "integral_limit", "must be > 0");
  validate(g.dls);
}

CascadedController::CascadedController(const model::CatheterParams& catheter, const CascadedGains& gains)
    : catheter_(catheter), gains_(gains) {
  validate(gains_);
}

DlsStep CascadedController::taskStep(const model::ShaftJoints& q_a, const Eigen::Vector3d& p_a_mm,
                                     const Eigen::Vector3d& p_d_mm) const {
  DlsStep s = dampedLeastSquaresStep(catheter_, q_a, p_d_mm - p_a_mm, gains_.dls);  // (2.18)
  s.delta_q *= gains_.task_gain;
  return s;
}

Eigen::Vector3d CascadedController::jointStep(const Eigen::Vector3d& delta_q_d, const Eigen::Vector3d& delta_q_a) {
  const Eigen::Vector3d e = delta_q_d - delta_q_a;
  if (!e.allFinite()) return Eigen::Vector3d::Zero();
  if (gains_.joint_integral_gain > 0.0) {
    integral_ = (integral_ + e).cwiseMax(-gains_.integral_limit).cwiseMin(gains_.integral_limit);
  }
  return gains_.joint_gain * e + gains_.joint_integral_gain * integral_;
}

model::HandlePosition CascadedController::handleTarget(const HandleActuation& maps, const Eigen::Vector3d& delta_q_cmd) {
  const model::ShaftJoints now = maps.shaft();
  model::ShaftJoints want = now;
  want.d1_mm += delta_q_cmd.x();
  want.theta2_rad += delta_q_cmd.y();
  want.theta3_rad += delta_q_cmd.z();
  return maps.handleFor(want);
}

model::HandlePosition CascadedController::handleTargetLinear(const model::HandlePosition& current,
                                                             const ActuationParams& nominal,
                                                             const Eigen::Vector3d& delta_q_cmd) {
  model::HandlePosition h = current;
  h.travel_mm += delta_q_cmd.x() / nominal.translation.slope;
  h.twist_deg += delta_q_cmd.y() * kRadToDeg / nominal.twist.slope;
  h.knob_deg += -delta_q_cmd.z() * kRadToDeg / nominal.knob.slope;
  return h;
}

}  // namespace cathnav::control
