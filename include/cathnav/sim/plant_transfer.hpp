#pragma once
// How the handle's three motions reach the distal shaft (thesis §2.4.3, §4.2, §6.1.2).
// Each axis is a stateful, rate-independent hysteresis element stepped with the handle
// position: the output depends on the sequence of handle extrema, never on speed or on how
// finely a monotone move is sampled.
#include "cathnav/model/types.hpp"
#include "cathnav/sim/plant_params.hpp"

namespace cathnav::sim {

/// Play (backlash) operator with a dead band whose half-width grows with the output,
/// h(y) = h0 + β|y|. The output stays put until the input has crossed the band, then
/// follows it with slope 1/(1 ± β). With β = 0 this is the classic play operator; β > 0 gives
/// a reversal backlash proportional to the angle reversed at ((2.24) for the knob, wind-up for
/// the twist). Requires 0 ≤ β < 1.
class PlayOperator {
 public:
  PlayOperator() = default;
  PlayOperator(double base_half_width, double growth);

  double step(double input);
  /// Places the output without history (the element at rest at `output`).
  void reset(double output) { y_ = output; }
  double output() const { return y_; }
  double halfWidth(double output) const;

 private:
  double h0_ = 0.0;
  double beta_ = 0.0;
  double y_ = 0.0;
};

/// Knob angle (deg) → deflection θ = π/2 − θ3 (deg), signed: play → dead zone θ0 → slope.
class KnobTransfer {
 public:
  explicit KnobTransfer(const KnobTransferParams& p);
  double step(double knob_deg);
  double deflection_deg() const { return deflection_deg_; }
  /// Static curve after the backlash: deflection for an effective cam angle (deg).
  double deflectionForCam(double cam_deg) const;
  void reset(double knob_deg);  ///< relaxed at this knob angle, approached from zero

 private:
  KnobTransferParams p_;
  PlayOperator play_;
  double deflection_deg_ = 0.0;
};

/// Handle twist (deg) → θ2 (deg) of (2.25) with reversal backlash and wind-up.
class TwistTransfer {
 public:
  explicit TwistTransfer(const TwistTransferParams& p);
  double step(double twist_deg);
  double theta2_deg() const { return theta2_deg_; }
  /// The shaft angle (2.25) gives without the stick-slip (the torque-free angle).
  double torqueFreeTheta2_deg() const { return free_deg_; }
  void reset(double twist_deg);

 private:
  /// The stick-slip element: a play whose half-width depends on where the shaft is, a sawtooth
  /// h₊(θ) = Δ·frac(θ/p) forward and h₋ = Δ − h₊ backward. The shaft takes the nearest angle
  /// whose band holds the torque-free angle, so the element is rate independent and does not
  /// depend on how finely a move is sampled; where the sawtooth drops, the shaft slips.
  double stickSlip(double free_deg) const;

  TwistTransferParams p_;
  PlayOperator play_;
  double free_deg_ = 0.0;
  double theta2_deg_ = 0.0;
};

/// Handle travel (mm) → d1 (mm) of (2.26): |Δd1| ≤ k1·|Δtravel| ≤ |Δtravel|.
class TranslationTransfer {
 public:
  explicit TranslationTransfer(const TranslationTransferParams& p);
  double step(double travel_mm);
  double d1_mm() const { return d1_mm_; }
  void reset(double travel_mm);

 private:
  TranslationTransferParams p_;
  PlayOperator play_;
  double d1_mm_ = 0.0;
};

/// The three transfers together: HandlePosition in, true ShaftJoints out.
class HandleToShaftTransfer {
 public:
  HandleToShaftTransfer(const KnobTransferParams& knob, const TwistTransferParams& twist,
                        const TranslationTransferParams& translation);
  model::ShaftJoints step(const model::HandlePosition& h);
  model::ShaftJoints joints() const;
  /// The state a catheter placed by hand at `h` would have: every element relaxed at the
  /// handle zero, then moved monotonically to `h`.
  void placeAt(const model::HandlePosition& h);

  const KnobTransfer& knob() const { return knob_; }
  const TwistTransfer& twist() const { return twist_; }
  const TranslationTransfer& translation() const { return translation_; }

 private:
  KnobTransfer knob_;
  TwistTransfer twist_;
  TranslationTransfer translation_;
};

}  // namespace cathnav::sim
