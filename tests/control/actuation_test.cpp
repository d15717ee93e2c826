// Handle actuation maps (2.23)–(2.26) and their inverses.
#include "cathnav/control/actuation.hpp"

#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "control/control_test_support.hpp"

namespace cathnav::control {
namespace {

using namespace cathnav::control::testing;

// §4.2: dead zone ≈ 10°. a = 2.4 puts a 45° knob near a 84° deflection; k3 = 0.7 (β = 0.3).
KnobParams steeroCathKnob() { return {2.4, 10.0, 0.7}; }

double deflectionDegOf(double theta3_rad) { return (kPi / 2.0 - theta3_rad) / kDeg; }

// Steps the knob from its current angle to `to` in increments of `step`, returning the knob
// angle at which the deflection first changes (NaN if it never does).
double knobWhereDeflectionStartsMoving(DeflectionMap& m, double to, double step) {
  const double start = m.deflectionDeg();
  const double dir = to > m.knobDeg() ? 1.0 : -1.0;
  for (double x = m.knobDeg() + dir * step; dir * (to - x) >= -1e-12; x += dir * step) {
    m.update(x);
    if (std::abs(m.deflectionDeg() - start) > 1e-9) return x;
  }
  return std::nan("");
}

TEST(DeflectionMap, InsideTheDeadZoneTheShaftStaysStraight) {
  DeflectionMap m(steeroCathKnob(), 0.0, MotionDirection::Positive);
  for (double x : {3.0, 9.99, -5.0, -9.99, 0.0}) {
    m.update(x);
    EXPECT_DOUBLE_EQ(m.theta3Rad(), kPi / 2.0) << "knob " << x;
  }
}

TEST(DeflectionMap, OutwardFromNeutralFollowsTheLineOf223) {
  const KnobParams p = steeroCathKnob();
  DeflectionMap m(p, 0.0, MotionDirection::Positive);
  for (double x = 0.0; x <= 45.0; x += 0.5) {
    m.update(x);
    const double expected = x > p.dead_zone_deg ? p.slope * (x - p.dead_zone_deg) : 0.0;
    EXPECT_NEAR(deflectionDegOf(m.theta3Rad()), expected, 1e-9) << "knob " << x;
  }
  DeflectionMap n(p, 0.0, MotionDirection::Negative);
  n.update(-30.0);
  EXPECT_NEAR(n.deflectionDeg(), -p.slope * 20.0, 1e-12);  // symmetric bend the other way
  EXPECT_GT(n.theta3Rad(), kPi / 2.0);                      // θ3 > π/2: the mirror bend
}

TEST(DeflectionMap, ReversalBacklashIsOneMinusK3TimesTheStroke_224) {
  const KnobParams p = steeroCathKnob();
  const double beta = 1.0 - p.backlash_factor_k3;
  DeflectionMap m(p, 0.0, MotionDirection::Positive);
  m.update(40.0);  // stroke 0 → 40 from neutral: (2.24) with Θ_knob = 40°
  const double first = knobWhereDeflectionStartsMoving(m, 0.0, 0.01);
  EXPECT_NEAR(40.0 - first, beta * 40.0, 0.011);  // 12° of play
  m.update(20.0);  // down to 20, then back up: stroke 40 → 20 has length 20
  const double second = knobWhereDeflectionStartsMoving(m, 45.0, 0.01);
  EXPECT_NEAR(second - 20.0, beta * 20.0, 0.011);  // 6° of play
}

TEST(DeflectionMap, ReverseBranchIsTheForwardLineShifted) {
  const KnobParams p = steeroCathKnob();
  DeflectionMap m(p, 0.0, MotionDirection::Positive);
  m.update(40.0);
  m.update(25.0);  // past the 12° play: on the reverse line u = x + 12
  EXPECT_NEAR(m.deflectionDeg(), p.slope * (25.0 + 12.0 - p.dead_zone_deg), 1e-9);
}

TEST(DeflectionMap, DeflectionIsContinuousAndOneSidedLipschitzUnderRandomMotion) {
  const KnobParams p = steeroCathKnob();
  DeflectionMap m(p, 0.0, MotionDirection::Positive);
  std::mt19937 rng(7);
  double x = 0.0;
  for (int i = 0; i < 20000; ++i) {
    // Random walk with frequent reversals, small and large steps, clamped to the knob range.
    const double step = (i % 7 == 0 ? 3.0 : 0.2) * uniform(rng, -1.0, 1.0);
    const double next = std::clamp(x + step, -45.0, 45.0);
    const double u_before = m.engagedKnobDeg(), theta_before = m.deflectionDeg();
    m.update(next);
    ASSERT_LE(std::abs(m.engagedKnobDeg() - u_before), std::abs(next - x) + 1e-12) << "step " << i;
    ASSERT_LE(std::abs(m.deflectionDeg() - theta_before), p.slope * std::abs(next - x) + 1e-9);
    // The play never exceeds (1 − k3) × the full knob range.
    ASSERT_LE(std::abs(m.engagedKnobDeg() - next), (1.0 - p.backlash_factor_k3) * 90.0 + 1e-9);
    x = next;
  }
}

TEST(DeflectionMap, UnderRandomMotionEveryLineIsPlacedByTheReversalRule) {
  // The no-jump guard in the map is a safety net: with per-direction lines it never has to act,
  // so every branch really is σ = (1 − k3)(Θ_k − Θ_0) — what the identifier's regression assumes.
  std::mt19937 rng(21);
  int reversals = 0;
  for (double k3 : {0.0, 0.3, 0.7, 1.0}) {
    DeflectionMap m({2.4, 10.0, k3}, uniform(rng, -20.0, 20.0), MotionDirection::Positive);
    double x = m.knobDeg();
    for (int i = 0; i < 20000; ++i) {
      const double next = std::clamp(x + (i % 5 == 0 ? 4.0 : 0.3) * uniform(rng, -1.0, 1.0), -45.0, 45.0);
      const MotionDirection before = m.direction();
      m.update(next);
      if (m.direction() != before) {
        ++reversals;
        ASSERT_TRUE(m.lineFollowsReversalRule(m.direction())) << "k3 " << k3 << " step " << i;
      }
      x = next;
    }
  }
  EXPECT_GT(reversals, 10000);
}

TEST(DeflectionMap, AsymmetricCyclingDoesNotDrift) {
  DeflectionMap m(steeroCathKnob(), 0.0, MotionDirection::Positive);
  m.update(40.0);
  m.update(15.0);
  m.update(40.0);
  const double at_top = m.deflectionDeg();
  for (int cycle = 0; cycle < 200; ++cycle) {
    m.update(15.0);
    m.update(40.0);
  }
  EXPECT_NEAR(m.deflectionDeg(), at_top, 1e-9);
}

TEST(DeflectionMap, InverseThenForwardReachesTheRequestedDeflection) {
  const KnobParams p = steeroCathKnob();
  std::mt19937 rng(11);
  for (int trial = 0; trial < 2000; ++trial) {
    DeflectionMap m(p, 0.0, MotionDirection::Positive);
    for (int k = 0; k < 6; ++k) m.update(uniform(rng, -45.0, 45.0));  // a random history
    const double theta3_target = kPi / 2.0 - uniform(rng, -80.0, 80.0) * kDeg;
    const double knob = m.knobForTheta3(theta3_target);
    const double u_before = m.engagedKnobDeg();
    const double knob_before = m.knobDeg();
    DeflectionMap probe = m;
    probe.update(knob);
    ASSERT_NEAR(probe.theta3Rad(), theta3_target, 1e-12) << "trial " << trial;
    // The knob moves the way the engaged angle must go (never "through" the play backwards).
    if (probe.engagedKnobDeg() != u_before) {
      ASSERT_GT((knob - knob_before) * (probe.engagedKnobDeg() - u_before), 0.0) << "trial " << trial;
    }
  }
}

TEST(DeflectionMap, InverseForAStraightShaftStaysInsideTheDeadZone) {
  DeflectionMap m(steeroCathKnob(), 0.0, MotionDirection::Positive);
  m.update(30.0);
  const double knob = m.knobForTheta3(kPi / 2.0);
  m.update(knob);
  EXPECT_DOUBLE_EQ(m.theta3Rad(), kPi / 2.0);
  EXPECT_NEAR(m.engagedKnobDeg(), 10.0, 1e-12);  // the dead-zone edge nearest the current u
}

TEST(KnobParams, OutOfRangeValuesAreRejectedByName) {
  KnobParams p = steeroCathKnob();
  p.backlash_factor_k3 = 1.2;
  try {
    DeflectionMap m(p, 0.0, MotionDirection::Positive);
    FAIL() << "k3 = 1.2 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("backlash_factor_k3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(DeflectionMap(KnobParams{}, 0.0, MotionDirection::Positive), std::invalid_argument);
  EXPECT_THROW(DeflectionMap(steeroCathKnob(), 0.0, MotionDirection::Positive).update(NAN), std::invalid_argument);
}

// ---- the play reading of (2.24) ------------------------------------------------------------

// r_cam = 0.5, k3 = 0.7: the gap grows by 0.15° per degree of engaged angle, 1° at zero bend.
KnobParams playKnob() {
  KnobParams p = steeroCathKnob();
  p.hysteresis = KnobHysteresis::Play;
  p.cam_ratio = 0.5;
  p.min_backlash_deg = 1.0;
  return p;
}

TEST(DeflectionMapPlay, AReversalCrossesAGapOfMinPlusRcamTimesOneMinusK3TimesTheBend) {
  DeflectionMap m(playKnob(), 0.0, MotionDirection::Positive);
  m.update(30.0);
  const double u = m.engagedKnobDeg();
  EXPECT_NEAR(u + 0.5 * (1.0 + 0.15 * u), 30.0, 1e-12);  // the knob pushes the band's lower edge
  // Backwards the engaged angle stays put until the knob reaches the band's upper edge.
  const double expected_gap = 1.0 + 0.5 * (1.0 - 0.7) * u;
  const double starts = knobWhereDeflectionStartsMoving(m, 0.0, 0.001);
  EXPECT_NEAR(30.0 - starts, expected_gap, 0.002);
}

TEST(DeflectionMapPlay, SlackDoesNotAccumulateOverReversals) {
  // The same knob angle reached the same way gives the same bend, whatever small reversals came
  // between: the band is a function of the bend, not of the history (unlike the reversal lines
  // of (2.21), whose offsets are measured from Θ_0 and carry over).
  DeflectionMap m(playKnob(), 14.0, MotionDirection::Positive);
  const double first = m.deflectionDeg();
  for (double x : {10.0, 12.0, 8.0, -12.0, -9.0, -13.0, 0.0, 11.0, 9.0}) m.update(x);
  m.update(14.0);
  EXPECT_NEAR(m.deflectionDeg(), first, 1e-12);
  DeflectionMap lines(steeroCathKnob(), 14.0, MotionDirection::Positive);
  const double lines_first = lines.deflectionDeg();
  for (double x : {10.0, 12.0, 8.0, -12.0, -9.0, -13.0, 0.0, 11.0, 9.0}) lines.update(x);
  lines.update(14.0);
  EXPECT_GT(std::abs(lines.deflectionDeg() - lines_first), 1.0) << "the reversal-line model is expected to drift here";
}

TEST(DeflectionMapPlay, InverseThenForwardReachesTheRequestedDeflection) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> defl(-75.0, 75.0);
  DeflectionMap m(playKnob(), 0.0, MotionDirection::Positive);
  for (int i = 0; i < 200; ++i) {
    const double want = defl(rng);
    const double theta3 = kPi / 2.0 - want * kDeg;
    m.update(m.knobForTheta3(theta3));
    EXPECT_NEAR(deflectionDegOf(m.theta3Rad()), want, 1e-9) << "step " << i;
  }
  // Straight: the knob stops inside the dead zone, at its edge nearest the bend.
  m.update(30.0);
  m.update(m.knobForTheta3(kPi / 2.0));
  EXPECT_DOUBLE_EQ(m.theta3Rad(), kPi / 2.0);
  EXPECT_NEAR(m.engagedKnobDeg(), 10.0, 1e-12);
}

TEST(DeflectionMapPlay, StartsOnTheBandEdgeItsDirectionPushed) {
  const DeflectionMap up(playKnob(), 20.0, MotionDirection::Positive);
  const DeflectionMap down(playKnob(), 20.0, MotionDirection::Negative);
  EXPECT_LT(up.engagedKnobDeg(), 20.0);
  EXPECT_GT(down.engagedKnobDeg(), 20.0);
  EXPECT_NEAR(down.engagedKnobDeg() - up.engagedKnobDeg(), 1.0 + 0.15 * 0.5 * (up.engagedKnobDeg() + down.engagedKnobDeg()), 1e-9);
}

TEST(DeflectionMapPlay, NegativeOrRunawayGapsAreRejected) {
  KnobParams p = playKnob();
  p.cam_ratio = -0.1;
  EXPECT_THROW(DeflectionMap(p, 0.0, MotionDirection::Positive), std::invalid_argument);
  p = playKnob();
  p.min_backlash_deg = -1.0;
  EXPECT_THROW(DeflectionMap(p, 0.0, MotionDirection::Positive), std::invalid_argument);
  p = playKnob();
  p.cam_ratio = 7.0;  // r_cam(1 − k3)/2 = 1.05: the band would outrun the knob
  EXPECT_THROW(DeflectionMap(p, 0.0, MotionDirection::Positive), std::invalid_argument);
  p = playKnob();
  p.cam_ratio = NAN;
  EXPECT_THROW(DeflectionMap(p, 0.0, MotionDirection::Positive), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------

LinearPlayParams twistParams() { return {0.85, -6.0, 6.0}; }  // k2, B2 per direction (deg)

TEST(LinearPlayMap, FollowsEachDirectionsLineOf225) {
  const LinearPlayParams p = twistParams();
  LinearPlayMap m(p, 0.0, MotionDirection::Positive);
  EXPECT_DOUBLE_EQ(m.output(), -6.0);
  m.update(100.0);
  EXPECT_DOUBLE_EQ(m.output(), 0.85 * 100.0 - 6.0);
  m.update(50.0);  // reverse: the play is 12°/0.85 = 14.1° of handle, then the backward line
  EXPECT_DOUBLE_EQ(m.output(), 0.85 * 50.0 + 6.0);
}

TEST(LinearPlayMap, ReversalPlayEqualsInterceptDifferenceOverSlope) {
  const LinearPlayParams p = twistParams();
  LinearPlayMap m(p, 0.0, MotionDirection::Positive);
  m.update(100.0);
  const double held = m.output();
  m.update(100.0 - p.backlashHandleUnits() + 1e-9);
  EXPECT_DOUBLE_EQ(m.output(), held);
  m.update(100.0 - p.backlashHandleUnits() - 1.0);
  EXPECT_NEAR(m.output(), held - 0.85, 1e-9);
  EXPECT_NEAR(p.backlashHandleUnits(), 12.0 / 0.85, 1e-12);
}

TEST(LinearPlayMap, InverseThenForwardReachesTheRequestedOutput) {
  std::mt19937 rng(3);
  for (int trial = 0; trial < 1000; ++trial) {
    LinearPlayMap m(twistParams(), 0.0, MotionDirection::Positive);
    for (int k = 0; k < 5; ++k) m.update(uniform(rng, -540.0, 540.0));
    const double want = uniform(rng, -400.0, 400.0);
    LinearPlayMap probe = m;
    probe.update(m.inputFor(want));
    ASSERT_NEAR(probe.output(), want, 1e-9) << "trial " << trial;
  }
}

TEST(LinearPlayParams, ALeadingPlayIsRejected) {
  EXPECT_THROW(LinearPlayMap(LinearPlayParams{0.8, 3.0, 1.0}, 0.0, MotionDirection::Positive), std::invalid_argument);
  EXPECT_THROW(LinearPlayMap(LinearPlayParams{0.0, 0.0, 1.0}, 0.0, MotionDirection::Positive), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------

ActuationParams thesisActuation() {
  ActuationParams a;
  a.translation = {0.7, -1.5, 1.5};  // k1 < 1: d_handle ≥ d1 (§3.7)
  a.twist = twistParams();
  a.knob = steeroCathKnob();
  return a;
}

TEST(HandleActuation, HandleForThenUpdateReachesTheDesiredShaftJoints) {
  HandleActuation act(thesisActuation(), {0.0, 0.0, 0.0}, MotionDirection::Positive);
  act.update({20.0, 90.0, 35.0});
  act.update({12.0, 60.0, 28.0});
  const model::ShaftJoints desired{10.0, 40.0 * kDeg, kPi / 2.0 - 50.0 * kDeg};
  const model::HandlePosition h = act.handleFor(desired);
  const model::ShaftJoints got = act.update(h);
  EXPECT_NEAR(got.d1_mm, desired.d1_mm, 1e-9);
  EXPECT_NEAR(got.theta2_rad, desired.theta2_rad, 1e-12);
  EXPECT_NEAR(got.theta3_rad, desired.theta3_rad, 1e-12);
}

TEST(HandleActuation, SmallShaftStepAcrossAReversalIncludesTheBacklash) {
  // The joint controller asks for a tiny decrease of θ2 right after increasing it: the handle
  // must first cross the whole play (12°/0.85) — the reason the inverse needs the state.
  HandleActuation act(thesisActuation(), {0.0, 0.0, 0.0}, MotionDirection::Positive);
  act.update({0.0, 100.0, 0.0});
  model::ShaftJoints desired = act.shaft();
  desired.theta2_rad -= 0.5 * kDeg;
  const model::HandlePosition h = act.handleFor(desired);
  EXPECT_NEAR(100.0 - h.twist_deg, (12.0 + 0.5) / 0.85, 1e-9);
}

}  // namespace
}  // namespace cathnav::control
