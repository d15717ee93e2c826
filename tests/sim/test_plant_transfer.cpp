// Handle → distal shaft transfer (§2.4.3, §4.2, §6.1.2): rate-independent hysteresis per axis.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "cathnav/sim/plant_transfer.hpp"
#include "sim/plant_test_support.hpp"

namespace cathnav::sim {
namespace {

TEST(PlayOperator, WhenInputReverses_OutputHoldsUntilTheDeadBandIsCrossed) {
  PlayOperator play(2.0, 0.0);
  EXPECT_DOUBLE_EQ(play.step(10.0), 8.0);
  EXPECT_DOUBLE_EQ(play.step(7.0), 8.0);  // inside the 4-wide band: no motion
  EXPECT_DOUBLE_EQ(play.step(6.0), 8.0);  // at the far edge
  EXPECT_DOUBLE_EQ(play.step(5.0), 7.0);  // dragged along from above
}

TEST(PlayOperator, WithGrowth_TheDeadBandWidensWithTheOutput) {
  PlayOperator play(0.5, 0.1);
  play.step(40.0);
  const double y = play.output();
  EXPECT_NEAR(y, 39.5 / 1.1, 1e-12);
  // Moving back, the output holds until x = y − h(y) = y − 0.5 − 0.1·y.
  const double release = y - 0.5 - 0.1 * y;
  EXPECT_DOUBLE_EQ(play.step(release + 1e-9), y);
  EXPECT_LT(play.step(release - 1.0), y);
}

TEST(PlayOperator, IsRateIndependent_FineAndCoarseSamplingOfTheSamePathAgree) {
  const std::vector<double> extrema{0.0, 30.0, 12.0, 41.0, -25.0, -3.0, -40.0, 5.0};
  PlayOperator coarse(1.5, 0.05), fine(1.5, 0.05);
  for (std::size_t i = 1; i < extrema.size(); ++i) {
    coarse.step(extrema[i]);
    for (int k = 1; k <= 1000; ++k) fine.step(extrema[i - 1] + (extrema[i] - extrema[i - 1]) * k / 1000.0);
    EXPECT_NEAR(coarse.output(), fine.output(), 1e-9) << "after extremum " << i;
  }
}

TEST(PlayOperator, RejectsGrowthOfOneOrMore) { EXPECT_THROW(PlayOperator(1.0, 1.0), std::invalid_argument); }

class KnobTransferTest : public ::testing::Test {
 protected:
  KnobTransferParams p = testing::defaultPlantParams().knob;
};

TEST_F(KnobTransferTest, FromRest_TheDeadZoneMeasuresAboutTenDegrees) {
  KnobTransfer knob(p);
  double onset = -1.0;
  for (int i = 0; i <= 450; ++i) {
    const double k = 0.1 * i;
    if (knob.step(k) > 0.5) {
      onset = k;
      break;
    }
  }
  // θ0 ≈ 10° (§4.2) plus half the zero-deflection backlash and the 0.5° detection threshold.
  EXPECT_GT(onset, 10.0);
  EXPECT_LT(onset, 11.5);
}

TEST_F(KnobTransferTest, FullKnobGivesAboutNinetyDegreesOfDeflection) {
  KnobTransfer knob(p);
  EXPECT_NEAR(knob.step(45.0), 90.0, 8.0);             // a 180° turn of the tip at the stop
  EXPECT_NEAR(knob.step(-45.0), -90.0, 8.0);           // bidirectional and symmetric
  EXPECT_DOUBLE_EQ(knob.step(60.0), knob.step(45.0));  // the knob's mechanical stop
}

TEST_F(KnobTransferTest, HysteresisLoop_KnobDownGivesMoreDeflectionThanKnobUp) {
  KnobTransfer knob(p);
  std::vector<double> up, down;
  for (int k = 0; k <= 40; ++k) up.push_back(knob.step(k));
  for (int k = 40; k >= 0; --k) down.push_back(knob.step(k));
  // At 25° of knob the returning deflection lags by the reversal backlash (2.24).
  EXPECT_GT(down[40 - 25] - up[25], 5.0);
  double loop_area = 0.0;
  for (int k = 0; k <= 40; ++k) loop_area += down[static_cast<std::size_t>(40 - k)] - up[static_cast<std::size_t>(k)];
  EXPECT_GT(loop_area, 100.0);           // deg·deg; a loop, not a single curve
  EXPECT_NEAR(down.back(), 0.0, 1e-12);  // back in the dead zone at rest
}

TEST_F(KnobTransferTest, ReversalBacklashGrowsWithTheAngleReversed) {
  // (2.24): the knob must turn back by r_cam(1 − k3)Θ (plus the zero-deflection band) first.
  auto deadBandAfterReversalAt = [&](double reversal_deg) {
    KnobTransfer knob(p);
    for (int i = 0; i <= 100; ++i) knob.step(reversal_deg * i / 100.0);
    const double held = knob.deflection_deg();
    double k = reversal_deg;
    while (k > -45.0 && std::abs(knob.step(k) - held) < 1e-9) k -= 0.01;
    return reversal_deg - k;
  };
  const double small = deadBandAfterReversalAt(15.0);
  const double large = deadBandAfterReversalAt(40.0);
  const double growth = p.cam_ratio * (1.0 - p.k3);  // gap per degree reversed
  EXPECT_NEAR(large - small, growth * 25.0, 0.6);
  EXPECT_GT(small, p.min_backlash_deg);
}

TEST_F(KnobTransferTest, LineFitsAboveTheDeadZoneHaveAboutOneDegreeRmse) {
  // §4.2 fits a line per direction for knob > 10°: RMSE 1.25° forward, 0.80° backward.
  KnobTransfer knob(p);
  std::vector<double> x, y;
  for (int k = 0; k <= 40; ++k) {
    const double d = knob.step(k);
    if (k > 12) {
      x.push_back(k);
      y.push_back(d);
    }
  }
  const double n = static_cast<double>(x.size());
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    sx += x[i];
    sy += y[i];
    sxx += x[i] * x[i];
    sxy += x[i] * y[i];
  }
  const double slope = (n * sxy - sx * sy) / (n * sxx - sx * sx);
  const double icpt = (sy - slope * sx) / n;
  double sse = 0;
  for (std::size_t i = 0; i < x.size(); ++i) sse += std::pow(y[i] - (slope * x[i] + icpt), 2);
  const double rmse = std::sqrt(sse / n);
  EXPECT_GT(rmse, 0.2);
  EXPECT_LT(rmse, 2.0);
  EXPECT_GT(slope, 2.0);  // degrees of deflection per knob degree
  EXPECT_LT(slope, 3.0);
}

class TwistTransferTest : public ::testing::Test {
 protected:
  /// The (2.25) element alone; the stick-slip after it has its own tests below.
  TwistTransferParams p = [] {
    TwistTransferParams t = testing::defaultPlantParams().twist;
    t.stick_slip_deg = 0.0;
    return t;
  }();

  double deadBandAfterReversalAt(double reversal_deg) const {
    TwistTransfer twist(p);
    for (int i = 0; i <= 200; ++i) twist.step(reversal_deg * i / 200.0);
    const double held = twist.theta2_deg();
    double t = reversal_deg;
    while (t > -540.0 && std::abs(twist.step(t) - held) < 1e-9) t -= 0.01;
    return reversal_deg - t;
  }
};

TEST_F(TwistTransferTest, ShaftTwistsLessThanTheHandle) {
  TwistTransfer twist(p);
  twist.step(20.0);
  const double a = twist.theta2_deg();
  twist.step(200.0);
  const double slope = (twist.theta2_deg() - a) / 180.0;
  EXPECT_GT(slope, 0.5 * p.k2);
  EXPECT_LT(slope, p.k2 + 1e-12);  // k2 < 1, and wind-up lowers it further when winding
}

TEST_F(TwistTransferTest, OnReversal_TheShaftHoldsForTheBacklash) {
  const double band = deadBandAfterReversalAt(30.0);
  EXPECT_GT(band, p.backlash_deg);  // the base band plus a little wind-up
  EXPECT_LT(band, p.backlash_deg + 2.0);
}

TEST_F(TwistTransferTest, WindUp_TheBacklashGrowsWithTheTwistWoundIn) {
  const double small = deadBandAfterReversalAt(30.0);
  const double large = deadBandAfterReversalAt(360.0);
  // Half-band h(y) = B/2 + w·|y|, y ≈ k2-free handle angle: the full band grows by 2·w·Δy.
  EXPECT_GT(large - small, 4.0);
  EXPECT_NEAR(large - small, 2.0 * p.windup_per_deg * (360.0 - 30.0) / (1.0 + p.windup_per_deg), 1.0);
}

TEST_F(TwistTransferTest, NeverTurnsTheShaftMoreThanTheHandle) {
  TwistTransfer twist(p);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> step(-40.0, 40.0);
  double handle = 0.0;
  double prev = twist.step(handle);
  for (int i = 0; i < 5000; ++i) {
    const double next = std::clamp(handle + step(rng), -540.0, 540.0);
    const double now = twist.step(next);
    EXPECT_LE(std::abs(now - prev), std::abs(next - handle) + 1e-9);  // §3.7
    handle = next;
    prev = now;
  }
}

// ---- twist stick-slip ---------------------------------------------------------------------

class TwistStickSlip : public ::testing::Test {
 protected:
  TwistTransferParams p = testing::defaultPlantParams().twist;
  void SetUp() override { ASSERT_GT(p.stick_slip_deg, 0.0) << "the shipped plant has shaft stick-slip"; }
};

TEST_F(TwistStickSlip, TheShaftLagsTheTorqueFreeAngleByAtMostItsHeight_AndCatchesUpInSlips) {
  TwistTransfer twist(p);
  twist.step(0.0);
  double prev = twist.theta2_deg();
  int slips = 0;
  double min_lag = 1e9, max_lag = -1e9;
  for (int i = 1; i <= 8000; ++i) {  // 0 → 400° of handle in 0.05° steps
    const double now = twist.step(0.05 * i);
    const double lag = twist.torqueFreeTheta2_deg() - now;
    if (twist.torqueFreeTheta2_deg() > p.offset_deg + 1.0) {  // past the reversal play
      min_lag = std::min(min_lag, lag);
      max_lag = std::max(max_lag, lag);
    }
    EXPECT_GE(now, prev - 1e-12);  // a forward move never turns the shaft back
    if (now - prev > 0.5 * p.stick_slip_deg * p.stick_slip_period_deg / (p.stick_slip_period_deg + p.stick_slip_deg)) ++slips;
    prev = now;
  }
  EXPECT_GE(min_lag, -1e-9);
  EXPECT_LE(max_lag, p.stick_slip_deg + 1e-9);
  EXPECT_GT(max_lag - min_lag, 0.9 * p.stick_slip_deg * p.stick_slip_period_deg / (p.stick_slip_period_deg + p.stick_slip_deg));
  // One slip per cell of the texture the shaft crosses.
  const double cells = (twist.theta2_deg() - p.offset_deg) / p.stick_slip_period_deg;
  EXPECT_NEAR(slips, cells, 2.0);
}

TEST_F(TwistStickSlip, DoesNotDependOnHowFinelyAMoveIsSampled) {
  // The element is rate independent like the others: one step to the target or 1000 small ones
  // leave the shaft at the same angle, whatever the history.
  TwistTransfer coarse(p), fine(p);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> target(-540.0, 540.0);
  double handle = 0.0;
  for (int leg = 0; leg < 60; ++leg) {
    const double next = target(rng);
    coarse.step(next);
    for (int i = 1; i <= 1000; ++i) fine.step(handle + (next - handle) * i / 1000.0);
    ASSERT_NEAR(coarse.theta2_deg(), fine.theta2_deg(), 1e-9) << "leg " << leg;
    handle = next;
  }
}

TEST_F(TwistStickSlip, TheTorqueFreeAngleStillNeverTurnsMoreThanTheHandle_AndTheShaftStaysWithinTheBand) {
  // §3.7 holds for (2.25); the shaft itself can slip by more than a small handle step (the
  // torsion stored while it stuck), but never leaves the stick band around the torque-free angle.
  TwistTransfer twist(p);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> step(-40.0, 40.0);
  double handle = 0.0;
  twist.step(handle);
  double prev_free = twist.torqueFreeTheta2_deg();
  for (int i = 0; i < 5000; ++i) {
    const double next = std::clamp(handle + step(rng), -540.0, 540.0);
    twist.step(next);
    EXPECT_LE(std::abs(twist.torqueFreeTheta2_deg() - prev_free), std::abs(next - handle) + 1e-9);
    EXPECT_LE(std::abs(twist.theta2_deg() - twist.torqueFreeTheta2_deg()), p.stick_slip_deg + 1e-9);
    handle = next;
    prev_free = twist.torqueFreeTheta2_deg();
  }
}

TEST_F(TwistStickSlip, AReversalHoldsTheShaftForTheStickBandAsWellAsTheBacklash) {
  TwistTransferParams without = p;
  without.stick_slip_deg = 0.0;
  auto band = [](const TwistTransferParams& q) {
    TwistTransfer twist(q);
    for (int i = 0; i <= 600; ++i) twist.step(60.0 * i / 600.0);
    const double held = twist.theta2_deg();
    double t = 60.0;
    while (t > -540.0 && std::abs(twist.step(t) - held) < 1e-9) t -= 0.01;
    return 60.0 - t;
  };
  // The torque-free angle has to cross the band (at most the height) at slope ≈ k2.
  const double extra = band(p) - band(without);
  EXPECT_GT(extra, 0.0);
  EXPECT_LE(extra, p.stick_slip_deg / (p.k2 / (1.0 + p.windup_per_deg)) + 0.05);
}

TEST_F(TwistStickSlip, ANonFiniteHandleAnglePassesThroughInsteadOfHanging) {
  TwistTransfer twist(p);
  twist.step(30.0);
  EXPECT_FALSE(std::isfinite(twist.step(std::numeric_limits<double>::infinity())));
  EXPECT_FALSE(std::isfinite(twist.step(std::numeric_limits<double>::quiet_NaN())));
}

TEST(TwistTransferParams, ANegativeStickSlipOrAZeroPeriodIsRefused) {
  TwistTransferParams p = testing::defaultPlantParams().twist;
  p.stick_slip_deg = -0.1;
  EXPECT_THROW(TwistTransfer{p}, std::invalid_argument);
  p.stick_slip_deg = 1.0;
  p.stick_slip_period_deg = 0.0;
  EXPECT_THROW(TwistTransfer{p}, std::invalid_argument);
}

TEST(TranslationTransfer, DistalShaftNeverMovesMoreThanTheHandle) {
  const TranslationTransferParams p = testing::defaultPlantParams().translation;
  TranslationTransfer tr(p);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> step(-5.0, 5.0);
  double travel = p.zero_travel_mm;
  double prev = tr.step(travel);
  for (int i = 0; i < 5000; ++i) {
    const double next = std::clamp(travel + step(rng), 0.0, 254.0);
    const double now = tr.step(next);
    EXPECT_LE(std::abs(now - prev), p.k1 * std::abs(next - travel) + 1e-9);  // d_handle ≥ d1 (§3.7)
    travel = next;
    prev = now;
  }
}

TEST(TranslationTransfer, ReversalBacklashThenSlopeK1) {
  const TranslationTransferParams p = testing::defaultPlantParams().translation;
  TranslationTransfer tr(p);
  tr.step(p.zero_travel_mm + 20.0);
  const double d = tr.d1_mm();
  EXPECT_DOUBLE_EQ(tr.step(p.zero_travel_mm + 20.0 - 0.99 * p.backlash_mm), d);
  tr.step(p.zero_travel_mm + 20.0 - p.backlash_mm - 10.0);
  EXPECT_NEAR(d - tr.d1_mm(), 10.0 * p.k1, 1e-9);
}

TEST(HandleToShaftTransfer, PlacedByHandEqualsMovedMonotonicallyFromZero) {
  const PlantParams pp = testing::defaultPlantParams();
  HandleToShaftTransfer placed(pp.knob, pp.twist, pp.translation);
  HandleToShaftTransfer moved(pp.knob, pp.twist, pp.translation);
  const model::HandlePosition target{140.0, -75.0, 22.0};
  placed.placeAt(target);
  moved.placeAt({pp.translation.zero_travel_mm, 0.0, 0.0});
  for (int i = 1; i <= 50; ++i) {
    const double f = i / 50.0;
    moved.step({pp.translation.zero_travel_mm + f * (target.travel_mm - pp.translation.zero_travel_mm),
                f * target.twist_deg, f * target.knob_deg});
  }
  EXPECT_NEAR(placed.joints().d1_mm, moved.joints().d1_mm, 1e-9);
  EXPECT_NEAR(placed.joints().theta2_rad, moved.joints().theta2_rad, 1e-9);
  EXPECT_NEAR(placed.joints().theta3_rad, moved.joints().theta3_rad, 1e-9);
  // θ3 = π/2 − θ (2.22): positive knob deflects, θ3 below π/2.
  EXPECT_LT(placed.joints().theta3_rad, 1.5707963267948966);
}

}  // namespace
}  // namespace cathnav::sim
