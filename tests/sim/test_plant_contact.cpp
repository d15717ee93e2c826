// The right-atrium wall: the tip is held on it, reports how hard it is pushed, and sticks.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <fstream>

#include <filesystem>
#include <unistd.h>

#include "anatomy/shapes.hpp"
#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/sim/anatomy.hpp"
#include "cathnav/sim/plant.hpp"
#include "sim/plant_test_support.hpp"

namespace cathnav::sim {
namespace {

TEST(EllipsoidChamber, NearestWallPointIsOnTheSurfaceAlongTheNormalAndNearest) {
  const EllipsoidChamber e(Eigen::Vector3d(22.5, 20.0, 17.5));
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-40.0, 40.0);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const WallPoint w = e.nearestWallPoint(p);
    EXPECT_NEAR(w.point_mm.cwiseQuotient(e.semiAxes()).norm(), 1.0, 1e-9);
    EXPECT_NEAR(std::abs(w.signed_distance_mm), (p - w.point_mm).norm(), 1e-9);
    EXPECT_EQ(w.signed_distance_mm < 0.0, e.contains(p));
    if ((p - w.point_mm).norm() > 1e-6) {
      EXPECT_LT((p - w.point_mm).normalized().cross(w.outward_normal).norm(), 1e-6);
    }
    // No sampled wall point is nearer.
    for (int k = 0; k < 200; ++k) {
      const Eigen::Vector3d s = e.wallPointAlong(Eigen::Vector3d(g(rng), g(rng), g(rng)));
      EXPECT_GE((p - s).norm(), std::abs(w.signed_distance_mm) - 1e-9);
    }
  }
}

TEST(EllipsoidChamber, CentreOfTheChamberIsItsShortestSemiAxisFromTheWall) {
  const EllipsoidChamber e(Eigen::Vector3d(22.5, 20.0, 17.5));
  EXPECT_NEAR(e.nearestWallPoint(Eigen::Vector3d::Zero()).signed_distance_mm, -17.5, 1e-9);
}

/// The still plant's ellipsoid as a triangle mesh (an icosphere of 20 480 faces scaled to the
/// semi-axes; faces within ≈ 0.01 mm of the ellipsoid), written once as STL.
std::string ellipsoidMeshFile(const Eigen::Vector3d& semi_axes) {
  static const std::string path = [&] {
    anatomy::TriangleMesh m = anatomy::test_shapes::icosphere(1.0, 5);
    for (auto& v : m.vertices) v = v.cwiseProduct(semi_axes);
    m.name = "ellipsoid-ra";
    const std::string p = (std::filesystem::temp_directory_path() /
                           ("cathnav-ra-" + std::to_string(::getpid()) + ".stl")).string();
    anatomy::saveMeshAsciiStl(m, p);
    std::atexit([] { std::filesystem::remove(std::filesystem::temp_directory_path() /
                                             ("cathnav-ra-" + std::to_string(::getpid()) + ".stl")); });
    return p;
  }();
  return path;
}

/// Every contact behaviour, on the analytic ellipsoid and on the same wall as a triangle mesh
/// (the plant's `[chamber] mesh_file`): the contact model must not depend on the wall's form.
class PlantContactTest : public ::testing::TestWithParam<bool> {
 protected:
  static PlantParams makeParams() {
    PlantParams p = testing::stillPlantParams();
    if (GetParam()) p.chamber.mesh_file = ellipsoidMeshFile(p.chamber.semi_axes_mm);
    return p;
  }
  /// How exactly a point built from a wall point lies at its intended depth: exact on the
  /// ellipsoid; on the faceted wall a neighbouring face can be up to ≈ 0.01 mm nearer.
  double depthTolerance() const { return GetParam() ? 0.01 : 1e-6; }

  PlantParams params = makeParams();
  CathLabPlant plant{params};
  double t = 0.0;

  /// Raises the knob in 0.05° steps from the start pose until the tip touches the wall.
  PlantTruth pushKnobUntilContact(double extra_deg) {
    model::HandlePosition h = plant.startHandle();
    for (; h.knob_deg < 45.0; h.knob_deg += 0.05) {
      plant.advance(h, t += 0.01);
      if (plant.truth().in_contact) break;
    }
    const double target = h.knob_deg + extra_deg;
    for (; h.knob_deg < target; h.knob_deg += 0.05) plant.advance(h, t += 0.01);
    return plant.truth();
  }
};

TEST_P(PlantContactTest, StartPoseIsMidAtriumAndFree) {
  const PlantTruth tr = plant.truth();
  EXPECT_FALSE(tr.in_contact);
  EXPECT_LT(plant.wallSignedDistance(tr.o6_mm, 0.0), -12.0);  // well inside a 35 mm-deep chamber
  EXPECT_NEAR((tr.o6_mm - params.chamber.center_mm).norm(), 0.0, 8.0);
}

TEST_P(PlantContactTest, WhenTheFreeTipWouldCrossTheWall_TheTipIsHeldOnTheWall) {
  const PlantTruth tr = pushKnobUntilContact(2.0);
  ASSERT_TRUE(tr.in_contact);
  const double r_tip = params.catheter.tip_radius_mm;
  // The cap centre sits one tip radius inside the wall; the free tip is beyond it.
  EXPECT_NEAR(plant.wallSignedDistance(tr.o6_mm, t), -r_tip, 0.02);
  EXPECT_GT(plant.wallSignedDistance(tr.free_o6_mm, t), -r_tip);
  EXPECT_NEAR(tr.wall_push_mm, plant.wallSignedDistance(tr.free_o6_mm, t) + r_tip, 1e-9);
  EXPECT_GT(tr.wall_push_mm, 1.0);  // two knob degrees past first touch push ≈ 3–5 mm
  // The shaft bends with the tip: the rigid tip segment keeps its length, and the tip frame
  // and tip coil follow it.
  EXPECT_NEAR((tr.o6_mm - tr.o4_mm).norm(), params.catheter.tip_length_mm, 1e-9);
  EXPECT_LT((tr.T_tracker_tip.linear().col(2) - (tr.o6_mm - tr.o4_mm).normalized()).norm(), 1e-9);
  EXPECT_NEAR((tr.T_tracker_tip.translation() - tr.o4_mm).norm(), 0.0, 1e-9);
}

TEST_P(PlantContactTest, WallPushGrowsAsTheKnobKeepsTurning) {
  const double a = pushKnobUntilContact(0.5).wall_push_mm;
  model::HandlePosition h = plant.truth().handle;
  h.knob_deg += 1.5;
  plant.advance(h, t += 0.01);
  const double b = plant.truth().wall_push_mm;
  EXPECT_GT(b, a + 1.0);
}

TEST_P(PlantContactTest, InContact_TheTipSticksUntilTheLateralPushExceedsTheThreshold) {
  PlantTruth tr = pushKnobUntilContact(1.0);
  ASSERT_TRUE(tr.in_contact);
  const Eigen::Vector3d held = tr.o6_mm;
  const Eigen::Vector3d free0 = tr.free_o6_mm;
  model::HandlePosition h = tr.handle;
  bool stuck_while_free_moved = false;
  bool slipped = false;
  for (int i = 0; i < 600 && !slipped; ++i) {
    h.twist_deg += 0.1;
    plant.advance(h, t += 0.01);
    tr = plant.truth();
    ASSERT_TRUE(tr.in_contact);
    const double free_moved = (tr.free_o6_mm - free0).norm();
    if (!tr.slipping) {
      EXPECT_LT((tr.o6_mm - held).norm(), 1e-6) << "a stuck tip must not creep";
      if (free_moved > 0.5) stuck_while_free_moved = true;
    } else {
      slipped = true;
      EXPECT_GT(free_moved, params.contact.stick_threshold_mm);
    }
  }
  EXPECT_TRUE(stuck_while_free_moved);
  EXPECT_TRUE(slipped);
  // Once sliding, the tip trails the free tip by the friction cone and stays on the wall.
  EXPECT_NEAR(plant.wallSignedDistance(tr.o6_mm, t), -params.catheter.tip_radius_mm, 0.02);
}

TEST_P(PlantContactTest, WhenTheShaftPullsBack_ContactIsReleasedAndTheTipIsFree) {
  ASSERT_TRUE(pushKnobUntilContact(1.0).in_contact);
  plant.advance(plant.startHandle(), t += 0.01);
  const PlantTruth tr = plant.truth();
  EXPECT_FALSE(tr.in_contact);
  EXPECT_DOUBLE_EQ(tr.wall_push_mm, 0.0);
  EXPECT_LT((tr.o6_mm - tr.free_o6_mm).norm(), 1e-12);
}

TEST_P(PlantContactTest, LandmarksLieOnTheWallAndTheirTouchPointsOneTipRadiusInside) {
  for (const Landmark& l : plant.landmarks()) {
    const Eigen::Vector3d wall = plant.landmarkWallPoint(l.name, 0.0);
    EXPECT_NEAR(plant.wallSignedDistance(wall, 0.0), 0.0, 1e-6) << l.name;
    EXPECT_NEAR(plant.wallSignedDistance(plant.landmarkTouchPoint(l.name, 0.0), 0.0), -params.catheter.tip_radius_mm,
                depthTolerance())
        << l.name;
  }
  EXPECT_THROW(plant.landmarkTouchPoint("coronary_sinus", 0.0), std::invalid_argument);
}

TEST_P(PlantContactTest, TargetTouchPointFollowsTheChosenLandmark) {
  ASSERT_TRUE(plant.setTargetLandmark("tricuspid_annulus"));
  plant.advance(plant.startHandle(), 0.5);
  const PlantTruth tr = plant.truth();
  EXPECT_EQ(tr.target_landmark, "tricuspid_annulus");
  EXPECT_LT((tr.target_touch_mm - plant.landmarkTouchPoint("tricuspid_annulus", 0.5)).norm(), 1e-9);
  EXPECT_FALSE(plant.setTargetLandmark("nowhere"));
}

INSTANTIATE_TEST_SUITE_P(Wall, PlantContactTest, ::testing::Values(false, true),
                         [](const ::testing::TestParamInfo<bool>& i) { return std::string(i.param ? "Mesh" : "Ellipsoid"); });

// ---- the mesh wall itself ----------------------------------------------------------------------

TEST(MeshChamber, AgreesWithTheEllipsoidItApproximates) {
  const Eigen::Vector3d axes(22.5, 20.0, 17.5);
  const EllipsoidChamber e(axes);
  const MeshChamber m(anatomy::loadMesh(ellipsoidMeshFile(axes)));
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-30.0, 30.0);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const WallPoint we = e.nearestWallPoint(p);
    const WallPoint wm = m.nearestWallPoint(p);
    EXPECT_NEAR(wm.signed_distance_mm, we.signed_distance_mm, 0.02) << p.transpose();
    if (std::abs(we.signed_distance_mm) > 0.05) {
      EXPECT_EQ(m.contains(p), e.contains(p));
    }
    EXPECT_LT((wm.outward_normal - we.outward_normal).norm(), 0.06);
  }
  for (const Eigen::Vector3d& d : {Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(-0.5, 1, -0.3), Eigen::Vector3d(-0.3, -0.7, 0.6)}) {
    EXPECT_LT((m.wallPointAlong(d) - e.wallPointAlong(d)).norm(), 0.02);
  }
  // The bound lets the plant skip the search: never more than the true clearance.
  EXPECT_NEAR(m.originClearance_mm(), 17.5, 0.02);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 0.5;
    const double sd = m.nearestWallPoint(p).signed_distance_mm;
    EXPECT_LE(m.clearanceLowerBound(p), std::max(0.0, -sd) + 1e-9);
  }
}

TEST(MeshChamber, AnOpenMeshOrOneAwayFromTheOriginIsRefusedWithTheReason) {
  anatomy::TriangleMesh open = anatomy::test_shapes::icosphere(20.0, 2);
  open.faces.pop_back();
  try {
    MeshChamber c(open);
    FAIL();
  } catch (const anatomy::MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("not closed"), std::string::npos) << e.what();
  }
  anatomy::TriangleMesh away = anatomy::test_shapes::icosphere(5.0, 2);
  for (auto& v : away.vertices) v += Eigen::Vector3d(50.0, 0.0, 0.0);
  try {
    MeshChamber c(away);
    FAIL();
  } catch (const anatomy::MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("origin"), std::string::npos) << e.what();
  }
}

TEST(MeshChamber, APlantFileNamesItsMeshRelativeToItself) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / ("cathnav-plantmesh-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::filesystem::copy_file(ellipsoidMeshFile(Eigen::Vector3d(22.5, 20.0, 17.5)), dir / "ra.stl",
                             std::filesystem::copy_options::overwrite_existing);
  std::ifstream in(testing::plantFile("default.toml"));
  std::stringstream text;
  text << in.rdbuf();
  std::string toml = text.str();
  const auto at = toml.find("vein_radius_mm");
  ASSERT_NE(at, std::string::npos);
  toml.insert(at, "mesh_file = \"ra.stl\"\n");
  { std::ofstream(dir / "plant.toml") << toml; }
  const PlantParams p = loadPlantParams((dir / "plant.toml").string());
  EXPECT_EQ(std::filesystem::path(p.chamber.mesh_file), dir / "ra.stl");
  const CathLabPlant plant(p);
  EXPECT_LT(plant.wallSignedDistance(plant.truth().o6_mm, 0.0), -12.0);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace cathnav::sim
