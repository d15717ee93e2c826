// Specification of the workspace sampler, bending-plane envelope and summary (§2.3.4, fig 2.8).
#include <gtest/gtest.h>

#include <cmath>

#include "cathnav/model/workspace.hpp"
#include "model/model_test_support.hpp"

namespace cathnav::model {
namespace {

using test_support::kFigure28Catheter;
using test_support::kThesisCatheter;

TEST(WorkspaceSummary, HighestPointIsTheStraightShaftAtLPlusD7) {
  for (const auto& cat : {kThesisCatheter, kFigure28Catheter, CatheterParams{35.0, 0.0, 1.0}}) {
    const WorkspaceSummary s = summarizeWorkspace(cat);
    EXPECT_NEAR(s.max_axial_mm, cat.bending_length_mm + cat.tip_length_mm, 1e-12);
    EXPECT_NEAR(s.theta3_at_max_axial_rad, kHalfPi, 1e-12);
  }
}

TEST(WorkspaceSummary, ExtremesMatchBruteForceOverTheSampledSurface) {
  for (const auto& cat : {kThesisCatheter, kFigure28Catheter}) {
    const WorkspaceSummary s = summarizeWorkspace(cat);
    WorkspaceGrid grid;
    grid.theta2_points = 25;
    grid.theta3_points = 6001;
    double max_radial = 0.0, min_z = INFINITY, max_z = -INFINITY;
    for (const auto& sample : sampleWorkspace(cat, grid)) {
      max_radial = std::max(max_radial, std::hypot(sample.tip_mm.x(), sample.tip_mm.y()));
      min_z = std::min(min_z, sample.tip_mm.z());
      max_z = std::max(max_z, sample.tip_mm.z());
    }
    // A grid can only under-estimate a maximum; with a π/6000 step the gap is < 1e-4 mm.
    EXPECT_LE(max_radial, s.max_radial_reach_mm + 1e-12);
    EXPECT_GT(max_radial, s.max_radial_reach_mm - 1e-4);
    EXPECT_GE(min_z, s.min_axial_mm - 1e-12);
    EXPECT_LT(min_z, s.min_axial_mm + 1e-4);
    EXPECT_NEAR(max_z, s.max_axial_mm, 1e-12);
  }
}

TEST(WorkspaceSummary, MaxRadialReachIsAStationaryPointOfR) {
  const WorkspaceSummary s = summarizeWorkspace(kThesisCatheter);
  EXPECT_NEAR(radialReachDerivative(kThesisCatheter, s.theta3_at_max_radial_rad), 0.0, 1e-10);
  EXPECT_GT(s.max_radial_reach_mm, 0.0);
  // The reach is below the arc length plus the tip and above the semicircle's 2L/π.
  EXPECT_LT(s.max_radial_reach_mm, kThesisCatheter.bending_length_mm + kThesisCatheter.tip_length_mm);
  EXPECT_GT(s.max_radial_reach_mm, 2 * kThesisCatheter.bending_length_mm / kPi);
}

TEST(WorkspaceSummary, NoTipCatheter_LowestPointIsTheSemicircleFoldAndReachIsAnalytic) {
  // d7 = 0: r = L sin²u/u is maximal where tan u = 2u, i.e. u* ≈ 1.16556.
  const CatheterParams cat{40.0, 0.0, 1.0};
  const WorkspaceSummary s = summarizeWorkspace(cat);
  double u = 1.1;
  for (int i = 0; i < 50; ++i) u -= (std::tan(u) - 2 * u) / (1.0 / std::pow(std::cos(u), 2) - 2.0);
  EXPECT_NEAR(s.theta3_at_max_radial_rad, kHalfPi - u, 1e-9);
  EXPECT_NEAR(s.max_radial_reach_mm, 40.0 * std::pow(std::sin(u), 2) / u, 1e-9);
}

TEST(WorkspaceSummary, RestrictedRangeUsesItsEndpoints) {
  // Only slight bends: the reach is at the most bent end of the range.
  const WorkspaceSummary s = summarizeWorkspace(kThesisCatheter, 1.2, kHalfPi);
  EXPECT_NEAR(s.theta3_at_max_radial_rad, 1.2, 1e-15);
  EXPECT_NEAR(s.max_radial_reach_mm, radialReach(kThesisCatheter, 1.2), 1e-12);
}

TEST(BendingPlaneProfile, FullRangeIsMirrorSymmetricAboutTheShaftAxis) {
  const auto p = bendingPlaneProfile(kFigure28Catheter, kMinPhysicalTheta3, kMaxPhysicalTheta3, 401);
  ASSERT_EQ(p.size(), 401u);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& m = p[p.size() - 1 - i];
    EXPECT_NEAR(p[i].radial_mm, -m.radial_mm, 1e-10);
    EXPECT_NEAR(p[i].axial_mm, m.axial_mm, 1e-10);
  }
}

TEST(BendingPlaneProfile, EndsAtTheFullCircleWithTipPointingUp) {
  // θ3 = −π/2: the arc is a full circle, O4 is back at O1 and the tip points along +z.
  const auto p = bendingPlaneProfile(kFigure28Catheter, -kHalfPi, kHalfPi, 3);
  EXPECT_NEAR(p[0].radial_mm, 0.0, 1e-12);
  EXPECT_NEAR(p[0].axial_mm, kFigure28Catheter.tip_length_mm, 1e-12);
  EXPECT_NEAR(p[1].theta3_rad, 0.0, 1e-15);
  EXPECT_NEAR(p[1].radial_mm, 2 * 60.0 / kPi, 1e-12);
  EXPECT_NEAR(p[1].axial_mm, -10.0, 1e-12);
  EXPECT_NEAR(p[2].axial_mm, 70.0, 1e-12);
}

TEST(BendingPlaneProfile, IsTheCrossSectionOfTheSurface) {
  const auto p = bendingPlaneProfile(kThesisCatheter, -kHalfPi, kHalfPi, 50);
  for (const auto& pt : p) {
    const Eigen::Vector3d tip = tipPosition(kThesisCatheter, {0.0, 0.7, pt.theta3_rad});
    EXPECT_NEAR(tip.x(), std::cos(0.7) * pt.radial_mm, 1e-12);
    EXPECT_NEAR(tip.y(), std::sin(0.7) * pt.radial_mm, 1e-12);
    EXPECT_NEAR(tip.z(), pt.axial_mm, 1e-12);
  }
}

TEST(SampleWorkspace, CoversTheGridWithTheta3FastestAndShiftsWithD1) {
  WorkspaceGrid grid;
  grid.theta2_min_rad = 0.0;
  grid.theta2_max_rad = 1.0;
  grid.theta2_points = 3;
  grid.theta3_min_rad = -1.0;
  grid.theta3_max_rad = 1.0;
  grid.theta3_points = 5;
  grid.d1_mm = 12.0;
  const auto samples = sampleWorkspace(kThesisCatheter, grid);
  ASSERT_EQ(samples.size(), 15u);
  EXPECT_NEAR(samples[0].q.theta2_rad, 0.0, 1e-15);
  EXPECT_NEAR(samples[4].q.theta3_rad, 1.0, 1e-15);
  EXPECT_NEAR(samples[5].q.theta2_rad, 0.5, 1e-15);
  EXPECT_NEAR(samples[14].q.theta2_rad, 1.0, 1e-15);
  for (const auto& s : samples) {
    EXPECT_NEAR((s.tip_mm - tipPosition(kThesisCatheter, s.q)).norm(), 0.0, 0.0);
    EXPECT_NEAR((s.tip_mm - tipPosition(kThesisCatheter, {0.0, s.q.theta2_rad, s.q.theta3_rad}) -
                 Eigen::Vector3d(0, 0, 12.0))
                    .norm(),
                0.0, 1e-12);
  }
}

TEST(SampleWorkspace, RejectsBadInput) {
  WorkspaceGrid grid;
  grid.theta3_points = 0;
  EXPECT_THROW(sampleWorkspace(kThesisCatheter, grid), std::invalid_argument);
  grid = WorkspaceGrid{};
  grid.theta2_min_rad = 1.0;
  grid.theta2_max_rad = 0.0;
  EXPECT_THROW(sampleWorkspace(kThesisCatheter, grid), std::invalid_argument);
  EXPECT_THROW(sampleWorkspace(CatheterParams{-1.0, 5.0, 1.0}, WorkspaceGrid{}), std::invalid_argument);
  EXPECT_THROW(bendingPlaneProfile(kThesisCatheter, 0.0, 1.0, 1), std::invalid_argument);
  EXPECT_THROW(summarizeWorkspace(kThesisCatheter, NAN, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace cathnav::model
