// Novint Falcon kinematics. Geometry constants, leg directions, the encoder-to-angle conversion
// and the choice of inverse-kinematics root are libnifalcon's (FalconGeometry.h,
// FalconKinematic.h getTheta, FalconKinematicStamper.cpp), which follow R. E. Stamper, "A
// Three Degree of Freedom Parallel Manipulator with Only Translational Degrees of Freedom",
// PhD thesis, University of Maryland, 1997. The forward solver here is CathNav's own.
//
// Leg closure. In leg i's frame (u, v, w), with p = (x, y, z) and phi = leg angle,
//   u = cos(phi) x + sin(phi) y - r,   v = -sin(phi) x + cos(phi) y - s,   w = z.
// The parallelogram shin fixes cos(theta3) = (v + f) / b, so the effective shin reach in the u-w
// plane is L(v) = d + e + b sin(theta3). The upper arm of length a at joint angle theta puts the
// knee at (a cos(theta), a sin(theta)) in that plane, and the leg closes when
//   g(p, theta) = (u + c - a cos(theta))^2 + (w - a sin(theta))^2 - L(v)^2 = 0.
// Substituting t = tan(theta / 2) turns g = 0 into l2 t^2 + l1 t + l0 = 0 with
//   l0 = K - 2 a (u + c), l1 = -4 a w, l2 = K + 2 a (u + c), K = (u + c)^2 + a^2 + w^2 - L^2,
// which is libnifalcon's quadratic; the Falcon's elbows take the root with the minus sign.
#include <cmath>
#include <string>

#include <Eigen/Dense>

#include "cathnav/common/numbers.hpp"
#include "cathnav/devices/falcon.hpp"

namespace cathnav::devices {

namespace g = falcon_geometry;

namespace {

constexpr double kLegTiltRad = kPi / 12.0;  // libnifalcon OFFSET_ANGLE (15 degrees)

// Degrees of joint rotation per encoder count: one count moves the capstan by
// pi * shaft / (4 * slots) of arc, which turns the arm drum by that arc over its circumference.
constexpr double kDegPerTick = (g::kShaftDiameterMm * 360.0) / (4.0 * g::kWheelSlots * g::kArmDrumDiameterMm);

struct LegCoords {
  double u, v, w;
};

LegCoords toLeg(int leg, const Eigen::Vector3d& p) {
  const double phi = kFalconLegAngleRad[static_cast<std::size_t>(leg)];
  const double cp = std::cos(phi), sp = std::sin(phi);
  return {cp * p.x() + sp * p.y() - g::kR, -sp * p.x() + cp * p.y() - g::kS, p.z()};
}

// cos(theta3) of the shin parallelogram for leg coordinate v; |.| > 1 is out of reach.
double shinCos(double v) { return (v + g::kF) / g::kB; }

std::string mm(const Eigen::Vector3d& p) {
  return "(" + std::to_string(p.x()) + ", " + std::to_string(p.y()) + ", " + std::to_string(p.z()) + ") mm";
}

// Residuals of the three closures and their Jacobian with respect to p.
void closure(const Eigen::Vector3d& p, const Eigen::Vector3d& theta, Eigen::Vector3d& res, Eigen::Matrix3d& jac) {
  for (int i = 0; i < 3; ++i) {
    const double phi = kFalconLegAngleRad[static_cast<std::size_t>(i)];
    const double cp = std::cos(phi), sp = std::sin(phi);
    const LegCoords q = toLeg(i, p);
    const double ct3 = shinCos(q.v);
    if (std::abs(ct3) >= 1.0) throw FalconKinematicsError("Falcon FK: iterate left the shin's reach at " + mm(p));
    const double st3 = std::sqrt(1.0 - ct3 * ct3);
    const double reach = g::kD + g::kE + g::kB * st3;
    const double du = q.u + g::kC - g::kA * std::cos(theta[i]);
    const double dw = q.w - g::kA * std::sin(theta[i]);
    res[i] = du * du + dw * dw - reach * reach;
    // d(reach)/dv = b * d(sin theta3)/dv = -(v + f) / (b sin theta3) = -ct3 / st3
    const double dg_du = 2.0 * du;
    const double dg_dv = -2.0 * reach * (-ct3 / st3);
    const double dg_dw = 2.0 * dw;
    jac(i, 0) = dg_du * cp - dg_dv * sp;
    jac(i, 1) = dg_du * sp + dg_dv * cp;
    jac(i, 2) = dg_dw;
  }
}

}  // namespace

const std::array<double, 3> kFalconLegAngleRad = {kPi / 2.0 + kLegTiltRad, -kPi / 6.0 + kLegTiltRad,
                                                  -5.0 * kPi / 6.0 + kLegTiltRad};

double falconTicksToJointRad(double ticks) { return (ticks * kDegPerTick + g::kJointAngleAtZeroDeg) * kPi / 180.0; }

double falconJointRadToTicks(double angle_rad) { return (angle_rad * 180.0 / kPi - g::kJointAngleAtZeroDeg) / kDegPerTick; }

Eigen::Vector3d falconJointAngles(const std::array<std::int16_t, 3>& encoder) {
  return {falconTicksToJointRad(encoder[0]), falconTicksToJointRad(encoder[1]), falconTicksToJointRad(encoder[2])};
}

double falconLegResidual(int leg, const Eigen::Vector3d& position_mm, double joint_rad) {
  if (leg < 0 || leg > 2) throw std::invalid_argument("Falcon leg index " + std::to_string(leg) + " is not 0, 1 or 2");
  const LegCoords q = toLeg(leg, position_mm);
  const double ct3 = shinCos(q.v);
  if (std::abs(ct3) > 1.0) throw FalconKinematicsError("Falcon leg " + std::to_string(leg) + ": " + mm(position_mm) + " is beyond the shin");
  const double reach = g::kD + g::kE + g::kB * std::sqrt(1.0 - ct3 * ct3);
  const double du = q.u + g::kC - g::kA * std::cos(joint_rad);
  const double dw = q.w - g::kA * std::sin(joint_rad);
  return du * du + dw * dw - reach * reach;
}

Eigen::Vector3d falconInverseKinematics(const Eigen::Vector3d& position_mm) {
  if (!position_mm.allFinite()) throw FalconKinematicsError("Falcon IK: position is not finite");
  Eigen::Vector3d theta;
  for (int i = 0; i < 3; ++i) {
    const LegCoords q = toLeg(i, position_mm);
    const double ct3 = shinCos(q.v);
    if (std::abs(ct3) > 1.0) {
      throw FalconKinematicsError("Falcon IK: " + mm(position_mm) + " is beyond the reach of leg " + std::to_string(i) + "'s shin");
    }
    const double reach = g::kD + g::kE + g::kB * std::sqrt(1.0 - ct3 * ct3);
    const double uc = q.u + g::kC;
    const double k = uc * uc + g::kA * g::kA + q.w * q.w - reach * reach;
    const double l0 = k - 2.0 * g::kA * uc;
    const double l1 = -4.0 * g::kA * q.w;
    const double l2 = k + 2.0 * g::kA * uc;
    const double disc = l1 * l1 - 4.0 * l0 * l2;
    if (disc < 0.0) {
      throw FalconKinematicsError("Falcon IK: " + mm(position_mm) + " is out of reach of leg " + std::to_string(i));
    }
    // Root with the minus sign (libnifalcon's choice), t = (-l1 - sqrt(disc)) / (2 l2). For
    // l1 <= 0 (the grip in front of the legs, w >= 0) that difference cancels, so use the
    // algebraically equal 2 l0 / (-l1 + sqrt(disc)), whose denominator is a sum.
    const double sq = std::sqrt(disc);
    const double den = l1 <= 0.0 ? -l1 + sq : 2.0 * l2;
    if (den == 0.0) throw FalconKinematicsError("Falcon IK: degenerate leg " + std::to_string(i) + " at " + mm(position_mm));
    const double t = l1 <= 0.0 ? 2.0 * l0 / den : (-l1 - sq) / den;
    theta[i] = 2.0 * std::atan(t);
  }
  return theta;
}

Eigen::Vector3d falconForwardKinematics(const Eigen::Vector3d& joint_rad, const Eigen::Vector3d& start_mm) {
  if (!joint_rad.allFinite() || !start_mm.allFinite()) throw FalconKinematicsError("Falcon FK: joint angles or start are not finite");
  Eigen::Vector3d p = start_mm;
  Eigen::Vector3d res;
  Eigen::Matrix3d jac;
  closure(p, joint_rad, res, jac);
  constexpr int kMaxIterations = 60;
  for (int it = 0; it < kMaxIterations && res.norm() > 1e-10; ++it) {
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(jac);
    if (!lu.isInvertible()) throw FalconKinematicsError("Falcon FK: singular leg Jacobian at " + mm(p));
    const Eigen::Vector3d step = lu.solve(-res);
    // Backtracking: halve the step until the residual decreases and the iterate stays inside
    // every shin's reach, which keeps Newton from jumping to the mirrored assembly mode.
    double alpha = 1.0;
    bool accepted = false;
    for (int h = 0; h < 30 && !accepted; ++h, alpha *= 0.5) {
      const Eigen::Vector3d trial = p + alpha * step;
      Eigen::Vector3d trial_res;
      Eigen::Matrix3d trial_jac;
      try {
        closure(trial, joint_rad, trial_res, trial_jac);
      } catch (const FalconKinematicsError&) {
        continue;
      }
      if (trial_res.norm() < res.norm()) {
        p = trial;
        res = trial_res;
        jac = trial_jac;
        accepted = true;
      }
    }
    if (!accepted) break;
  }
  if (!(res.norm() <= 1e-6)) {
    throw FalconKinematicsError("Falcon FK: no convergence for joint angles (" + std::to_string(joint_rad[0]) + ", " +
                                std::to_string(joint_rad[1]) + ", " + std::to_string(joint_rad[2]) + ") rad");
  }
  // Each closure is satisfied by both roots of the leg's quadratic; accept only the solution
  // whose inverse returns the given angles, i.e. the elbow configuration the Falcon has.
  const Eigen::Vector3d back = falconInverseKinematics(p);
  for (int i = 0; i < 3; ++i) {
    const double d = std::remainder(back[i] - joint_rad[i], 2.0 * kPi);
    if (std::abs(d) > 1e-6) throw FalconKinematicsError("Falcon FK: converged to another assembly mode at " + mm(p));
  }
  return p;
}

Eigen::Vector3d falconForwardKinematics(const Eigen::Vector3d& joint_rad) {
  return falconForwardKinematics(joint_rad, falconWorkspace().centre_mm);
}

bool FalconWorkspace::contains(const Eigen::Vector3d& position_mm) const {
  return ((position_mm - centre_mm).array().abs() <= half_extent_mm).all();
}

FalconWorkspace falconWorkspace() {
  // libnifalcon's direct-kinematics table spans joint angles 35 deg +- 65 deg. Scanning cubes
  // centred on the z axis, the largest one whose points all invert inside that range is centred
  // near z = 130 mm with a half-width of about 36 mm; 35 mm leaves a margin. The unit test
  // re-checks the claim on a grid.
  FalconWorkspace w;
  w.centre_mm = Eigen::Vector3d(0.0, 0.0, 130.0);
  w.half_extent_mm = 35.0;
  w.min_joint_rad = (35.0 - 65.0) * kPi / 180.0;
  w.max_joint_rad = (35.0 + 65.0) * kPi / 180.0;
  return w;
}

}  // namespace cathnav::devices
