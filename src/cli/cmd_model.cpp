// Model queries: fk, jacobian, ik, workspace (documented in docs/cli.md).
#include <cmath>
#include <iomanip>
#include <iostream>

#include "args.hpp"
#include "cathnav/common/numbers.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/model/kinematics.hpp"
#include "commands.hpp"
#include "json.hpp"

namespace cathnav::cli {
namespace {

constexpr double kDeg = kDegToRad;

model::CatheterParams catheterFrom(const Args& a) {
  return config::loadAppConfig(a.str("config", config::defaultConfigPath())).catheter;
}

model::ShaftJoints jointsFrom(const Args& a) {
  model::ShaftJoints q;
  q.theta2_rad = a.requiredNumber("theta2") * kDeg;
  q.theta3_rad = a.requiredNumber("theta3") * kDeg;
  q.d1_mm = a.number("d1", 0.0);
  return q;
}

void printVec(const char* label, const Eigen::Vector3d& v) {
  std::cout << std::left << std::setw(22) << label << std::right << std::fixed << std::setprecision(4)
            << std::setw(11) << v.x() << std::setw(11) << v.y() << std::setw(11) << v.z() << '\n';
}

void printMat(const char* label, const Eigen::Matrix3d& m) {
  std::cout << label << '\n';
  for (int r = 0; r < 3; ++r) printVec("", m.row(r).transpose());
}

}  // namespace

int runFk(const std::vector<std::string>& argv) {
  const Args a(argv, {"json"}, {"theta2", "theta3", "d1", "config"});
  const auto cat = catheterFrom(a);
  const auto q = jointsFrom(a);
  const Eigen::Isometry3d T = model::tipPose(cat, q);
  const Eigen::Vector3d o4 = model::bendEndPosition(cat, q);
  const Eigen::Vector3d tip = T.translation();
  // The tip axis is the y column of T_0^7 with the corrected D-H table (docs/model.md).
  const Eigen::Vector3d tip_axis = model::tipDirection(q);
  if (a.flag("json")) {
    JsonWriter j;
    j.beginObject();
    j.key("joints").beginObject().field("d1_mm", q.d1_mm).field("theta2_deg", q.theta2_rad / kDeg)
        .field("theta3_deg", q.theta3_rad / kDeg).endObject();
    j.key("tip_mm").vec(tip);
    j.key("tip_rotation").mat(T.linear());
    j.key("tip_axis").vec(tip_axis);
    j.key("o4_mm").vec(o4);
    j.field("chord_d4_mm", model::chordLength(cat.bending_length_mm, q.theta3_rad));
    j.endObject();
    std::cout << j.str() << '\n';
  } else {
    printVec("tip O6 (mm)", tip);
    printVec("tip axis (unit)", tip_axis);
    printVec("bend end O4 (mm)", o4);
    std::cout << "chord d4 (mm)         " << std::fixed << std::setprecision(4)
              << model::chordLength(cat.bending_length_mm, q.theta3_rad) << '\n';
  }
  return 0;
}

int runJacobian(const std::vector<std::string>& argv) {
  const Args a(argv, {"json"}, {"theta2", "theta3", "d1", "config"});
  const auto cat = catheterFrom(a);
  const auto q = jointsFrom(a);
  const Eigen::Matrix3d Jp = model::positionJacobian(cat, q);
  const Eigen::Matrix3d Jw = model::orientationJacobian(q);
  if (a.flag("json")) {
    JsonWriter j;
    j.beginObject();
    j.key("J_p").mat(Jp);
    j.key("J_omega").mat(Jw);
    j.field("det_J_p", Jp.determinant());
    j.endObject();
    std::cout << j.str() << '\n';
  } else {
    printMat("J_p (mm, mm/rad):", Jp);
    printMat("J_omega (rad/rad):", Jw);
    std::cout << "det(J_p) = " << std::setprecision(6) << Jp.determinant() << '\n';
  }
  return 0;
}

}  // namespace cathnav::cli

// ---- ik and workspace (they need the control layer's DLS solver and the model's workspace) ----
#include "cathnav/control/dls.hpp"
#include "cathnav/model/workspace.hpp"

namespace cathnav::cli {

int runIk(const std::vector<std::string>& argv) {
  const Args a(argv, {"json"}, {"x", "y", "z", "from", "config", "max-iterations", "tolerance"});
  const auto cfg = config::loadAppConfig(a.str("config", config::defaultConfigPath()));
  const Eigen::Vector3d target(a.requiredNumber("x"), a.requiredNumber("y"), a.requiredNumber("z"));
  model::ShaftJoints q0;  // straight shaft unless --from is given
  if (a.has("from")) {
    const auto v = a.numberList("from", 3);
    q0.theta2_rad = v[0] * kDeg;
    q0.theta3_rad = v[1] * kDeg;
    q0.d1_mm = v[2];
  }
  control::IkOptions opt;
  opt.dls.lambda0_mm2 = cfg.controller.dls_lambda0;
  opt.dls.w_threshold_mm2 = cfg.controller.dls_w_threshold;
  opt.dls.d1_weight_mm = 1.0;  // (2.18) as printed: d1 and the angles weighted alike
  // d1 is the differential base displacement; the robot's full travel bounds it.
  const auto& travel = cfg.robot.axis(model::Axis::Travel);
  const double travel_span = travel.max_units - travel.min_units;
  opt.bounds = {-travel_span, travel_span, -3 * kPi, 3 * kPi, model::kMinPhysicalTheta3, model::kMaxPhysicalTheta3};
  opt.max_iterations = static_cast<int>(a.integer("max-iterations", 200, 1, 100000));
  opt.tolerance_mm = a.number("tolerance", 1e-3);
  if (!(opt.tolerance_mm > 0)) throw UsageError("option --tolerance must be > 0");
  opt.stall_improvement_mm = 1e-9;
  opt.max_restarts = 4;
  opt.damping_residual_scale_mm = 1.0;
  const auto r = control::solveIk(cfg.catheter, target, q0, opt);
  if (a.flag("json")) {
    JsonWriter j;
    j.beginObject();
    j.field("status", control::toString(r.status));
    j.key("joints").beginObject().field("d1_mm", r.q.d1_mm).field("theta2_deg", r.q.theta2_rad / kDeg)
        .field("theta3_deg", r.q.theta3_rad / kDeg).endObject();
    j.key("tip_mm").vec(r.tip_mm);
    j.field("residual_mm", r.residual_mm).field("iterations", r.iterations).field("restarts", r.restarts_used);
    j.field("smallest_singular_value", r.smallest_singular_value).field("damping_mm2", r.damping_mm2);
    j.field("message", r.message);
    j.endObject();
    std::cout << j.str() << '\n';
  } else {
    std::cout << "status        " << control::toString(r.status) << " (" << r.message << ")\n"
              << std::fixed << std::setprecision(4) << "d1 (mm)       " << r.q.d1_mm << '\n'
              << "theta2 (deg)  " << r.q.theta2_rad / kDeg << '\n'
              << "theta3 (deg)  " << r.q.theta3_rad / kDeg << '\n';
    printVec("tip reached (mm)", r.tip_mm);
    std::cout << "residual (mm) " << r.residual_mm << "\niterations    " << r.iterations << '\n';
  }
  return r.status == control::SolverStatus::Failed ? 1 : 0;
}

int runWorkspace(const std::vector<std::string>& argv) {
  const Args a(argv, {"json"}, {"step", "config"});
  const auto cfg = config::loadAppConfig(a.str("config", config::defaultConfigPath()));
  const double step_deg = a.number("step", 1.0);
  if (!(step_deg >= 0.01 && step_deg <= 45.0)) throw UsageError("option --step must be within [0.01, 45] degrees");
  // One bending direction, θ3 ∈ [−π/2, π/2]; the other is its mirror image (θ2 + π).
  const auto summary = model::summarizeWorkspace(cfg.catheter);
  const int points = static_cast<int>(std::ceil(180.0 / step_deg)) + 1;
  const auto profile = model::bendingPlaneProfile(cfg.catheter, -kPi / 2, kPi / 2, points);
  double sampled_max_r = 0.0;
  for (const auto& p : profile) sampled_max_r = std::max(sampled_max_r, std::abs(p.radial_mm));
  if (a.flag("json")) {
    JsonWriter j;
    j.beginObject();
    j.field("bending_length_mm", cfg.catheter.bending_length_mm).field("tip_length_mm", cfg.catheter.tip_length_mm);
    j.field("max_radial_reach_mm", summary.max_radial_reach_mm)
        .field("theta3_at_max_radial_deg", summary.theta3_at_max_radial_rad / kDeg);
    j.field("z_min_mm", summary.min_axial_mm).field("z_max_mm", summary.max_axial_mm);
    j.field("step_deg", step_deg).field("profile_points", static_cast<long>(profile.size()));
    j.field("sampled_max_radial_mm", sampled_max_r);
    j.key("envelope").beginArray();
    for (const auto& p : profile) {
      j.beginObject().field("theta3_deg", p.theta3_rad / kDeg).field("radial_mm", p.radial_mm).field("z_mm", p.axial_mm).endObject();
    }
    j.endArray();
    j.endObject();
    std::cout << j.str() << '\n';
  } else {
    std::cout << std::fixed << std::setprecision(3) << "max radial reach (mm)  " << summary.max_radial_reach_mm
              << "  at theta3 = " << summary.theta3_at_max_radial_rad / kDeg << " deg\n"
              << "z range (mm)           " << summary.min_axial_mm << " … " << summary.max_axial_mm << '\n'
              << "envelope points        " << profile.size() << " (step " << step_deg << " deg)\n";
  }
  return 0;
}

}  // namespace cathnav::cli
