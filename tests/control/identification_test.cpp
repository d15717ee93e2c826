// Online identification of the actuation maps (§2.4.3) on synthetic data with known parameters.
// Tolerances: about 2× the worst error seen over 20 noise seeds of the same scenarios (the
// figures are in docs/control-core.md); the seeds used here are fixed.
#include "cathnav/control/identification.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "cathnav/model/kinematics.hpp"
#include "control/control_test_support.hpp"

namespace cathnav::control {
namespace {

using namespace cathnav::control::testing;

// Handle positions at constant speed between random reversal points in [lo, hi], each stroke
// at least min_stroke long: what a navigation session does to each axis.
std::vector<double> strokes(std::mt19937& rng, double lo, double hi, double min_stroke, double speed, int reversals,
                            double x0) {
  std::vector<double> xs;
  double x = x0;
  for (int k = 0; k < reversals; ++k) {
    double target;
    do {
      target = uniform(rng, lo, hi);
    } while (std::abs(target - x) < min_stroke);
    const int n = static_cast<int>(std::ceil(std::abs(target - x) / speed));
    for (int i = 1; i <= n; ++i) xs.push_back(x + (target - x) * i / n);
    x = target;
  }
  return xs;
}

RlsParams staticRls(double p0) { return {1.0, p0, 1e7}; }

TEST(RecursiveLeastSquares, RecoversANoiseFreeLineExactly) {
  RecursiveLeastSquares<2> rls(staticRls(1e6), Eigen::Vector2d::Zero());
  for (int i = 0; i < 50; ++i) {
    const double x = 0.3 * i - 4.0;
    rls.update(Eigen::Vector2d(x, 1.0), 0.85 * x - 6.0);
  }
  EXPECT_NEAR(rls.estimate()(0), 0.85, 1e-6);
  EXPECT_NEAR(rls.estimate()(1), -6.0, 1e-5);
  EXPECT_EQ(rls.samples(), 50);
}

TEST(RecursiveLeastSquares, ForgettingTracksAParameterStep) {
  RecursiveLeastSquares<2> rls({0.98, 1e3, 1e6}, Eigen::Vector2d::Zero());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.1);
  for (int i = 0; i < 2000; ++i) {
    const double x = uniform(rng, -50.0, 50.0);
    const double slope = i < 1000 ? 0.85 : 0.6;  // friction changes mid-procedure
    rls.update(Eigen::Vector2d(x, 1.0), slope * x + 2.0 + noise(rng));
    if (i == 999) {
      EXPECT_NEAR(rls.estimate()(0), 0.85, 0.003);
    }
  }
  // Memory 1/(1 − 0.98) = 50 samples: 1000 samples after the step the old value is gone.
  EXPECT_NEAR(rls.estimate()(0), 0.6, 0.003);
  EXPECT_NEAR(rls.estimate()(1), 2.0, 0.1);
}

TEST(RecursiveLeastSquares, CovarianceDoesNotWindUpWithoutExcitation) {
  const RlsParams p{0.95, 10.0, 1e3};
  RecursiveLeastSquares<2> rls(p, Eigen::Vector2d(1.0, 0.0));
  for (int i = 0; i < 5000; ++i) rls.update(Eigen::Vector2d(3.0, 1.0), 3.0);  // one point only
  EXPECT_LE(rls.covariance().trace(), p.max_covariance_trace * (1.0 + 1e-12));
  EXPECT_TRUE(rls.estimate().allFinite());
  EXPECT_NEAR(rls.estimate().dot(Eigen::Vector2d(3.0, 1.0)), 3.0, 1e-9);  // still fits the data
}

TEST(RecursiveLeastSquares, NonFiniteSamplesAreIgnored) {
  RecursiveLeastSquares<2> rls(staticRls(1e3), Eigen::Vector2d(1.0, 2.0));
  EXPECT_TRUE(std::isnan(rls.update(Eigen::Vector2d(NAN, 1.0), 1.0)));
  EXPECT_EQ(rls.samples(), 0);
  EXPECT_EQ(rls.estimate(), Eigen::Vector2d(1.0, 2.0));
}

TEST(RlsParams, ForgettingFactorOutsideTheUnitIntervalIsRejected) {
  EXPECT_THROW(RecursiveLeastSquares<2>({1.2, 1.0, 10.0}, Eigen::Vector2d::Zero()), std::invalid_argument);
  EXPECT_THROW(RecursiveLeastSquares<2>({0.9, 1.0, 1.0}, Eigen::Vector2d::Zero()), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------

TEST(LinearPlayIdentifier, RecoversTwistSlopeAndPerDirectionBacklash_225) {
  const LinearPlayParams truth{0.85, -6.0, 6.0};  // k2; B2 forward/backward (deg)
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.5);  // §4.2 twist fit RMSE 0.37–0.74°
  LinearPlayMap plant(truth, 0.0, MotionDirection::Positive);
  const IdentificationParams ip{staticRls(1e3), 0.1, 3.0};
  LinearPlayIdentifier id(ip, {1.0, 0.0, 0.0}, 0.0, MotionDirection::Positive);
  for (double x : strokes(rng, -300.0, 300.0, 40.0, 0.5, 30, 0.0)) {
    plant.update(x);
    id.addSample(x, plant.output() + noise(rng));
  }
  const LinearPlayParams e = id.estimate();
  EXPECT_NEAR(e.slope, 0.85, 0.002);
  EXPECT_NEAR(e.intercept_forward, -6.0, 0.1);
  EXPECT_NEAR(e.intercept_backward, 6.0, 0.1);
  EXPECT_NEAR(e.backlashHandleUnits(), 12.0 / 0.85, 0.2);
  EXPECT_GT(id.forward().samples, 1000);
  EXPECT_GT(id.backward().samples, 1000);
}

TEST(LinearPlayIdentifier, RecoversTranslationGainAndBacklash_226) {
  const LinearPlayParams truth{0.7, -1.5, 1.5};  // k1 (mm/mm); B1 (mm)
  std::mt19937 rng(2);
  std::normal_distribution<double> noise(0.0, 0.4);  // Aurora 0.4 mm
  LinearPlayMap plant(truth, 0.0, MotionDirection::Positive);
  const IdentificationParams ip{staticRls(1e3), 0.05, 2.4};
  LinearPlayIdentifier id(ip, {1.0, 0.0, 0.0}, 0.0, MotionDirection::Positive);
  for (double x : strokes(rng, 0.0, 60.0, 8.0, 0.2, 30, 0.0)) {
    plant.update(x);
    id.addSample(x, plant.output() + noise(rng));
  }
  const LinearPlayParams e = id.estimate();
  EXPECT_NEAR(e.slope, 0.7, 0.005);
  EXPECT_NEAR(e.intercept_forward, -1.5, 0.2);
  EXPECT_NEAR(e.intercept_backward, 1.5, 0.2);
}

TEST(LinearPlayIdentifier, SamplesInsideThePlayAreNotFitted) {
  // Right after a reversal the shaft is held: feeding those points to the line fit would pull
  // the intercepts towards each other. Noise-free data must give the exact parameters.
  const LinearPlayParams truth{0.85, -6.0, 6.0};
  LinearPlayMap plant(truth, 0.0, MotionDirection::Positive);
  LinearPlayIdentifier id({staticRls(1e6), 0.1, 0.5}, {1.0, 0.0, 0.0}, 0.0, MotionDirection::Positive);
  std::mt19937 rng(9);
  for (double x : strokes(rng, -200.0, 200.0, 60.0, 1.0, 12, 0.0)) {
    plant.update(x);
    id.addSample(x, plant.output());
  }
  EXPECT_NEAR(id.forward().slope, 0.85, 1e-6);
  EXPECT_NEAR(id.backward().slope, 0.85, 1e-6);
  EXPECT_NEAR(id.forward().intercept, -6.0, 1e-4);
  EXPECT_NEAR(id.backward().intercept, 6.0, 1e-4);
}

TEST(LinearPlayIdentifier, TracksAFrictionChangeWithForgetting) {
  std::mt19937 rng(4);
  std::normal_distribution<double> noise(0.0, 0.5);
  LinearPlayMap plant({0.85, -6.0, 6.0}, 0.0, MotionDirection::Positive);
  LinearPlayIdentifier id({{0.995, 1e3, 1e7}, 0.1, 3.0}, {1.0, 0.0, 0.0}, 0.0, MotionDirection::Positive);
  const std::vector<double> xs = strokes(rng, -300.0, 300.0, 40.0, 0.5, 60, 0.0);
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (i == xs.size() / 2) plant.setParams({0.7, -9.0, 9.0});  // catheter now rubs in the IVC
    plant.update(xs[i]);
    id.addSample(xs[i], plant.output() + noise(rng));
  }
  const LinearPlayParams e = id.estimate();
  EXPECT_NEAR(e.slope, 0.7, 0.01);
  EXPECT_NEAR(e.intercept_forward, -9.0, 0.6);
  EXPECT_NEAR(e.intercept_backward, 9.0, 0.6);
}

// ---------------------------------------------------------------------------------------------

struct KnobRun {
  KnobParams estimate;
  int used;
};

KnobRun identifyKnob(const KnobParams& truth, unsigned seed, double noise_deg) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_deg);
  DeflectionMap plant(truth, 0.0, MotionDirection::Positive);
  KnobIdentifier id({staticRls(1e2), 0.1, 4.0}, {2.0, 5.0, 0.9}, 0.0, MotionDirection::Positive);
  int used = 0;
  for (double x : strokes(rng, -45.0, 45.0, 10.0, 0.25, 40, 0.0)) {
    plant.update(x);
    used += id.addSample(x, kPi / 2.0 - (plant.deflectionDeg() + noise(rng)) * kDeg);
  }
  return {id.estimate(), used};
}

TEST(KnobIdentifier, RecoversSlopeDeadZoneAndBacklashFactor_223_224) {
  const KnobParams truth{2.4, 10.0, 0.7};
  for (unsigned seed : {1u, 2u, 3u}) {
    const KnobRun r = identifyKnob(truth, seed, 0.8);  // §4.2 deflection fit RMSE 0.80–1.25°
    EXPECT_NEAR(r.estimate.slope, 2.4, 0.08) << "seed " << seed;
    EXPECT_NEAR(r.estimate.dead_zone_deg, 10.0, 0.4) << "seed " << seed;
    EXPECT_NEAR(r.estimate.backlash_factor_k3, 0.7, 0.005) << "seed " << seed;
    EXPECT_GT(r.used, 1000);
  }
}

TEST(KnobIdentifier, NoiseFreeDataGiveTheParametersToWithinTheWarmUpBias) {
  // Not exact: the first strokes are classified (engaged or in the play) by the replica while it
  // still runs on the initial guess, and without forgetting those few samples stay in the fit.
  const KnobRun r = identifyKnob({2.4, 10.0, 0.7}, 8, 0.0);
  EXPECT_NEAR(r.estimate.slope, 2.4, 1e-4);
  EXPECT_NEAR(r.estimate.dead_zone_deg, 10.0, 1e-3);
  EXPECT_NEAR(r.estimate.backlash_factor_k3, 0.7, 1e-5);
}

TEST(KnobIdentifier, BacklashFreeKnobIsRecognised) {
  const KnobRun r = identifyKnob({1.8, 6.0, 1.0}, 6, 0.5);
  EXPECT_NEAR(r.estimate.backlash_factor_k3, 1.0, 0.005);
  EXPECT_NEAR(r.estimate.slope, 1.8, 0.05);
  EXPECT_NEAR(r.estimate.dead_zone_deg, 6.0, 0.4);
}

TEST(KnobIdentifier, WithoutDataItReportsItsInitialGuess) {
  KnobIdentifier id({staticRls(1e2), 0.1, 4.0}, {2.0, 5.0, 0.9}, 0.0, MotionDirection::Positive);
  const KnobParams e = id.estimate();
  EXPECT_DOUBLE_EQ(e.slope, 2.0);
  EXPECT_NEAR(e.dead_zone_deg, 5.0, 1e-12);
  EXPECT_NEAR(e.backlash_factor_k3, 0.9, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// KnobPlayIdentifier: k3 and the zero-bend gap of the play model from look-to-look changes.

KnobParams playKnob(double k3, double gap0) {
  KnobParams p{2.7, 10.0, k3};
  p.hysteresis = KnobHysteresis::Play;
  p.cam_ratio = 0.5;
  p.min_backlash_deg = gap0;
  return p;
}

struct PlayRun {
  double k3;
  double gap0;
  int pairs;
};

// Point-to-point knob moves (3–20° strokes, reversing at random), one look after each: what the
// navigator feeds the identifier. The look reads the plant's deflection plus noise and a fixed
// offset (map and shaft never agree on the absolute bend); a fraction of looks is disturbed by
// `outlier_deg` (a tip pressed on the wall bends the shaft).
void driveStrokes(KnobPlayIdentifier& id, const KnobParams& truth, unsigned seed, double noise_deg,
                  double outlier_fraction, double outlier_deg, int moves) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_deg);
  DeflectionMap plant(truth, 14.0, MotionDirection::Positive);
  double x = 14.0;
  id.addLook(plant.deflectionDeg() + 4.0);
  for (int k = 0; k < moves; ++k) {
    double target;
    do {
      target = uniform(rng, -40.0, 40.0);
    } while (std::abs(target - x) < 3.0 || std::abs(target - x) > 20.0);
    x = target;
    plant.update(x);
    id.knobReached(x);
    const double disturbed = uniform(rng, 0.0, 1.0) < outlier_fraction ? outlier_deg : 0.0;
    id.addLook(plant.deflectionDeg() + 4.0 + noise(rng) + disturbed);
  }
}

PlayRun identifyPlay(const KnobParams& truth, unsigned seed, double noise_deg, double outlier_fraction,
                     double outlier_deg, int moves) {
  KnobPlayIdentifier id(playKnob(0.85, 0.0), 14.0, MotionDirection::Positive);
  driveStrokes(id, truth, seed, noise_deg, outlier_fraction, outlier_deg, moves);
  return {id.k3(), id.minBacklashDeg(), id.informativePairs()};
}

// The full play band at a bend of `engaged_deg` knob degrees, (2.24) with the zero-bend gap.
double gapAt(double k3, double gap0, double engaged_deg) { return gap0 + 0.5 * (1.0 - k3) * engaged_deg; }

// k3 and the zero-bend gap trade against each other along a ridge (over 20 noise seeds the
// estimates spread over k3 0.675–0.85 for a truth of 0.75); the band they give together is
// what the map uses, and that is what is checked: worst error over seeds 1–20 at 15° and 30°
// of knob, 0.62° clean and 0.75° with the disturbed looks; tolerances about twice that.
TEST(KnobPlayIdentifier, FindsTheInVivoPlayBandFromNoisyLooks_224) {
  for (unsigned seed : {1u, 2u, 3u}) {
    const PlayRun r = identifyPlay(playKnob(0.75, 1.0), seed, 1.0, 0.0, 0.0, 80);
    for (double u : {15.0, 30.0}) {
      EXPECT_NEAR(gapAt(r.k3, r.gap0, u), gapAt(0.75, 1.0, u), 1.2) << "seed " << seed << ", knob " << u;
    }
    EXPECT_EQ(r.pairs, 80);
  }
  // The nominal (bench) band is 2.5° narrower at 30°: outside the tolerance, so the test tells
  // an identifier that stays at its starting point from one that finds the truth.
  EXPECT_GT(std::abs(gapAt(0.85, 0.0, 30.0) - gapAt(0.75, 1.0, 30.0)), 2.0 * 1.2);
}

TEST(KnobPlayIdentifier, ATautWireIsRecognised) {
  const PlayRun r = identifyPlay(playKnob(1.0, 0.0), 4, 0.5, 0.0, 0.0, 60);
  EXPECT_NEAR(r.k3, 1.0, 1e-9);
  EXPECT_NEAR(r.gap0, 0.0, 1e-9);
}

TEST(KnobPlayIdentifier, LooksDisturbedByContactDoNotMoveTheEstimate) {
  // One look in five reads 6° off (the L1 score charges an outlier its size, not its square).
  for (unsigned seed : {5u, 6u}) {
    const PlayRun r = identifyPlay(playKnob(0.7, 1.5), seed, 1.0, 0.2, 6.0, 120);
    for (double u : {15.0, 30.0}) {
      EXPECT_NEAR(gapAt(r.k3, r.gap0, u), gapAt(0.7, 1.5, u), 1.5) << "seed " << seed << ", knob " << u;
    }
  }
}

TEST(KnobPlayIdentifier, GivesNoEstimateBeforeEnoughInformativePairs) {
  KnobPlayIdentifier id(playKnob(0.85, 0.0), 0.0, MotionDirection::Positive);
  DeflectionMap plant(playKnob(0.6, 1.0), 0.0, MotionDirection::Positive);
  id.addLook(plant.deflectionDeg());
  // Looks without knob motion in between tell the candidates nothing apart: not counted.
  for (int k = 0; k < 30; ++k) id.addLook(plant.deflectionDeg() + 0.1 * k);
  EXPECT_EQ(id.informativePairs(), 0);
  EXPECT_TRUE(std::isnan(id.k3()));
  double x = 0.0;
  for (int k = 0; k < 11; ++k) {
    x = (k % 2 == 0) ? 25.0 : 12.0;
    plant.update(x);
    id.knobReached(x);
    id.addLook(plant.deflectionDeg());
  }
  EXPECT_EQ(id.informativePairs(), 11);
  EXPECT_TRUE(std::isnan(id.k3()));  // min_pairs = 12
  plant.update(30.0);
  id.knobReached(30.0);
  id.addLook(plant.deflectionDeg());
  EXPECT_FALSE(std::isnan(id.k3()));
}

// Knob strokes across both sides of the dead zone, one noisy look after each, with the dead zone
// searched ±6° about the nominal 10° (as shipped). Returns the identified dead zone.
double identifyDeadZone(double true_dead_zone_deg, unsigned seed, double noise_deg, double outlier_fraction, int moves) {
  KnobParams truth = playKnob(0.75, 1.0);
  truth.dead_zone_deg = true_dead_zone_deg;
  KnobPlayIdentifier::Params params;
  params.dead_zone_offsets_deg = {-6, -5, -4, -3, -2, -1, 0, 1, 2, 3, 4, 5, 6};
  KnobPlayIdentifier id(playKnob(0.85, 0.0), 14.0, MotionDirection::Positive, params);
  driveStrokes(id, truth, seed, noise_deg, outlier_fraction, 6.0, moves);
  return id.deadZoneDeg();
}

TEST(KnobPlayIdentifier, FindsAKnobDeadZoneWiderOrNarrowerThanTheNominalOne_223) {
  // A θ0 5° off the nominal misplaces every bend by 2.7 × 5 = 13.5° of deflection near the
  // straight shaft; the changes across the dead zone's edges tell it.
  for (unsigned seed : {1u, 2u, 3u}) {
    EXPECT_NEAR(identifyDeadZone(15.0, seed, 1.0, 0.0, 80), 15.0, 1.0) << "seed " << seed;
    EXPECT_NEAR(identifyDeadZone(6.0, seed, 1.0, 0.0, 80), 6.0, 1.0) << "seed " << seed;
  }
}

TEST(KnobPlayIdentifier, KeepsTheNominalDeadZoneWithoutClearEvidence) {
  // The truth is the nominal 10°; with noise and disturbed looks a neighbouring θ0 may score a
  // little better by chance, but not by the margin a change needs (a θ0 that jumped would move
  // the handle by the jump).
  for (unsigned seed : {1u, 2u, 3u, 4u, 5u, 6u}) {
    EXPECT_EQ(identifyDeadZone(10.0, seed, 1.0, 0.2, 60), 10.0) << "seed " << seed;
  }
  KnobPlayIdentifier::Params no_margin;
  no_margin.dead_zone_offsets_deg = {-1.0, 0.0, 1.0};
  no_margin.dead_zone_margin_deg = 0.0;
  EXPECT_NO_THROW(KnobPlayIdentifier(playKnob(0.85, 0.0), 0.0, MotionDirection::Positive, no_margin));
}

TEST(KnobPlayIdentifier, RejectsAGridOutsideTheFactorsRangeAndTheReversalLineModel) {
  KnobPlayIdentifier::Params no_dead_zone;
  no_dead_zone.dead_zone_offsets_deg.clear();
  EXPECT_THROW(KnobPlayIdentifier(playKnob(0.85, 0.0), 0.0, MotionDirection::Positive, no_dead_zone), std::invalid_argument);
  KnobPlayIdentifier::Params below_zero;
  below_zero.dead_zone_offsets_deg = {-11.0, 0.0};  // nominal 10°: a dead zone of −1°
  EXPECT_THROW(KnobPlayIdentifier(playKnob(0.85, 0.0), 0.0, MotionDirection::Positive, below_zero), std::invalid_argument);
  KnobPlayIdentifier::Params bad;
  bad.k3_max = 1.2;
  EXPECT_THROW(KnobPlayIdentifier(playKnob(0.85, 0.0), 0.0, MotionDirection::Positive, bad), std::invalid_argument);
  KnobPlayIdentifier::Params no_gap;
  no_gap.min_backlash_deg.clear();
  EXPECT_THROW(KnobPlayIdentifier(playKnob(0.85, 0.0), 0.0, MotionDirection::Positive, no_gap), std::invalid_argument);
  KnobParams lines = playKnob(0.85, 0.0);
  lines.hysteresis = KnobHysteresis::ReversalLines;
  EXPECT_THROW(KnobPlayIdentifier(lines, 0.0, MotionDirection::Positive), std::invalid_argument);
}

// ---------------------------------------------------------------------------------------------
// BendingLengthIdentifier: L from the chord |O1O4| = L·sinc(φ) of (2.2).

TEST(BendingLengthIdentifier, FindsTheLengthFromChordsAtAnyBend_22) {
  std::mt19937 rng(7);
  std::normal_distribution<double> chord_noise(0.0, 0.3), angle_noise(0.0, 1.0 * kDeg);
  BendingLengthIdentifier id(50.0);
  for (int k = 0; k < 25; ++k) {
    const double theta3 = kPi / 2.0 - uniform(rng, -40.0, 40.0) * kDeg;  // deflection ±80°
    const double chord = model::chordLength(51.5, theta3) + chord_noise(rng);
    id.addLook(chord, theta3 + angle_noise(rng));
    if (k < 4) {
      EXPECT_TRUE(std::isnan(id.lengthMm())) << "estimate after " << k + 1 << " looks";
    }
  }
  EXPECT_NEAR(id.lengthMm(), 51.5, 0.3);
}

TEST(BendingLengthIdentifier, LooksBentByTheWallDoNotMoveTheMedian) {
  BendingLengthIdentifier id(50.0);
  // Two looks in five read the chord 4 mm short (a section pressed on the wall).
  for (int k = 0; k < 25; ++k) id.addLook(model::chordLength(51.0, kPi / 2.0 - 0.3) - (k % 5 < 2 ? 4.0 : 0.0), kPi / 2.0 - 0.3);
  EXPECT_NEAR(id.lengthMm(), 51.0, 1e-9);
}

TEST(BendingLengthIdentifier, StaysWithinItsBoundAndRejectsBadInput) {
  BendingLengthIdentifier id(50.0);
  for (int k = 0; k < 10; ++k) id.addLook(80.0, kPi / 2.0);  // a chord no 50-mm section has
  EXPECT_NEAR(id.lengthMm(), 55.0, 1e-9);                    // nominal + 10 %
  BendingLengthIdentifier empty(50.0);
  empty.addLook(std::numeric_limits<double>::quiet_NaN(), kPi / 2.0);
  empty.addLook(-3.0, kPi / 2.0);
  empty.addLook(50.0, std::numeric_limits<double>::infinity());
  EXPECT_EQ(empty.samples(), 0u);
  EXPECT_THROW(BendingLengthIdentifier(0.0), std::invalid_argument);
  EXPECT_THROW(BendingLengthIdentifier(50.0, {5, 6, 0.1}), std::invalid_argument);
}

// ---- LinearPlayHypotheses ----------------------------------------------------------------------

// Point-to-point travel moves as a navigation makes them: mostly small corrections (0.3–4 mm) in
// either direction, now and then a long one (an approach, an undo), one look after each. The
// look reads the plant's d1 plus noise and an offset that jumps with every task (the reference
// coil put on another landmark), the chain broken there as the navigator does.
struct TravelRun {
  const LinearPlayMap* best;
  int pairs;
};

void driveTravel(LinearPlayHypotheses& id, LinearPlayMap& plant, unsigned seed, double noise_mm, int moves,
                 bool break_at_tasks) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, noise_mm);
  double x = plant.input();
  double offset = 40.0;
  id.addLook(plant.output() + offset);
  for (int k = 0; k < moves; ++k) {
    if (k % 6 == 5) {  // a new task: the coil moves, the catheter is pulled back or pushed on
      offset = uniform(rng, 20.0, 60.0);
      if (break_at_tasks) id.breakChain();
    }
    const double step = k % 6 == 0 ? uniform(rng, 5.0, 15.0) : uniform(rng, 0.3, 4.0);
    x = std::clamp(x + (uniform(rng, 0.0, 1.0) < 0.5 ? -step : step), 100.0, 160.0);
    plant.update(x);
    id.handleReached(x);
    id.addLook(plant.output() + offset + noise(rng));
  }
}

LinearPlayParams travelParams(double k1, double backlash_mm) { return {k1, 0.0, k1 * backlash_mm}; }

// How far above its forward line a play map's output sits (0 … the band's width, shaft units).
double bandPosition(const LinearPlayMap& m) {
  return m.output() - (m.params().slope * m.input() + m.params().intercept_forward);
}

TEST(LinearPlayHypotheses, FindsTheInVivoTravelSlopeAndBacklashFromNoisyLooks_226) {
  // The bench's map (k1 0.95, B1 1 mm) against an in-vivo shaft (0.9, 2 mm); looks with the
  // 0.2 mm a heart cycle's mean of the coils leaves. Within one grid step of the truth.
  for (unsigned seed : {1u, 2u, 3u}) {
    LinearPlayHypotheses id(travelParams(0.95, 1.0), 127.0, MotionDirection::Positive, {});
    LinearPlayMap plant(travelParams(0.9, 2.0), 127.0, MotionDirection::Positive);
    driveTravel(id, plant, seed, 0.2, 60, true);
    ASSERT_NE(id.best(), nullptr);
    EXPECT_NEAR(id.best()->params().slope, 0.9, 0.026) << "seed " << seed;
    EXPECT_NEAR(id.best()->params().backlashHandleUnits(), 2.0, 0.26) << "seed " << seed;
    // The best replica was driven through the same handle positions: where it sits in its play
    // band is where the plant sits in its own, so the navigator can take it over as it is.
    EXPECT_NEAR(bandPosition(*id.best()), bandPosition(plant), 0.3) << "seed " << seed;
    EXPECT_EQ(id.best()->input(), plant.input());
  }
}

TEST(LinearPlayHypotheses, NoisyShortLooksStillRankTheTruthFirst) {
  // Quick looks (a fifth of a beat) carry the reference coil's sway: 0.8 mm of noise.
  LinearPlayHypotheses id(travelParams(0.95, 1.0), 127.0, MotionDirection::Positive, {});
  LinearPlayMap plant(travelParams(0.85, 2.5), 127.0, MotionDirection::Positive);
  driveTravel(id, plant, 7, 0.8, 200, true);
  ASSERT_NE(id.best(), nullptr);
  EXPECT_NEAR(id.best()->params().slope, 0.85, 0.051);
  EXPECT_NEAR(id.best()->params().backlashHandleUnits(), 2.5, 0.51);
}

TEST(LinearPlayHypotheses, AMovedReferenceCoilIsNotReadAsTravel) {
  // Without the breaks the coil's jumps (up to 40 mm) land in the pairs: those farther from
  // every candidate than max_pair_error are not scored, and the L1 score takes the few smaller
  // ones at their size, so the estimate is unchanged.
  LinearPlayHypotheses with_breaks(travelParams(0.95, 1.0), 127.0, MotionDirection::Positive, {});
  LinearPlayHypotheses without(travelParams(0.95, 1.0), 127.0, MotionDirection::Positive, {});
  LinearPlayMap a(travelParams(0.9, 2.0), 127.0, MotionDirection::Positive);
  LinearPlayMap b(travelParams(0.9, 2.0), 127.0, MotionDirection::Positive);
  driveTravel(with_breaks, a, 4, 0.2, 60, true);
  driveTravel(without, b, 4, 0.2, 60, false);
  ASSERT_NE(without.best(), nullptr);
  EXPECT_NEAR(without.best()->params().slope, 0.9, 0.026);
  EXPECT_NEAR(without.best()->params().backlashHandleUnits(), 2.0, 0.26);
  ASSERT_NE(with_breaks.best(), nullptr);
  EXPECT_EQ(without.best()->params().slope, with_breaks.best()->params().slope);
  EXPECT_EQ(without.best()->params().intercept_backward, with_breaks.best()->params().intercept_backward);
  // The same looks with no pair filter: the jumps' pairs are scored there.
  LinearPlayHypotheses::Params no_filter;
  no_filter.max_pair_error = 1e9;
  LinearPlayHypotheses unfiltered(travelParams(0.95, 1.0), 127.0, MotionDirection::Positive, no_filter);
  LinearPlayMap c(travelParams(0.9, 2.0), 127.0, MotionDirection::Positive);
  driveTravel(unfiltered, c, 4, 0.2, 60, false);
  EXPECT_LT(without.informativePairs(), unfiltered.informativePairs()) << "no jump was left out";
}

TEST(LinearPlayHypotheses, GivesNoEstimateBeforeEnoughInformativePairs) {
  LinearPlayHypotheses id(travelParams(0.95, 1.0), 127.0, MotionDirection::Positive, {});
  id.addLook(10.0);
  // Looks without travel between them tell the candidates nothing apart: not counted.
  for (int k = 0; k < 20; ++k) id.addLook(10.0 + 0.1 * k);
  EXPECT_EQ(id.informativePairs(), 0);
  EXPECT_EQ(id.best(), nullptr);
  // Nor is a handle that moved less than min_handle_change between looks.
  id.handleReached(127.2);
  id.addLook(10.2);
  EXPECT_EQ(id.informativePairs(), 0);
  double x = 127.2;
  for (int k = 0; k < 7; ++k) {
    x += 1.0;
    id.handleReached(x);
    id.addLook(10.0 + 0.9 * (x - 127.0));
  }
  EXPECT_EQ(id.informativePairs(), 7);
  EXPECT_EQ(id.best(), nullptr);  // min_pairs is 8
  id.handleReached(x + 1.0);
  id.addLook(10.0 + 0.9 * (x + 1.0 - 127.0));
  ASSERT_NE(id.best(), nullptr);
  EXPECT_NEAR(id.best()->params().slope, 0.9, 1e-9);
  id.addLook(std::numeric_limits<double>::quiet_NaN());  // ignored
  id.handleReached(std::numeric_limits<double>::infinity());
  EXPECT_EQ(id.informativePairs(), 8);
}

TEST(LinearPlayHypotheses, RejectsEmptyOrNonPositiveGrids) {
  const LinearPlayParams nominal = travelParams(0.95, 1.0);
  LinearPlayHypotheses::Params p;
  p.slope_min = 0.0;
  EXPECT_THROW(LinearPlayHypotheses(nominal, 0.0, MotionDirection::Positive, p), std::invalid_argument);
  p = {};
  p.slope_min = 1.1;  // above slope_max
  EXPECT_THROW(LinearPlayHypotheses(nominal, 0.0, MotionDirection::Positive, p), std::invalid_argument);
  p = {};
  p.backlash_step = 0.0;
  EXPECT_THROW(LinearPlayHypotheses(nominal, 0.0, MotionDirection::Positive, p), std::invalid_argument);
  p = {};
  p.backlash_min = -0.5;
  EXPECT_THROW(LinearPlayHypotheses(nominal, 0.0, MotionDirection::Positive, p), std::invalid_argument);
  p = {};
  p.min_pairs = 0;
  EXPECT_THROW(LinearPlayHypotheses(nominal, 0.0, MotionDirection::Positive, p), std::invalid_argument);
  p = {};
  p.max_pair_error = 0.0;
  EXPECT_THROW(LinearPlayHypotheses(nominal, 0.0, MotionDirection::Positive, p), std::invalid_argument);
  EXPECT_THROW(LinearPlayHypotheses({-1.0, 0.0, 0.0}, 0.0, MotionDirection::Positive, {}), std::invalid_argument);
  // 13 slopes (0.7 … 1.0) × 13 backlashes (0 … 3 mm).
  EXPECT_EQ(LinearPlayHypotheses(nominal, 0.0, MotionDirection::Positive, {}).candidates(), 13u * 13u);
}

}  // namespace
}  // namespace cathnav::control
