#include "cathnav/control/estimation.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

#include "cathnav/common/numbers.hpp"
#include "cathnav/model/kinematics.hpp"
#include "param_checks.hpp"

namespace cathnav::control {

// ---------------------------------------------------------------------------------------------
// Differential

double translationDelta(const ShaftObservation& t1, const ShaftObservation& t2) {
  const Eigen::Vector3d d = t2.o1_tracker_mm - t1.o1_tracker_mm;
  const double along = t1.R_tracker_base.col(2).dot(d);
  return along < 0.0 ? -d.norm() : d.norm();  // (3.3); sign(0) counts as +, the magnitude is then 0 or lateral
}

double translationAlongAxis(const ShaftObservation& t1, const ShaftObservation& t2) {
  return t1.R_tracker_base.col(2).dot(t2.o1_tracker_mm - t1.o1_tracker_mm);
}

double twistDelta(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R2) {
  const Eigen::Vector3d y1 = R1.col(1), y2 = R2.col(1);
  const Eigen::Vector3d c = y1.cross(y2);
  const double magnitude = std::atan2(c.norm(), y1.dot(y2));  // (3.4) arccos(y1·y2), well conditioned
  // The thesis takes the sign from the commanded twist. The measurement carries it: the
  // rotation from y1 to y2 is about +z_S when (y1 × y2)·z_S > 0.
  return c.dot(R1.col(2)) < 0.0 ? -magnitude : magnitude;
}

double deflectionFromKeyPositions(const ShaftObservation& obs) {
  const Eigen::Vector3d chord = obs.o4_tracker_mm - obs.o1_tracker_mm;
  const double n = chord.norm();
  if (!(n >= 1e-9)) return std::numeric_limits<double>::quiet_NaN();
  // (3.5) arcsin(z·c/|c|), evaluated as atan2(z·c, |z × c|): the same angle, but arcsin loses
  // half the digits next to ±π/2 (the straight shaft), where its derivative is infinite.
  const Eigen::Vector3d z = obs.R_tracker_base.col(2);
  return std::atan2(z.dot(chord), z.cross(chord).norm());
}

JointDeltas jointDeltas(const ShaftObservation& t1, const ShaftObservation& t2) {
  JointDeltas out;
  out.delta_d1_mm = translationDelta(t1, t2);
  out.delta_theta2_rad = twistDelta(t1.R_tracker_base, t2.R_tracker_base);
  out.theta3_t1_rad = deflectionFromKeyPositions(t1);
  out.theta3_t2_rad = deflectionFromKeyPositions(t2);
  out.delta_theta3_rad = out.theta3_t2_rad - out.theta3_t1_rad;  // (3.6)
  out.valid = std::isfinite(out.delta_d1_mm) && std::isfinite(out.delta_theta2_rad) &&
              std::isfinite(out.delta_theta3_rad);
  return out;
}

// ---------------------------------------------------------------------------------------------
// Absolute

Eigen::Vector3d tipInBaseFrame(const ShaftObservation& obs) {
  return obs.R_tracker_base.transpose() * (obs.o6_tracker_mm - obs.o1_tracker_mm);  // (3.13)
}

void validate(const GridSearchParams& p) {
  detail::requirePositive(p.step_deg, "GridSearchParams.step_deg");
  if (p.step_deg > 90.0) detail::badParam("GridSearchParams.step_deg", "must be <= 90", p.step_deg);
  detail::requireLess(p.theta3_min_rad, p.theta3_max_rad, "GridSearchParams.theta3_min_rad",
                      "GridSearchParams.theta3_max_rad");
}

void validate(const LocalRefineParams& p) {
  detail::requirePositiveInt(p.max_iterations, "LocalRefineParams.max_iterations");
  detail::requirePositive(p.min_box_half_width_rad, "LocalRefineParams.min_box_half_width_rad");
  detail::requirePositive(p.step_tolerance_rad, "LocalRefineParams.step_tolerance_rad");
  detail::requirePositive(p.initial_damping, "LocalRefineParams.initial_damping");
}

namespace {

struct Box {
  double theta2_lo, theta2_hi, theta3_lo, theta3_hi;
  Eigen::Vector2d clamp(const Eigen::Vector2d& x) const {
    return {std::clamp(x(0), theta2_lo, theta2_hi), std::clamp(x(1), theta3_lo, theta3_hi)};
  }
};

struct LmOutcome {
  Eigen::Vector2d x;
  double residual_mm;
  int iterations;
  long evaluations;
  bool converged;
  bool constraint_active;
  bool finite;
};

model::ShaftJoints jointsAt(const Eigen::Vector2d& x) { return {0.0, x(0), x(1)}; }

// Projected Levenberg–Marquardt on x = (θ2, θ3), d1 = 0, minimising |p_a − p_m(x)|².
LmOutcome levenbergMarquardt(const model::CatheterParams& cat, const Eigen::Vector3d& p_a, const Eigen::Vector2d& x0,
                             const Box& box, int max_iterations, double step_tolerance, double mu0) {
  LmOutcome out{box.clamp(x0), 0.0, 0, 0, false, false, true};
  Eigen::Vector3d f = p_a - model::tipPosition(cat, jointsAt(out.x));
  ++out.evaluations;
  double cost = f.squaredNorm();
  double mu = mu0;
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  constexpr double kMuGiveUp = 1e12;  // at this damping a step cannot change the cost any more
  while (out.iterations < max_iterations) {
    ++out.iterations;
    const Eigen::Matrix<double, 3, 2> J = model::positionJacobian(cat, jointsAt(out.x)).rightCols<2>();
    const Eigen::Matrix2d A = J.transpose() * J;
    g = J.transpose() * f;
    // Marquardt scaling with a floor: near the straight shaft the θ2 column vanishes.
    const double floor = 1e-9 * (A.trace() + 1.0);
    Eigen::Matrix2d M = A;
    M(0, 0) += mu * std::max(A(0, 0), floor);
    M(1, 1) += mu * std::max(A(1, 1), floor);
    const Eigen::Vector2d delta = M.ldlt().solve(g);
    const Eigen::Vector2d x_new = box.clamp(out.x + delta);
    const double step = (x_new - out.x).norm();
    if (!std::isfinite(step)) {
      out.finite = false;
      break;
    }
    if (step == 0.0) {  // the projected step is null: stationary in the box
      out.converged = true;
      break;
    }
    const Eigen::Vector3d f_new = p_a - model::tipPosition(cat, jointsAt(x_new));
    ++out.evaluations;
    const double cost_new = f_new.squaredNorm();
    if (cost_new < cost) {
      out.x = x_new;
      f = f_new;
      cost = cost_new;
      mu = std::max(mu / 3.0, 1e-12);
      if (step < step_tolerance) {
        out.converged = true;
        break;
      }
    } else {
      mu *= 4.0;
      if (mu > kMuGiveUp) {
        out.converged = true;
        break;
      }
    }
  }
  out.residual_mm = std::sqrt(cost);
  // On the box and pulled outward by the gradient: the unconstrained minimum lies outside.
  g = model::positionJacobian(cat, jointsAt(out.x)).rightCols<2>().transpose() * f;
  const double eps = 1e-12;
  out.constraint_active = (out.x(0) <= box.theta2_lo + eps && g(0) < 0.0) ||
                          (out.x(0) >= box.theta2_hi - eps && g(0) > 0.0) ||
                          (out.x(1) <= box.theta3_lo + eps && g(1) < 0.0) ||
                          (out.x(1) >= box.theta3_hi - eps && g(1) > 0.0);
  out.finite = out.finite && out.x.allFinite() && std::isfinite(out.residual_mm);
  return out;
}

double jointDistance(const model::ShaftJoints& a, const model::ShaftJoints& b) {
  return std::hypot(wrapToPi(a.theta2_rad - b.theta2_rad), a.theta3_rad - b.theta3_rad);
}

// LM parameters for the polish of a grid cell: a handful of steps is enough inside one cell.
constexpr int kPolishIterations = 20;
constexpr double kPolishStepTolerance = 1e-10;
constexpr double kPolishDamping = 1e-3;

}  // namespace

JointEstimate initializeJoints(const model::CatheterParams& cat, const Eigen::Vector3d& p_a,
                               const GridSearchParams& params, const model::ShaftJoints* previous) {
  validate(params);
  model::validateCatheterParams(cat);
  JointEstimate out;
  if (!p_a.allFinite() || (previous != nullptr && !previous->asVector().allFinite())) {
    out.message = "non-finite tip position or previous estimate";
    return out;
  }
  const double step = params.step_deg * detail::kDegToRad;
  const int n2 = std::max(1, static_cast<int>(std::floor(360.0 / params.step_deg + 1e-9)));
  const int n3 = static_cast<int>(std::floor((params.theta3_max_rad - params.theta3_min_rad) / step + 1e-9)) + 1;

  // p_m(0, θ2, θ3) = (r(θ3) cθ2, r(θ3) sθ2, z(θ3)) by (3.7), so over the grid
  //   |p_a − p_m|² = r² − 2 r·a(θ2) + (z − p_z)² + |p_xy|²,   a(θ2) = cθ2 p_x + sθ2 p_y.
  // For a fixed θ3 row the best θ2 column is the largest a if r > 0 and the smallest if r < 0,
  // so the exhaustive minimum over all n2 × n3 cells needs only those two columns per row. The
  // result (including the first-cell tie-break of a plain double loop) is that of scanning
  // every cell, at the cost of n2 + n3 evaluations.
  int i_max = 0, i_min = 0;
  double a_max = -std::numeric_limits<double>::infinity(), a_min = std::numeric_limits<double>::infinity();
  for (int i = 0; i < n2; ++i) {
    const double t2 = i * step;
    const double a = std::cos(t2) * p_a.x() + std::sin(t2) * p_a.y();
    if (a > a_max) {
      a_max = a;
      i_max = i;
    }
    if (a < a_min) {
      a_min = a;
      i_min = i;
    }
  }
  double best_cost = std::numeric_limits<double>::infinity();
  int best_i = 0, best_j = 0;
  for (int j = 0; j < n3; ++j) {
    const double t3 = params.theta3_min_rad + j * step;
    const double r = model::radialReach(cat, t3);
    const double dz = model::axialReach(cat, t3) - p_a.z();
    // r = 0 (tip on the axis): every column ties, the first one wins as in the plain loop.
    const int i = r > 0.0 ? i_max : (r < 0.0 ? i_min : 0);
    const double a = r > 0.0 ? a_max : (r < 0.0 ? a_min : 0.0);
    const double cost = dz * dz + r * r - 2.0 * r * a;
    if (cost < best_cost) {
      best_cost = cost;
      best_i = i;
      best_j = j;
    }
  }
  const Eigen::Vector2d cell(best_i * step, params.theta3_min_rad + best_j * step);
  const Box box{cell(0) - step, cell(0) + step, std::max(cell(1) - step, params.theta3_min_rad),
                std::min(cell(1) + step, params.theta3_max_rad)};
  const LmOutcome lm = levenbergMarquardt(cat, p_a, cell, box, kPolishIterations, kPolishStepTolerance, kPolishDamping);
  out.grid_cells = static_cast<long>(n2) * n3;
  out.evaluations = n2 + n3 + lm.evaluations;
  out.iterations = lm.iterations;
  if (!lm.finite) {
    out.message = "non-finite model evaluation";
    return out;
  }
  model::ShaftJoints q{0.0, lm.x(0), lm.x(1)};
  q.theta2_rad -= kTwoPi * std::floor(q.theta2_rad / kTwoPi);  // canonical [0, 2π)
  if (previous != nullptr) {
    // Bidirectional redundancy (§2.3.4): both reach p_a; keep the branch the shaft is on.
    const model::ShaftJoints m = model::mirrorConfiguration(q);
    if (jointDistance(m, *previous) < jointDistance(q, *previous)) {
      q = m;
      out.mirrored = true;
    }
    q.theta2_rad = previous->theta2_rad + wrapToPi(q.theta2_rad - previous->theta2_rad);
  }
  out.q = q;
  out.residual_mm = (p_a - model::tipPosition(cat, q)).norm();
  out.converged = lm.converged;
  out.status = SolverStatus::Converged;
  out.message = "global grid minimum";
  return out;
}

JointEstimate refineJoints(const model::CatheterParams& cat, const Eigen::Vector3d& p_a,
                           const model::ShaftJoints& q_previous, double delta_theta2_rad, double delta_theta3_rad,
                           const LocalRefineParams& params) {
  validate(params);
  JointEstimate out;
  out.q = q_previous;
  if (!p_a.allFinite() || !q_previous.asVector().allFinite() || !std::isfinite(delta_theta2_rad) ||
      !std::isfinite(delta_theta3_rad)) {
    out.message = "non-finite input";
    return out;
  }
  // (3.9) box; the floor lets the estimate follow a shaft whose differential reading is ~0.
  const double h2 = std::max(std::abs(2.0 * delta_theta2_rad), params.min_box_half_width_rad);
  const double h3 = std::max(std::abs(2.0 * delta_theta3_rad), params.min_box_half_width_rad);
  const Box box{q_previous.theta2_rad - h2, q_previous.theta2_rad + h2,
                std::max(q_previous.theta3_rad - h3, model::kMinPhysicalTheta3),
                std::min(q_previous.theta3_rad + h3, model::kMaxPhysicalTheta3)};
  const Eigen::Vector2d x0(q_previous.theta2_rad, q_previous.theta3_rad);
  const LmOutcome lm = levenbergMarquardt(cat, p_a, x0, box, params.max_iterations, params.step_tolerance_rad,
                                          params.initial_damping);
  out.iterations = lm.iterations;
  out.evaluations = lm.evaluations;
  if (!lm.finite) {
    out.message = "non-finite model evaluation";
    return out;
  }
  out.q = {0.0, lm.x(0), lm.x(1)};
  out.residual_mm = lm.residual_mm;
  out.converged = lm.converged;
  out.constraint_active = lm.constraint_active;
  if (lm.converged && !lm.constraint_active) {
    out.status = SolverStatus::Converged;
    out.message = "local minimum inside the (3.9) box";
  } else {
    out.status = SolverStatus::Degraded;
    out.message = lm.constraint_active ? "minimum lies outside the (3.9) box: estimate held at its edge"
                                       : "iteration cap reached";
  }
  return out;
}

}  // namespace cathnav::control
