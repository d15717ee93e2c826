#pragma once
// One physical Velmex stage driven by a VXM motor: where the carriage (or table) really is, its
// switches, and the faults that make it disagree with the motor's commanded steps.
//
// Positions are in motor steps on the stage's own physical scale (0 = the − limit switch of a
// linear stage, or the zero-reference switch edge of a rotary table). The VXM's position
// register is a different number: it starts at 0 wherever the stage happens to be at power-up,
// counts commanded steps, and only means something after homing.
#include <array>
#include <optional>
#include <vector>

#include "cathnav/model/robot.hpp"
#include "cathnav/sim/fault_plan.hpp"
#include "cathnav/sim/vxm_motion.hpp"

namespace cathnav::sim {

struct StageGeometry {
  bool rotary = false;
  // Linear stage (thesis §3.2.2: "two limit switches at both ends").
  double minus_limit_steps = 0.0;   ///< − switch trips at or below this position
  double plus_limit_steps = 10000.0;///< + switch trips at or above this position
  double hard_min_steps = -20.0;    ///< mechanical end stops: the motor stalls beyond them
  double hard_max_steps = 10020.0;
  // Rotary table with one zero-reference switch (thesis §3.2.2), active over an arc that
  // repeats every table revolution; it is wired to both limit inputs of its motor.
  double steps_per_table_rev = 7200.0;
  double home_edge_steps = 0.0;     ///< upper edge of the active arc
  double home_zone_steps = 200.0;   ///< arc width (the switch is active in [edge − width, edge])
  // Both kinds.
  double handle_zero_steps = 0.0;   ///< physical position that is handle value 0
  double initial_steps = 0.0;       ///< where the stage is at power-up

  /// A lead-screw slide of `travel_mm` with switches at both ends and `overtravel_mm` of room
  /// behind each switch; handle 0 at the − switch; starts at `initial_mm`.
  static StageGeometry linear(const model::AxisParams& axis, double travel_mm = 254.0, double overtravel_mm = 0.5,
                              double initial_mm = 0.0);
  /// A rotary table whose switch edge is handle 0, active over `zone_deg` below it; starts at
  /// `initial_deg` (handle units).
  static StageGeometry rotaryTable(const model::AxisParams& axis, double zone_deg = 10.0, double initial_deg = 0.0);
};

/// The robot's three stages (tables 3.1/3.2), in model::Axis order: the slide as long as the
/// configured travel range with 0.5 mm behind each limit switch, the twist and knob tables with
/// a 10° reference-switch arc; each starts at its value in `start`.
std::array<StageGeometry, 3> robotStages(const model::RobotParams& robot, const model::HandlePosition& start);

class StageAxis {
 public:
  StageAxis(model::Axis axis, const model::AxisParams& params, const StageGeometry& geometry);

  model::Axis axis() const { return axis_; }
  const model::AxisParams& params() const { return params_; }
  const StageGeometry& geometry() const { return geometry_; }

  /// Faults of this axis (lost steps, stall), taken from a FaultPlan.
  void setFaults(const std::vector<StageFault>& faults);

  /// The motor starts (or changes) an index at t_s: `profile` gives the commanded distance,
  /// `direction` its sign (+1/−1). Replaces any motion in progress from t_s on.
  void setMotion(double t_s, const MotionProfile& profile, int direction);
  /// The motor stops at t_s (after its profile has ended, or abruptly).
  void clearMotion(double t_s);
  /// The carriage slides `steps` further than commanded (kill at high speed).
  void slip(double t_s, double steps);
  /// Puts the carriage somewhere (tests, power-up).
  void place(double t_s, double physical_steps);

  /// Actual physical position at t_s (≥ the last setMotion/clearMotion time).
  double actualSteps(double t_s) const;
  /// Actual position in handle units (mm or degrees) through model::AxisParams.
  double handleUnits(double t_s) const;

  /// Switch inputs as the VXM reads them: true = tripped (the input is pulled low).
  bool minusInputTripped(double t_s) const;
  bool plusInputTripped(double t_s) const;
  /// First time ≥ t_from_s at which the input the current motion runs into trips, or kNever
  /// if it does not before the motion ends.
  double tripTime(double t_from_s) const;

 private:
  double integrate(double t_s) const;  // actual position under the current motion at t_s
  double gainAt(double t_s) const;     // fraction of commanded steps the carriage follows
  double clampHard(double p) const;
  bool tripped(double actual, int direction) const;

  model::Axis axis_;
  model::AxisParams params_;
  StageGeometry geometry_;
  std::vector<StageFault> faults_;

  double anchor_t_s_ = 0.0;
  double anchor_steps_ = 0.0;
  std::optional<MotionProfile> motion_;
  int direction_ = 1;
};

}  // namespace cathnav::sim
