#pragma once
// Handle actuation → shaft joints (thesis §2.4.3) and the inverses the joint-space controller
// needs. Handle values are in robot units (knob_deg, twist_deg, travel_mm); shaft values are the
// model joints (θ3 rad, θ2 rad, d1 mm).
//
// Knob → deflection, (2.23) with dead zone and (2.24) reversal backlash:
//   deflection θ = π/2 − θ3 (2.22);  θ = a · DZ(u),  DZ(u) = sign(u)·max(|u| − θ0, 0)
// where u is the *engaged* knob angle: the angle the taut pull wire actually transmits. While the
// knob moves in direction d, u follows the branch line u = x + σ_d, and it is held (play) for a
// while after every reversal. The line of the new direction is set at the reversal point Θ_k:
//   σ_d = (1 − k3)·(Θ_k − Θ_0)
// with Θ_0 the knob angle at which the map was created (the model starts engaged, u = x).
// Consequence: after a reversal the knob must travel
//   (1 − k3)·|Θ_k − Θ_{k−1}|
// before the deflection moves again, i.e. (1 − k3) times the stroke just completed. For the
// thesis's strokes, which start at the neutral knob (Θ_{k−1} = 0), that is (2.24) with the cam
// radius removed: the printed θ_knob^bl = r_cam(1 − k3)Θ_knob is a wire *length* (mm·rad); the
// knob *angle* that takes up that slack is the length divided by r_cam. Measuring the stroke
// from the previous reversal rather than from neutral keeps the loop from drifting under
// asymmetric cycling. A stroke that ends inside the play (u never moved) leaves the line of the
// other direction where it was, so u is continuous and monotone in x (|Δu| ≤ |Δx|).
// Derivation and figures: docs/control-core.md.
//
// Twist (2.25) θ2 = k2·θ_twist + B2 and translation (2.26) d1 = k1·d_handle + B1 are the same
// play operator with a constant width: B takes one value while the handle moves forward and
// another while it moves backward; their difference is the reversal backlash.
#include "cathnav/control/solver_status.hpp"
#include "cathnav/model/types.hpp"

namespace cathnav::control {

enum class MotionDirection : int { Negative = -1, Positive = +1 };

// ---------------------------------------------------------------------------------------------
// Knob → deflection (θ3)

/// How the slack a knob reversal leaves is modelled (docs/navigation.md, "Knob hysteresis").
enum class KnobHysteresis {
  /// (2.21)/(2.24) as the thesis writes them: each reversal places a branch line u = x + σ with
  /// σ = (1 − k3)(Θ_k − Θ_0), the slack measured from the reference knob angle Θ_0.
  ReversalLines,
  /// (2.24) as a play band around the knob: the engaged angle u stays put until the knob has
  /// crossed a gap that grows with the bend, gap(u) = min_backlash + r_cam(1 − k3)|u|. Slack
  /// does not accumulate over reversals: crossing the dead zone resets it.
  Play,
};

struct KnobParams {
  double slope = kUnset;               ///< a of (2.23): deg of deflection θ per deg of knob, > 0
  double dead_zone_deg = kUnset;       ///< θ0 ≥ 0, in knob degrees (§4.2 measured ≈ 10°)
  double backlash_factor_k3 = kUnset;  ///< k3 ∈ [0, 1] of (2.21)/(2.24); 1 = both wires taut
  KnobHysteresis hysteresis = KnobHysteresis::ReversalLines;
  double cam_ratio = 0.5;              ///< Play: r_cam of (2.24) as a ratio, ≥ 0
  double min_backlash_deg = 0.0;       ///< Play: the gap at zero bend (knob degrees), ≥ 0
};
void validate(const KnobParams& params);

/// Stateful knob → θ3 hysteresis model. Feed it the knob angles the robot reaches, in order.
class DeflectionMap {
 public:
  /// Starts engaged at u = initial_knob_deg, last moved in initial_direction.
  DeflectionMap(const KnobParams& params, double initial_knob_deg, MotionDirection initial_direction);

  /// Advances the play state to a new knob angle and returns θ3 (rad).
  double update(double knob_deg);
  /// The knob angle that, fed to update() from the current state, gives θ3 = theta3_rad. It lies
  /// on the side of the current knob angle the motion must go (reversal backlash included). A θ3
  /// inside the dead zone (straight shaft) returns the nearest knob angle that keeps it straight.
  /// Not clamped to the robot's knob range: the caller applies actuator limits.
  double knobForTheta3(double theta3_rad) const;

  double theta3Rad() const;
  double deflectionDeg() const;              ///< θ = π/2 − θ3 in degrees
  double knobDeg() const { return knob_deg_; }
  double engagedKnobDeg() const { return engaged_deg_; }  ///< u
  MotionDirection direction() const { return direction_; }
  double lastReversalDeg() const { return last_reversal_deg_; }  ///< knob angle of the latest reversal
  double referenceKnobDeg() const { return reference_deg_; }     ///< Θ_0
  /// σ_d of the branch line u = x + σ_d the knob follows when it next moves in direction d.
  double lineOffsetDeg(MotionDirection d) const;
  /// The reversal Θ_k that placed the current line of direction d (Θ_0 before any), and whether
  /// that line was placed by the rule σ_d = (1 − k3)(Θ_k − Θ_0) rather than moved by the
  /// no-jump guard (which random-motion tests never see fire); the identifier skips such lines.
  double lineReversalDeg(MotionDirection d) const;
  bool lineFollowsReversalRule(MotionDirection d) const;
  /// True when the latest update() pushed u along the line (engaged), false inside the play.
  bool followingLine() const { return following_line_; }
  const KnobParams& params() const { return params_; }
  /// Swaps in newly identified parameters; the state (u, Θ_k) is kept, so θ3 stays continuous
  /// until the next motion.
  void setParams(const KnobParams& params);

  /// θ = a·DZ(u) in degrees, the memoryless part of the model.
  static double deflectionDegForEngaged(const KnobParams& params, double engaged_knob_deg);

 private:
  double playHalfWidth(double u) const;
  /// The engaged angle when the knob at x pushes the band's lower (Positive) or upper edge.
  double playPushed(double x, MotionDirection d) const;

  KnobParams params_;
  double knob_deg_;
  double engaged_deg_;
  double reference_deg_;
  double last_reversal_deg_;
  struct Line {
    double offset_deg;    ///< σ
    double reversal_deg;  ///< Θ_k that placed it
    bool regular;         ///< σ = (1 − k3)(Θ_k − Θ_0) holds
  };
  // What the line of direction d would be if the knob moved that way now.
  Line candidateLine(MotionDirection d) const;
  Line& line(MotionDirection d) { return d == MotionDirection::Positive ? line_positive_ : line_negative_; }
  const Line& line(MotionDirection d) const { return d == MotionDirection::Positive ? line_positive_ : line_negative_; }
  Line line_positive_;        ///< followed while the knob angle increases
  Line line_negative_;        ///< followed while it decreases
  bool stroke_engaged_;       ///< u has moved since the latest reversal
  bool following_line_;
  MotionDirection direction_;
};

// ---------------------------------------------------------------------------------------------
// Twist (2.25) and translation (2.26)

struct LinearPlayParams {
  double slope = kUnset;               ///< k2 (deg/deg) or k1 (mm/mm), > 0
  double intercept_forward = kUnset;   ///< B while the handle moves in + direction (shaft units)
  double intercept_backward = kUnset;  ///< B while it moves in − direction, ≥ intercept_forward
  /// Reversal backlash in handle units: how far the handle moves before the shaft follows.
  double backlashHandleUnits() const { return (intercept_backward - intercept_forward) / slope; }
};
void validate(const LinearPlayParams& params, const char* which);

/// y = slope·x + B_forward while moving +, y = slope·x + B_backward while moving −, y held in
/// between (play operator). Units are whatever the caller uses on each side.
class LinearPlayMap {
 public:
  /// Starts on the line of initial_direction at x = initial_input.
  LinearPlayMap(const LinearPlayParams& params, double initial_input, MotionDirection initial_direction);
  double update(double input);
  /// The input that, fed to update() from the current state, gives output = desired.
  double inputFor(double desired_output) const;
  double output() const { return output_; }
  double input() const { return input_; }
  MotionDirection direction() const { return direction_; }
  const LinearPlayParams& params() const { return params_; }
  void setParams(const LinearPlayParams& params);

 private:
  LinearPlayParams params_;
  double input_;
  double output_;
  MotionDirection direction_;
};

// ---------------------------------------------------------------------------------------------
// The three maps together: HandlePosition ⇄ ShaftJoints.

struct ActuationParams {
  LinearPlayParams translation;  ///< (2.26): travel_mm → d1_mm
  LinearPlayParams twist;        ///< (2.25): twist_deg → θ2 in degrees
  KnobParams knob;               ///< (2.23)/(2.24): knob_deg → θ3
};
void validate(const ActuationParams& params);

class HandleActuation {
 public:
  HandleActuation(const ActuationParams& params, const model::HandlePosition& initial,
                  MotionDirection initial_direction);
  /// Advances all three play states to the handle position the robot reached.
  model::ShaftJoints update(const model::HandlePosition& handle);
  model::ShaftJoints shaft() const;
  /// Inverse of update() from the current state: the handle position that yields `desired`.
  /// This is K_handle of fig 3.14 in its nonlinear form (backlash and dead zone compensated).
  model::HandlePosition handleFor(const model::ShaftJoints& desired) const;
  void setParams(const ActuationParams& params);
  /// Replaces the translation map, parameters and play state (an identified replica that was
  /// fed the same handle positions).
  void setTranslation(const LinearPlayMap& map) { translation_ = map; }

  const LinearPlayMap& translation() const { return translation_; }
  const LinearPlayMap& twist() const { return twist_; }
  const DeflectionMap& knob() const { return knob_; }

 private:
  LinearPlayMap translation_;
  LinearPlayMap twist_;
  DeflectionMap knob_;
};

}  // namespace cathnav::control
