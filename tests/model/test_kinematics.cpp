// Specification of the distal-shaft kinematics (thesis §2.3.2, §2.3.5, §2.3.6).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include <Eigen/SVD>

#include "cathnav/model/kinematics.hpp"
#include "model/model_test_support.hpp"

namespace cathnav::model {
namespace {

using test_support::kFigure28Catheter;
using test_support::kThesisCatheter;
const CatheterParams kNoTipCatheter{20.0, 0.0, 1.17};
const std::vector<CatheterParams> kCatheters{kThesisCatheter, kFigure28Catheter, kNoTipCatheter};

// θ3 over the whole physical range plus points hugging the removable singularity and the ends.
std::vector<double> theta3Grid(int n) {
  std::vector<double> g;
  for (int i = 0; i < n; ++i) g.push_back(kMinPhysicalTheta3 + (kMaxPhysicalTheta3 - kMinPhysicalTheta3) * i / (n - 1));
  for (double eps : {0.0, 1e-12, 1e-9, 1e-7, 1e-6}) {
    g.push_back(kHalfPi + eps);
    g.push_back(kHalfPi - eps);
    g.push_back(-kHalfPi + eps);
    g.push_back(3.0 * kHalfPi - eps);
  }
  return g;
}

std::vector<double> theta2Grid(int n) {
  std::vector<double> g;
  for (int i = 0; i < n; ++i) g.push_back(-kPi + 2.0 * kPi * i / (n - 1));
  return g;
}

Eigen::Vector3d vee(const Eigen::Matrix3d& skew) {
  return {0.5 * (skew(2, 1) - skew(1, 2)), 0.5 * (skew(0, 2) - skew(2, 0)), 0.5 * (skew(1, 0) - skew(0, 1))};
}

TEST(ChordLength, AtStraightShaft_EqualsBendingLengthExactly) {
  EXPECT_EQ(chordLength(50.0, kHalfPi), 50.0);
  EXPECT_EQ(chordLengthDerivative(50.0, kHalfPi), 0.0);
  for (double eps : {1e-12, 1e-9, 1e-6}) {
    // d4 = L(1 − u²/6 + …): the deviation from L is second order.
    EXPECT_NEAR(chordLength(50.0, kHalfPi + eps), 50.0 * (1.0 - eps * eps / 6.0), 1e-13);
    EXPECT_NEAR(chordLength(50.0, kHalfPi - eps), 50.0 * (1.0 - eps * eps / 6.0), 1e-13);
  }
}

TEST(ChordLength, AwayFromSingularity_MatchesPrintedFormula2_11) {
  for (double t3 = -1.5; t3 < 1.4; t3 += 0.05) {
    EXPECT_NEAR(chordLength(50.0, t3), 50.0 * std::cos(t3) / (kHalfPi - t3), 1e-12) << t3;
  }
  // Semicircle (θ3 = 0): chord = diameter = 2L/π. Full circle (θ3 = −π/2): chord 0.
  EXPECT_NEAR(chordLength(50.0, 0.0), 100.0 / kPi, 1e-13);
  EXPECT_NEAR(chordLength(50.0, -kHalfPi), 0.0, 1e-13);
}

TEST(ChordLength, IsSmoothAcrossTheSeriesSwitch) {
  // The series is used for |u| < 0.1; both branches must agree where they meet.
  for (double u : {0.1, -0.1}) {
    const double below = kHalfPi - u * (1.0 - 1e-13), above = kHalfPi - u * (1.0 + 1e-13);
    EXPECT_NEAR(chordLength(50.0, below), chordLength(50.0, above), 1e-12);
    EXPECT_NEAR(chordLengthDerivative(50.0, below), chordLengthDerivative(50.0, above), 1e-12);
  }
}

TEST(ChordLength, DerivativeMatchesCentralDifferences) {
  const double h = 1e-5;
  for (double t3 : theta3Grid(201)) {
    const double fd = (chordLength(50.0, t3 + h) - chordLength(50.0, t3 - h)) / (2 * h);
    EXPECT_NEAR(chordLengthDerivative(50.0, t3), fd, 1e-7) << t3;
  }
}

TEST(ForwardKinematics, StraightShaft_TipIsOnAxisAtLPlusD7) {
  for (const auto& cat : kCatheters) {
    const ShaftJoints q{3.0, 0.8, kHalfPi};
    const Eigen::Vector3d tip = tipPosition(cat, q);
    EXPECT_NEAR(tip.x(), 0.0, 1e-14);
    EXPECT_NEAR(tip.y(), 0.0, 1e-14);
    EXPECT_NEAR(tip.z(), 3.0 + cat.bending_length_mm + cat.tip_length_mm, 1e-12);
    EXPECT_NEAR((bendEndPosition(cat, q) - Eigen::Vector3d(0, 0, 3.0 + cat.bending_length_mm)).norm(), 0.0, 1e-12);
    EXPECT_NEAR((tipDirection(q) - Eigen::Vector3d::UnitZ()).norm(), 0.0, 1e-15);
  }
}

TEST(ForwardKinematics, SemicircleBend_TipPointsBackAtTwoLOverPi) {
  // θ3 = 0: the arc is a half circle, O4 lies 2L/π from the axis at the base height and the
  // tip points straight back (−z).
  const ShaftJoints q{0.0, 0.0, 0.0};
  const double L = kThesisCatheter.bending_length_mm, d7 = kThesisCatheter.tip_length_mm;
  EXPECT_NEAR((bendEndPosition(kThesisCatheter, q) - Eigen::Vector3d(2 * L / kPi, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((tipPosition(kThesisCatheter, q) - Eigen::Vector3d(2 * L / kPi, 0, -d7)).norm(), 0.0, 1e-12);
}

TEST(ForwardKinematics, ClosedFormMatchesPrintedPosition3_7) {
  // (3.7) printed in the raw 1/(π/2 − θ3) form, evaluated away from θ3 = π/2.
  for (const auto& cat : kCatheters) {
    const double L = cat.bending_length_mm, d7 = cat.tip_length_mm;
    for (double t2 : theta2Grid(13)) {
      for (double t3 = -1.55; t3 < 1.45; t3 += 0.1) {
        const double r = L / (kHalfPi - t3) * std::pow(std::cos(t3), 2) + d7 * std::sin(2 * t3);
        const Eigen::Vector3d printed(std::cos(t2) * r, std::sin(t2) * r,
                                      2.0 + L / (kPi - 2 * t3) * std::sin(2 * t3) - d7 * std::cos(2 * t3));
        EXPECT_NEAR((tipPosition(cat, {2.0, t2, t3}) - printed).norm(), 0.0, 1e-11);
      }
    }
  }
}

TEST(ForwardKinematics, TipSitsD7AlongTipAxisWhichIsTheYColumnOfTheTipFrame) {
  for (double t2 : theta2Grid(17)) {
    for (double t3 : theta3Grid(41)) {
      const ShaftJoints q{1.0, t2, t3};
      const Eigen::Vector3d axis = tipDirection(q);
      EXPECT_NEAR(axis.norm(), 1.0, 1e-14);
      const Eigen::Vector3d o4o6 = tipPosition(kThesisCatheter, q) - bendEndPosition(kThesisCatheter, q);
      EXPECT_NEAR((o4o6 - kThesisCatheter.tip_length_mm * axis).norm(), 0.0, 1e-12);
      EXPECT_NEAR((tipPose(kThesisCatheter, q).linear().col(1) - axis).norm(), 0.0, 1e-14);
    }
  }
}

TEST(DenavitHartenberg, LinkTransformIsRzThenTzThenTxThenRx) {
  const DenavitHartenbergLink link{2.5, 0.7, -1.25, 2.1};
  const Eigen::Isometry3d expected = Eigen::Isometry3d(Eigen::AngleAxisd(link.theta_rad, Eigen::Vector3d::UnitZ())) *
                                     Eigen::Translation3d(0.0, 0.0, link.d_mm) *
                                     Eigen::Translation3d(link.a_mm, 0.0, 0.0) *
                                     Eigen::AngleAxisd(link.alpha_rad, Eigen::Vector3d::UnitX());
  EXPECT_NEAR((denavitHartenbergTransform(link).matrix() - expected.matrix()).norm(), 0.0, 1e-14);
}

TEST(ForwardKinematics, DenavitHartenbergAndClosedFormAgreeTo1e9OnDenseGrid) {
  double worst_position = 0.0, worst_rotation = 0.0;
  int points = 0;
  for (const auto& cat : kCatheters) {
    for (double t2 : theta2Grid(25)) {
      for (double t3 : theta3Grid(121)) {
        const ShaftJoints q{-10.0 + 0.37 * (points % 50), t2, t3};  // d1 sweeps [−10, 8.1] mm
        const Eigen::Isometry3d closed = tipPose(cat, q);
        const Eigen::Isometry3d dh = tipPoseDenavitHartenberg(cat, q);
        worst_position = std::max(worst_position, (closed.translation() - dh.translation()).norm());
        worst_rotation = std::max(worst_rotation, (closed.linear() - dh.linear()).cwiseAbs().maxCoeff());
        ++points;
      }
    }
  }
  EXPECT_GT(points, 10000);
  EXPECT_LT(worst_position, 1e-9);
  EXPECT_LT(worst_rotation, 1e-9);
}

TEST(ForwardKinematics, TipFrameIsAProperRotation) {
  for (double t2 : theta2Grid(13)) {
    for (double t3 : theta3Grid(31)) {
      const Eigen::Matrix3d R = tipPose(kThesisCatheter, {0.0, t2, t3}).linear();
      EXPECT_NEAR((R.transpose() * R - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-14);
      EXPECT_NEAR(R.determinant(), 1.0, 1e-14);
    }
  }
}

TEST(PrintedTable2_2, TranslatesD7OffTheTipAxisAndOutOfTheBendingPlane) {
  // Table 2.2 as printed puts d7 on link 7, i.e. along z6, which is perpendicular to the tip
  // axis z5 (α6 = π/2). The tip then leaves the bending plane; (2.2) itself keeps it in.
  double worst_out_of_plane = 0.0, worst_rotation_difference = 0.0;
  for (double t2 : theta2Grid(25)) {
    for (double t3 : theta3Grid(61)) {
      const ShaftJoints q{0.0, t2, t3};
      const Eigen::Isometry3d printed =
          composeDenavitHartenberg(denavitHartenbergTable(kThesisCatheter, q, DhTableVersion::AsPrinted));
      const Eigen::Vector3d plane_normal(std::sin(t2), -std::cos(t2), 0.0);
      worst_out_of_plane = std::max(worst_out_of_plane, std::abs(plane_normal.dot(printed.translation())));
      worst_rotation_difference = std::max(
          worst_rotation_difference, (printed.linear() - tipPose(kThesisCatheter, q).linear()).cwiseAbs().maxCoeff());
      EXPECT_NEAR(plane_normal.dot(tipPosition(kThesisCatheter, q)), 0.0, 1e-12);
    }
  }
  // The printed table misses the tip by the whole d7 sideways somewhere on the grid…
  EXPECT_NEAR(worst_out_of_plane, kThesisCatheter.tip_length_mm, 1e-3);
  // …while its rotation already is the rotation printed in (2.2): only the translation is wrong.
  EXPECT_LT(worst_rotation_difference, 1e-12);
}

TEST(PrintedRotation2_2, Entry33IsMisprinted) {
  // (2.2) prints R(3,3) = −sθ2·c2θ3; the D-H product (and orthonormality) give −sθ2·s2θ3.
  const ShaftJoints q{0.0, 0.7, 0.4};
  const Eigen::Matrix3d R = tipPoseDenavitHartenberg(kThesisCatheter, q).linear();
  EXPECT_NEAR(R(2, 2), -std::sin(0.7) * std::sin(0.8), 1e-14);
  EXPECT_GT(std::abs(R(2, 2) - (-std::sin(0.7) * std::cos(0.8))), 1e-2);
  // Third column = first × second (right-handed frame) confirms the corrected entry.
  EXPECT_NEAR(R.col(0).cross(R.col(1))(2), -std::sin(0.7) * std::sin(0.8), 1e-14);
}

TEST(PositionJacobian, MatchesCentralDifferencesIncludingWithin1e6OfSingularities) {
  const double h = 1e-6;
  for (const auto& cat : kCatheters) {
    const double scale = cat.bending_length_mm + cat.tip_length_mm;
    for (double t2 : theta2Grid(13)) {
      for (double t3 : theta3Grid(81)) {
        const ShaftJoints q{2.0, t2, t3};
        const Eigen::Matrix3d J = positionJacobian(cat, q);
        for (int k = 0; k < 3; ++k) {
          Eigen::Vector3d dq = Eigen::Vector3d::Zero();
          dq[k] = h;
          const Eigen::Vector3d fd = (tipPosition(cat, ShaftJoints::fromVector(q.asVector() + dq)) -
                                      tipPosition(cat, ShaftJoints::fromVector(q.asVector() - dq))) /
                                     (2 * h);
          EXPECT_NEAR((J.col(k) - fd).norm(), 0.0, 1e-7 * scale) << "theta2=" << t2 << " theta3=" << t3 << " k=" << k;
        }
      }
    }
  }
}

TEST(PositionJacobian, AtStraightShaftIsFiniteAndEqualsItsLimit) {
  // The printed (2.12) is 0/0 at θ3 = π/2; the limit is J = [[0,0,−(L+2d7)cθ2],[0,0,−(L+2d7)sθ2],[1,0,0]].
  for (double t2 : {0.0, 0.9, -2.5}) {
    const Eigen::Matrix3d J = positionJacobian(kThesisCatheter, {0.0, t2, kHalfPi});
    Eigen::Matrix3d limit = Eigen::Matrix3d::Zero();
    limit(0, 2) = -(50.0 + 10.0) * std::cos(t2);
    limit(1, 2) = -(50.0 + 10.0) * std::sin(t2);
    limit(2, 0) = 1.0;
    EXPECT_TRUE(J.allFinite());
    EXPECT_NEAR((J - limit).norm(), 0.0, 1e-12);
  }
}

TEST(PositionJacobian, DeterminantIsMinusRTimesDrDtheta3) {
  for (const auto& cat : kCatheters) {
    for (double t2 : theta2Grid(9)) {
      for (double t3 : theta3Grid(101)) {
        const ShaftJoints q{-4.0, t2, t3};
        const double expected = -radialReach(cat, t3) * radialReachDerivative(cat, t3);
        EXPECT_NEAR(positionJacobian(cat, q).determinant(), expected, 1e-9 * (1.0 + std::abs(expected)));
        EXPECT_NEAR(positionJacobianDeterminant(cat, q), expected, 1e-12 * (1.0 + std::abs(expected)));
      }
    }
  }
}

TEST(PositionJacobian, RadialReachAndItsDerivativeAreTheLeftSidesOf2_14And2_15) {
  const double L = 50.0, d7 = 5.0;
  for (double t3 = -1.5; t3 < 1.45; t3 += 0.05) {
    const double u = kHalfPi - t3;
    const double eq214 = L * std::pow(std::cos(t3), 2) / u + d7 * std::sin(2 * t3);
    const double eq215 = L * (-std::sin(2 * t3) / u + std::pow(std::cos(t3), 2) / (u * u)) + 2 * d7 * std::cos(2 * t3);
    EXPECT_NEAR(radialReach(kThesisCatheter, t3), eq214, 1e-11);
    EXPECT_NEAR(radialReachDerivative(kThesisCatheter, t3), eq215, 1e-10);
  }
}

TEST(PositionJacobian, DeterminantVanishesAtPlusMinusHalfPi) {
  for (const auto& cat : kCatheters) {
    for (double t3 : {kHalfPi, -kHalfPi}) {
      EXPECT_NEAR(positionJacobian(cat, {0.0, 0.3, t3}).determinant(), 0.0, 1e-12);
      EXPECT_NEAR(positionJacobianDeterminant(cat, {0.0, 0.3, t3}), 0.0, 1e-12);
    }
    // A simple zero at the straight shaft: det ≈ −(L + 2d7)² (θ3 − π/2)… for small offsets.
    const double slope = std::pow(cat.bending_length_mm + 2 * cat.tip_length_mm, 2);
    EXPECT_NEAR(positionJacobianDeterminant(cat, {0.0, 0.0, kHalfPi + 1e-6}) / 1e-6, -slope, 1e-3 * slope);
  }
}

TEST(PositionJacobian, PrintedJointSystem2_14And2_15HasNoSolutionWhenD7Positive) {
  // Solving (2.14) and (2.15) together is what §2.3.6 did; at θ3 = ±π/2 only (2.14) holds.
  EXPECT_NEAR(radialReachDerivative(kThesisCatheter, kHalfPi), -(50.0 + 2 * 5.0), 1e-12);
  EXPECT_NEAR(radialReachDerivative(kThesisCatheter, -kHalfPi), -2 * 5.0, 1e-12);
}

TEST(SingularDeflections, FindsTheZerosOfEachFactorSeparately) {
  const auto s = singularDeflections(kThesisCatheter);
  // L = 50, d7 = 5: r = 0 at −π/2, π/2, 3π/2 and where the hooked tip crosses the axis; ∂r/∂θ3 = 0
  // at the maximum radial reach and at the small reach on the far side — plus all mirrors.
  ASSERT_EQ(s.size(), 9u);
  int on_axis = 0, stationary = 0;
  for (const auto& d : s) {
    on_axis += d.tip_on_shaft_axis;
    stationary += d.radial_reach_stationary;
    EXPECT_FALSE(d.tip_on_shaft_axis && d.radial_reach_stationary);
    if (d.tip_on_shaft_axis) {
      EXPECT_NEAR(radialReach(kThesisCatheter, d.theta3_rad), 0.0, 1e-12);
    }
    if (d.radial_reach_stationary) {
      EXPECT_NEAR(radialReachDerivative(kThesisCatheter, d.theta3_rad), 0.0, 1e-11);
    }
    EXPECT_NEAR(positionJacobian(kThesisCatheter, {0.0, 1.0, d.theta3_rad}).determinant(), 0.0, 1e-9);
  }
  EXPECT_EQ(on_axis, 5);
  EXPECT_EQ(stationary, 4);
  EXPECT_NEAR(s.front().theta3_rad, -kHalfPi, 1e-15);
  EXPECT_NEAR(s.back().theta3_rad, 3 * kHalfPi, 1e-15);
  // More than the printed ±π/2 inside [−π/2, π/2]:
  int inside = 0;
  for (const auto& d : s) inside += (d.theta3_rad > -kHalfPi + 1e-9 && d.theta3_rad < kHalfPi - 1e-9);
  EXPECT_EQ(inside, 3);
}

TEST(SingularDeflections, HookedTipCrossesTheShaftAxisAtMinusD7) {
  // Where r = 0 away from ±π/2, d4 = −2 d7 sθ3, hence z = d4 sθ3 − d7 c2θ3 = −d7 exactly.
  for (const auto& cat : {kThesisCatheter, kFigure28Catheter, CatheterParams{30.0, 12.0, 1.0}}) {
    int crossings = 0;
    for (const auto& d : singularDeflections(cat)) {
      if (d.tip_on_shaft_axis && std::abs(std::cos(d.theta3_rad)) > 1e-6) {
        ++crossings;
        EXPECT_NEAR(axialReach(cat, d.theta3_rad), -cat.tip_length_mm, 1e-10);
      }
    }
    EXPECT_EQ(crossings, 2);  // one per bending direction
  }
}

TEST(SingularDeflections, AgreeWithSignChangesOfTheNumericalDeterminant) {
  // Independent check: the determinant of the matrix J_p (Eigen LU) on a fine grid changes sign
  // at every interior simple singularity and nowhere else.
  for (const auto& cat : {kThesisCatheter, kFigure28Catheter, CatheterParams{30.0, 12.0, 1.0}}) {
    const auto s = singularDeflections(cat);
    const int n = 20000;
    const double step = (kMaxPhysicalTheta3 - kMinPhysicalTheta3) / n;
    std::vector<double> sign_changes;
    double prev = positionJacobian(cat, {0.0, 0.4, kMinPhysicalTheta3 + 0.5 * step}).determinant();
    for (int i = 1; i < n; ++i) {
      const double t3 = kMinPhysicalTheta3 + (i + 0.5) * step;
      const double det = positionJacobian(cat, {0.0, 0.4, t3}).determinant();
      if (std::signbit(det) != std::signbit(prev)) sign_changes.push_back(t3 - 0.5 * step);
      prev = det;
    }
    std::vector<double> interior;
    for (const auto& d : s) {
      if (d.theta3_rad > kMinPhysicalTheta3 + step && d.theta3_rad < kMaxPhysicalTheta3 - step) {
        interior.push_back(d.theta3_rad);
      }
    }
    ASSERT_EQ(sign_changes.size(), interior.size());
    for (std::size_t i = 0; i < interior.size(); ++i) EXPECT_NEAR(sign_changes[i], interior[i], step);
  }
}

TEST(SingularDeflections, AreSymmetricUnderTheMirrorThetaToPiMinusTheta) {
  const auto s = singularDeflections(kFigure28Catheter);
  ASSERT_FALSE(s.empty());
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto& mirror = s[s.size() - 1 - i];
    EXPECT_NEAR(s[i].theta3_rad, kPi - mirror.theta3_rad, 1e-10);
    EXPECT_EQ(s[i].tip_on_shaft_axis, mirror.tip_on_shaft_axis);
    EXPECT_EQ(s[i].radial_reach_stationary, mirror.radial_reach_stationary);
  }
}

TEST(SingularDeflections, WithoutRigidTip_EndsAreDoubleZeros) {
  // d7 = 0: at θ3 = −π/2 O4 = O6 touches the base and both (2.14) and (2.15) vanish.
  const auto s = singularDeflections(kNoTipCatheter);
  ASSERT_EQ(s.size(), 5u);
  EXPECT_NEAR(s.front().theta3_rad, -kHalfPi, 1e-15);
  EXPECT_TRUE(s.front().tip_on_shaft_axis && s.front().radial_reach_stationary);
  EXPECT_TRUE(s.back().tip_on_shaft_axis && s.back().radial_reach_stationary);
  EXPECT_NEAR(s[2].theta3_rad, kHalfPi, 1e-15);
  EXPECT_TRUE(s[2].tip_on_shaft_axis);
}

TEST(SingularDeflections, RejectInvalidCatheter) {
  EXPECT_THROW(singularDeflections(CatheterParams{0.0, 5.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(singularDeflections(CatheterParams{50.0, -1.0, 1.0}), std::invalid_argument);
  EXPECT_THROW(singularDeflections(CatheterParams{NAN, 5.0, 1.0}), std::invalid_argument);
}

TEST(OrientationJacobian, MatchesAngularVelocityFromRotationDerivative) {
  // ω̂ = Ṙ Rᵀ with Ṙ by central differences of the D-H rotation (independent of (2.13)).
  const double h = 1e-6;
  for (double t2 : theta2Grid(9)) {
    for (double t3 : theta3Grid(61)) {
      const ShaftJoints q{1.0, t2, t3};
      const Eigen::Matrix3d R = tipPoseDenavitHartenberg(kThesisCatheter, q).linear();
      const Eigen::Matrix3d Jw = orientationJacobian(q);
      for (int k = 0; k < 3; ++k) {
        Eigen::Vector3d dq = Eigen::Vector3d::Zero();
        dq[k] = h;
        const Eigen::Matrix3d Rdot =
            (tipPoseDenavitHartenberg(kThesisCatheter, ShaftJoints::fromVector(q.asVector() + dq)).linear() -
             tipPoseDenavitHartenberg(kThesisCatheter, ShaftJoints::fromVector(q.asVector() - dq)).linear()) /
            (2 * h);
        const Eigen::Matrix3d W = Rdot * R.transpose();
        EXPECT_NEAR((W + W.transpose()).norm(), 0.0, 1e-8);  // skew-symmetric
        EXPECT_NEAR((vee(W) - Jw.col(k)).norm(), 0.0, 1e-8) << "theta2=" << t2 << " theta3=" << t3 << " k=" << k;
      }
    }
  }
}

TEST(OrientationJacobian, TipAxisRateEqualsDerivativeOfTipDirection) {
  // The physically meaningful part: d(tip axis)/dt = ω × axis.
  const double h = 1e-6;
  for (double t3 : {-1.2, 0.1, 0.9, 2.0}) {
    const ShaftJoints q{0.0, 0.6, t3};
    for (int k = 1; k < 3; ++k) {
      Eigen::Vector3d dq = Eigen::Vector3d::Zero();
      dq[k] = h;
      const Eigen::Vector3d fd = (tipDirection(ShaftJoints::fromVector(q.asVector() + dq)) -
                                  tipDirection(ShaftJoints::fromVector(q.asVector() - dq))) /
                                 (2 * h);
      EXPECT_NEAR((orientationJacobian(q).col(k).cross(tipDirection(q)) - fd).norm(), 0.0, 1e-8);
    }
  }
}

TEST(OrientationJacobian, RankNeverExceedsTwo) {
  for (double t2 : theta2Grid(19)) {
    for (double t3 : theta3Grid(101)) {
      const Eigen::Matrix3d Jw = orientationJacobian({0.0, t2, t3});
      const Eigen::Vector3d sv = Jw.jacobiSvd().singularValues();
      EXPECT_LT(sv[2], 1e-12);
      // The two non-zero columns are orthogonal with norms 2|cos θ3| and 2.
      EXPECT_NEAR(sv[0], 2.0, 1e-12);
      EXPECT_NEAR(sv[1], 2.0 * std::abs(std::cos(t3)), 1e-12);
    }
  }
}

TEST(MirrorConfiguration, ReachesTheSamePositionAndTipAxis) {
  for (const auto& cat : kCatheters) {
    for (double t2 : theta2Grid(17)) {
      for (double t3 : theta3Grid(61)) {
        const ShaftJoints q{1.5, t2, t3};
        const ShaftJoints m = mirrorConfiguration(q);
        EXPECT_NEAR(m.theta2_rad, t2 + kPi, 0.0);
        EXPECT_NEAR(m.theta3_rad, kPi - t3, 0.0);
        EXPECT_NEAR((tipPosition(cat, m) - tipPosition(cat, q)).norm(), 0.0, 1e-12);
        EXPECT_NEAR((bendEndPosition(cat, m) - bendEndPosition(cat, q)).norm(), 0.0, 1e-12);
        EXPECT_NEAR((tipDirection(m) - tipDirection(q)).norm(), 0.0, 1e-14);
      }
    }
  }
}

TEST(MirrorConfiguration, PrintedMinusTheta3DoesNotReachTheSamePoint) {
  // §2.3.4 prints (θ2 + π, −θ3); that is a different point for a bent shaft.
  const ShaftJoints q{0.0, 0.3, 0.5};
  const ShaftJoints printed{0.0, 0.3 + kPi, -0.5};
  EXPECT_GT((tipPosition(kThesisCatheter, printed) - tipPosition(kThesisCatheter, q)).norm(), 10.0);
}

}  // namespace
}  // namespace cathnav::model
