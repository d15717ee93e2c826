#pragma once
// The safety clamp every MotionCommand passes through before it leaves the navigator
// (architecture example 12: the VXM driver enforces the actuator ranges again below us).
// Limits: actuator ranges (twist ±540°, knob ±45°, linear travel), per-axis speeds, a maximum
// tip speed, and a workspace bound on desired tip positions.
#include <array>
#include <cstddef>

#include <Eigen/Core>

#include "cathnav/control/nav_types.hpp"
#include "cathnav/model/robot.hpp"

namespace cathnav::control {

struct SafetyLimits {
  std::array<double, 3> min_units{0, 0, 0};  ///< per axis (mm, °, °), indexed by model::Axis
  std::array<double, 3> max_units{0, 0, 0};
  std::array<double, 3> max_speed_units_s{0, 0, 0};
  double min_speed_units_fraction = 0.01;    ///< slowest allowed speed, as a fraction of the max
  double max_tip_speed_mm_s = 20.0;
  double workspace_radius_mm = 60.0;         ///< bound on |p_d| in the O1 frame

  /// Actuator ranges and speeds from the robot; throws std::invalid_argument on an empty range
  /// or non-positive speed/tip limits.
  static SafetyLimits fromRobot(const model::RobotParams& robot, double max_tip_speed_mm_s, double workspace_radius_mm);
  bool inRange(const model::HandlePosition& h) const;
  model::HandlePosition clampToRange(const model::HandlePosition& h) const;
};

/// What bounds the tip speed of a move, computed by the navigator from its model and maps at the
/// configurations the move passes through.
/// - per_unit: upper bound of the tip speed per unit speed of each axis (mm per mm of travel,
///   mm per ° of twist or knob), indexed by model::Axis: column norms of J_p·K_handle.
/// - coupling: upper bound of |cos| between the tip-velocity directions of two axes, for the
///   pairs (travel, twist), (travel, knob), (twist, knob). With a_i = speed_i·per_unit_i, the tip
///   speed of axes moving together is at most √(Σ a_i² + 2 Σ c_ij a_i a_j): with every c = 1
///   (nothing known about the directions) that is the plain sum Σ a_i, with c = 0 the axes add
///   like orthogonal vectors (a twist turns the tip about the shaft axis, across the bending
///   plane, in which travel and knob move it).
struct TipSensitivity {
  std::array<double, 3> per_unit{0.0, 0.0, 0.0};
  std::array<double, 3> coupling{1.0, 1.0, 1.0};

  double& operator[](std::size_t axis) { return per_unit[axis]; }
  double operator[](std::size_t axis) const { return per_unit[axis]; }
  /// The coupling bound of two different axes.
  double couplingOf(int axis_a, int axis_b) const;
};

/// A safe, configuration-independent sensitivity for a catheter whose tip is at most
/// `reach_mm` from the shaft axis (twist: reach·k2·π/180), with travel slope k1 ≤ 1 and a knob
/// that changes the deflection by at most `deflection_per_knob` (rad/rad) and a tip at most
/// `arm_mm` from the deflection's centre of rotation.
TipSensitivity conservativeTipSensitivity(double reach_mm, double twist_slope, double deflection_per_knob, double arm_mm);

struct ClampReport {
  bool rejected = false;        ///< the command was unusable (non-finite) and became None
  bool target_clamped = false;  ///< a target coordinate was outside an actuator range
  bool speed_clamped = false;   ///< an axis speed was above its maximum (or not positive)
  bool tip_speed_scaled = false;///< speeds were reduced to respect the maximum tip speed
};

/// Returns the command made safe: targets inside the ranges, speeds within (0, max], and in
/// every phase the tip-speed bound of TipSensitivity ≤ max tip speed (speeds of a phase scaled
/// together so that the axes keep arriving together). Halt and None pass through unchanged.
MotionCommand clampCommand(const MotionCommand& cmd, const SafetyLimits& limits, const TipSensitivity& sensitivity,
                           ClampReport* report = nullptr);

/// What a limit-violation counter checks: true when a Move's targets are in range, its speeds in
/// (0, max] and every phase's tip-speed bound ≤ the maximum (with a relative tolerance).
bool commandWithinLimits(const MotionCommand& cmd, const SafetyLimits& limits, const TipSensitivity& sensitivity,
                         double tolerance = 1e-9);

/// Projects a desired tip position (O1 frame) into the ball of the workspace radius.
Eigen::Vector3d clampToWorkspace(const Eigen::Vector3d& p_O1_mm, double radius_mm);

}  // namespace cathnav::control
