// The cascaded controller of fig 3.14 and the navigator's observer (frame F, windows, heart period).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cathnav/common/numbers.hpp"
#include "cathnav/control/cascaded_controller.hpp"
#include "cathnav/control/nav_observer.hpp"
#include "cathnav/model/kinematics.hpp"
#include "nav_test_support.hpp"

using namespace cathnav;
using namespace cathnav::control;

namespace {

CascadedGains gains(double kt, double kj, double ki) {
  CascadedGains g;
  g.task_gain = kt;
  g.joint_gain = kj;
  g.joint_integral_gain = ki;
  g.integral_limit = 0.1;
  g.dls = {50.0, 200.0, 1.0};
  return g;
}
}  // namespace

// ---- fig 3.14 -----------------------------------------------------------------------------------

TEST(CascadedController, TaskStepIsKTTimesTheDampedLeastSquaresStep) {
  const model::CatheterParams cat{50.0, 5.0, 1.17};
  const CascadedController c(cat, gains(0.5, 0.8, 0.0));
  const model::ShaftJoints q{0.0, 0.4, 0.9};
  const Eigen::Vector3d p_a = model::tipPosition(cat, q), p_d = p_a + Eigen::Vector3d(1.0, -2.0, 0.5);
  const DlsStep ref = dampedLeastSquaresStep(cat, q, p_d - p_a, gains(0.5, 0.8, 0.0).dls);
  const DlsStep s = c.taskStep(q, p_a, p_d);
  EXPECT_NEAR((s.delta_q - 0.5 * ref.delta_q).norm(), 0.0, 1e-12);
  // K_T = 1 and a small error: the linearised step lands within second order of the target.
  const CascadedController full(cat, gains(1.0, 1.0, 0.0));
  const Eigen::Vector3d dp(0.2, -0.1, 0.1);
  const Eigen::Vector3d dq = full.taskStep(q, p_a, p_a + dp).delta_q;
  EXPECT_LT((model::tipPosition(cat, model::ShaftJoints::fromVector(q.asVector() + dq)) - (p_a + dp)).norm(), 0.01);
}

TEST(CascadedController, JointStepIsProportionalWithoutIntegralGain) {
  CascadedController c({50.0, 5.0, 1.17}, gains(0.5, 0.8, 0.0));
  const Eigen::Vector3d u = c.jointStep(Eigen::Vector3d(1.0, 0.1, -0.2), Eigen::Vector3d(0.5, 0.0, 0.0));
  EXPECT_NEAR((u - 0.8 * Eigen::Vector3d(0.5, 0.1, -0.2)).norm(), 0.0, 1e-15);
  EXPECT_EQ(c.integral().norm(), 0.0);
}

TEST(CascadedController, IntegralTermAccumulatesAndIsClamped) {
  CascadedController c({50.0, 5.0, 1.17}, gains(0.5, 1.0, 0.5));
  const Eigen::Vector3d e(0.04, -0.04, 0.0);
  Eigen::Vector3d u;
  for (int k = 0; k < 2; ++k) u = c.jointStep(e, Eigen::Vector3d::Zero());
  EXPECT_NEAR((u - (e + 0.5 * 2.0 * e)).norm(), 0.0, 1e-15);
  for (int k = 0; k < 10; ++k) u = c.jointStep(e, Eigen::Vector3d::Zero());
  EXPECT_NEAR(c.integral().x(), 0.1, 1e-15);  // anti-windup at the limit
  EXPECT_NEAR(c.integral().y(), -0.1, 1e-15);
  c.resetIntegral();
  EXPECT_EQ(c.integral().norm(), 0.0);
}

TEST(CascadedController, LinearHandleGainsMapJointStepsToTheThreeAxes) {
  const ActuationParams a = navtest::nominalActuation();  // k1 = 1, k2 = 1, knob slope 2.5
  const model::HandlePosition h0{100.0, 10.0, 20.0};
  const auto h = CascadedController::handleTargetLinear(h0, a, Eigen::Vector3d(2.0, 5.0 * kDegToRad, -10.0 * kDegToRad));
  EXPECT_NEAR(h.travel_mm, 102.0, 1e-12);
  EXPECT_NEAR(h.twist_deg, 15.0, 1e-12);
  EXPECT_NEAR(h.knob_deg, 24.0, 1e-12);  // more deflection (θ3 down) = knob up, 10°/2.5
}

TEST(CascadedController, MapsCompensateTheKnobBacklashOnAReversal) {
  ActuationParams a = navtest::nominalActuation();
  a.knob.backlash_factor_k3 = 0.8;
  HandleActuation maps(a, {127.0, 0.0, 0.0}, MotionDirection::Positive);
  maps.update({127.0, 0.0, 30.0});  // a 30° stroke upward
  const double theta3 = maps.shaft().theta3_rad;
  // Ask for 5° less deflection: the knob must first take up (1 − k3)·30° = 6° of play.
  const auto h = CascadedController::handleTarget(maps, Eigen::Vector3d(0.0, 0.0, 5.0 * kDegToRad));
  EXPECT_NEAR(30.0 - h.knob_deg, 6.0 + 5.0 / 2.5, 1e-9);
  const auto linear = CascadedController::handleTargetLinear({127.0, 0.0, 30.0}, a, Eigen::Vector3d(0.0, 0.0, 5.0 * kDegToRad));
  EXPECT_NEAR(30.0 - linear.knob_deg, 2.0, 1e-12);
  HandleActuation check = maps;
  check.update(h);
  EXPECT_NEAR(check.shaft().theta3_rad, theta3 + 5.0 * kDegToRad, 1e-9);
}

TEST(CascadedController, RejectsGainsOutsideTheirRanges) {
  EXPECT_THROW(CascadedController({50.0, 5.0, 1.17}, gains(0.0, 1.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(CascadedController({50.0, 5.0, 1.17}, gains(1.0, 3.0, 0.0)), std::invalid_argument);
  EXPECT_THROW(CascadedController({50.0, 5.0, 1.17}, gains(1.0, 1.0, -1.0)), std::invalid_argument);
}

// ---- observer ------------------------------------------------------------------------------------

namespace {

// A frame whose base coil sits at the origin twisted by phi about its z, with the tip at the
// model position for (θ2 = phi + bend_angle) and an optional reference point.
TrackerFrame frameAt(double t, double phi, double theta3, const Eigen::Vector3d& ref, bool valid = true) {
  const model::CatheterParams cat{50.0, 5.0, 1.17};
  TrackerFrame f;
  f.timestamp_s = t;
  auto& s1 = f.coil(TrackedCoil::Base);
  s1.valid = valid;
  s1.pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(phi, Eigen::Vector3d::UnitZ()));
  const model::ShaftJoints q{0.0, phi, theta3};
  auto& s2 = f.coil(TrackedCoil::Tip);
  s2.valid = true;
  s2.pose.position_mm = model::bendEndPosition(cat, q);
  const Eigen::Vector3d z = (model::tipPosition(cat, q) - s2.pose.position_mm).normalized();
  s2.pose.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), z);
  auto& s3 = f.coil(TrackedCoil::Reference);
  s3.valid = true;
  s3.pose.position_mm = ref;
  return f;
}

}  // namespace

TEST(ShaftObserver, TheBaseSensorsTwistIsRemovedSoTheBendingPlaneTurnsInF) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  const double theta3 = 40 * kDegToRad;
  ASSERT_TRUE(obs.ingest(frameAt(0.0, 0.0, theta3, Eigen::Vector3d::Zero())));
  const Eigen::Vector3d tip0 = obs.latest()->tip_F;
  // 540° of twist in steps: the tip turns about z in F by the same angle, the twist is unwrapped.
  double phi = 0.0;
  for (int k = 1; k <= 108; ++k) {
    phi = k * 5.0 * kDegToRad;
    ASSERT_TRUE(obs.ingest(frameAt(0.025 * k, phi, theta3, Eigen::Vector3d::Zero())));
  }
  EXPECT_NEAR(obs.latest()->twist_rad, 3.0 * M_PI, 1e-9);
  const Eigen::Vector3d tip = obs.latest()->tip_F;
  EXPECT_NEAR(tip.z(), tip0.z(), 1e-9);
  // 540° ≡ 180°: the radial part of the tip points the other way.
  EXPECT_NEAR(tip.head<2>().normalized().dot(tip0.head<2>().normalized()), -1.0, 1e-9);
}

TEST(ShaftObserver, UnusableAndOutOfOrderFramesAreNotUsed) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  EXPECT_FALSE(obs.ingest(frameAt(0.0, 0.0, 0.5, Eigen::Vector3d::Zero(), false)));
  EXPECT_TRUE(obs.ingest(frameAt(0.1, 0.0, 0.5, Eigen::Vector3d::Zero())));
  EXPECT_FALSE(obs.ingest(frameAt(0.05, 0.0, 0.5, Eigen::Vector3d::Zero())));
  TrackerFrame noisy = frameAt(0.2, 0.0, 0.5, Eigen::Vector3d::Zero());
  noisy.coil(TrackedCoil::Tip).rms_error = 5.0;
  EXPECT_FALSE(obs.ingest(noisy));
  EXPECT_EQ(obs.history().size(), 1u);
}

TEST(ShaftObserver, WindowMeansAverageOnlyTheirSamples) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  for (int k = 0; k < 40; ++k) obs.ingest(frameAt(0.025 * k, 0.0, 0.5, Eigen::Vector3d(k, 0, 0)));
  const WindowMean m = obs.mean(0.49, 0.98);  // samples 20…39
  EXPECT_EQ(m.samples, 20);
  EXPECT_EQ(m.reference_samples, 20);
  EXPECT_NEAR(m.reference_F.x(), 29.5, 1e-9);
}

TEST(ShaftObserver, WindowMeansReportHowFarTheirSamplesStrayed) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  for (int k = 0; k < 40; ++k) obs.ingest(frameAt(0.025 * k, 0.0, 0.5, Eigen::Vector3d(k, 0, 0)));
  const WindowMean m = obs.mean(0.49, 0.98);  // reference x = 20…39, mean 29.5
  EXPECT_NEAR(m.reference_spread_mm, 9.5, 1e-9);
  EXPECT_NEAR(m.tip_spread_mm, 0.0, 1e-9);  // the shaft did not move
}

TEST(ShaftObserver, TheReferenceIsSteadySinceItsLastStepBeyondTheJumpSize) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  // 1 mm a frame (heart-like), one 6 mm step at frame 20, then 1 mm a frame again.
  double x = 0.0;
  for (int k = 0; k < 40; ++k) {
    x += k == 20 ? 6.0 : (k % 2 == 0 ? 1.0 : -1.0);
    obs.ingest(frameAt(0.025 * k, 0.0, 0.5, Eigen::Vector3d(x, 0, 0)));
  }
  EXPECT_NEAR(obs.referenceSteadySince(0.0, 1.0, 4.0), 0.025 * 20, 1e-12);
  EXPECT_NEAR(obs.referenceSteadySince(0.0, 1.0, 7.0), 0.0, 1e-12) << "no step above 7 mm";
  EXPECT_NEAR(obs.referenceSteadySince(0.6, 1.0, 4.0), 0.6, 1e-12) << "the step lies before the window";
  EXPECT_NEAR(obs.referenceSteadySince(0.0, 0.4, 4.0), 0.0, 1e-12) << "the step lies after the window";
}

TEST(ShaftObserver, TheRelativeBandSpansTheBeatOfTheTipAgainstTheCoilWithoutTheFrameNoise) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.25);
  // The shaft rests; the coil beats 1 mm either way along x at 90 bpm, with 0.25 mm of noise
  // per frame. The tip's motion against the coil is then minus the coil's.
  const Eigen::Vector3d tip = obs.ingest(frameAt(0.0, 0.0, 0.5, Eigen::Vector3d::Zero())) ? obs.latest()->tip_F
                                                                                          : Eigen::Vector3d::Zero();
  const Eigen::Vector3d c0(tip.x() + 3.0, tip.y(), tip.z());
  for (int k = 1; k <= 160; ++k) {
    const double t = 0.025 * k;
    const Eigen::Vector3d ref = c0 + Eigen::Vector3d(std::sin(2 * M_PI * 1.5 * t) + noise(rng), noise(rng), noise(rng));
    obs.ingest(frameAt(t, 0.0, 0.5, ref));
  }
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX();
  const auto band = obs.relativeBand(4.0 - 2.0 / 1.5, 4.0, x, 5, 0.1);  // two beats
  ASSERT_GT(band.samples, 40);
  // The 10 % and 90 % points of a sine of amplitude 1 lie at ±sin(0.4π) = ±0.95; the 5-frame
  // average (125 ms) keeps 94 % of a 1.5-Hz beat and takes the noise down to 0.11 mm.
  EXPECT_NEAR(band.low_mm, -3.0 - 0.95 * 0.94, 0.15);
  EXPECT_NEAR(band.high_mm, -3.0 + 0.95 * 0.94, 0.15);
  // Single frames would widen it by their noise.
  const auto raw = obs.relativeBand(4.0 - 2.0 / 1.5, 4.0, x, 1, 0.1);
  EXPECT_GT(raw.high_mm - raw.low_mm, band.high_mm - band.low_mm + 0.15);
  // Across the beat's axis the band is the noise alone.
  const auto across = obs.relativeBand(4.0 - 2.0 / 1.5, 4.0, Eigen::Vector3d::UnitY(), 5, 0.1);
  EXPECT_LT(across.high_mm - across.low_mm, 0.4);
  // Too few samples for the average: an empty band.
  EXPECT_EQ(obs.relativeBand(3.99, 4.0, x, 5, 0.1).samples, 0);
}

TEST(ShaftObserver, ATipHeldAgainstTheWallNarrowsTheBandToWhereItTouches) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  ASSERT_TRUE(obs.ingest(frameAt(0.0, 0.0, 0.5, Eigen::Vector3d::Zero())));
  const Eigen::Vector3d tip = obs.latest()->tip_F;
  // The coil beats 1.3 mm either way along x; the tip is held against the wall the coil lies on
  // for the part of the beat the wall comes within 0.8 mm of it (its touch level): then it
  // moves with the coil, otherwise it stays where the shaft puts it.
  for (int k = 1; k <= 160; ++k) {
    const double t = 0.025 * k;
    const double coil_x = tip.x() + 1.0 + 1.3 * std::sin(2 * M_PI * 1.5 * t);
    const double held = std::min(tip.x() - coil_x, -0.8);  // tip − coil, cut off at the touch level
    obs.ingest(frameAt(t, 0.0, 0.5, Eigen::Vector3d(tip.x() - held, tip.y(), tip.z())));
  }
  const auto band = obs.relativeBand(4.0 - 2.0 / 1.5, 4.0, Eigen::Vector3d::UnitX(), 5, 0.1);
  ASSERT_GT(band.samples, 40);
  EXPECT_NEAR(band.high_mm, -0.8, 0.05) << "the top of the band is the touch level";
  EXPECT_NEAR(band.low_mm, -1.0 - 1.3 * 0.95 * 0.94, 0.2) << "the bottom is the free tip's";
}

TEST(ShaftObserver, HeartPeriodFromAReferenceCoilBeatingAt90Bpm) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.25);
  const double f = 1.5;  // 90 bpm, with a second harmonic and a breathing drift
  for (int k = 0; k < 240; ++k) {
    const double t = 0.025 * k;
    const double beat = std::sin(2 * M_PI * f * t) + 0.35 * std::sin(4 * M_PI * f * t + 0.7);
    const Eigen::Vector3d ref(20.0 + 3.0 * beat + noise(rng), 5.0 + 2.0 * std::sin(2 * M_PI * 0.25 * t) + noise(rng),
                              30.0 + 1.5 * beat + noise(rng));
    obs.ingest(frameAt(t, 0.0, 0.5, ref));
  }
  EXPECT_NEAR(obs.cardiacPeriod(0.025 * 239, 0.75), 1.0 / f, 0.02);
}

TEST(ShaftObserver, WithoutABeatThePeriodFallsBackToThePrior) {
  ShaftObserver obs(navtest::FakeCathLab::calibration());
  std::mt19937 rng(5);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int k = 0; k < 240; ++k) obs.ingest(frameAt(0.025 * k, 0.0, 0.5, Eigen::Vector3d(noise(rng), noise(rng), noise(rng))));
  EXPECT_DOUBLE_EQ(obs.cardiacPeriod(6.0, 0.75), 0.75);
  ShaftObserver empty(navtest::FakeCathLab::calibration());
  EXPECT_DOUBLE_EQ(empty.cardiacPeriod(1.0, 0.75), 0.75);
}
