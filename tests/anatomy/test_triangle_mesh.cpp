// Triangle mesh geometry and the BVH queries against brute-force references (tests/anatomy/shapes.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "cathnav/anatomy/triangle_mesh.hpp"
#include "sanitizer_scale.hpp"
#include "shapes.hpp"

namespace cathnav::anatomy {
namespace {

using cathnav::test_scale::sampleCount;
using test_shapes::box;
using test_shapes::bruteForceDistance;
using test_shapes::bruteForceRay;
using test_shapes::icosphere;
using test_shapes::triangleDistance;
using test_shapes::windingNumber;

constexpr double kPi = 3.14159265358979323846;

Eigen::Vector3d uniformIn(std::mt19937& rng, double half) {
  std::uniform_real_distribution<double> u(-half, half);
  return {u(rng), u(rng), u(rng)};
}

Eigen::Vector3d randomUnit(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
}

// Smallest distance from the centre to any face plane: the polyhedron inscribed in the sphere
// contains the ball of this radius.
double inradius(const TriangleMesh& mesh) {
  double r = std::numeric_limits<double>::infinity();
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const Eigen::Vector3d n = faceNormal(mesh, f);
    r = std::min(r, std::abs(n.dot(mesh.vertices[mesh.faces[f][0]])));
  }
  return r;
}

// Returned point lies on the returned face, at the returned distance, with that face's normal.
void expectConsistent(const TriangleMesh& mesh, const Eigen::Vector3d& p, const ClosestPoint& c) {
  const auto& f = mesh.faces[c.face];
  EXPECT_LT(triangleDistance(c.point, mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]),
            1e-9);
  EXPECT_NEAR((c.point - p).norm(), c.distance, 1e-12);
  EXPECT_NEAR((c.normal - faceNormal(mesh, c.face)).norm(), 0.0, 1e-12);
}

TEST(TriangleMesh, ClosestPointMatchesBruteForceOnSphere) {
  const double R = 10.0;
  const TriangleMesh sphere = icosphere(R, 3);  // 1280 faces
  const MeshIndex index(sphere);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.0, 2.0 * R);
  const int n = sampleCount(1500);
  for (int i = 0; i < n; ++i) {
    // Half the points in a shell around the surface, where neighbouring faces compete.
    const Eigen::Vector3d p =
        i % 2 == 0 ? uniformIn(rng, 2.0 * R) : randomUnit(rng) * (R + 0.05 * (radius(rng) - R));
    const ClosestPoint c = index.closestPoint(p);
    ASSERT_NEAR(c.distance, bruteForceDistance(sphere, p), 1e-9) << "point " << p.transpose();
    expectConsistent(sphere, p, c);
    // Outward winding: the face normal points away from the centre.
    EXPECT_GT(c.normal.dot(c.point), 0.0);
  }
}

TEST(TriangleMesh, ClosestPointMatchesBruteForceOnBox) {
  const TriangleMesh b = box({3.0, 5.0, 7.0}, {1.0, -2.0, 4.0});
  const MeshIndex index(b);
  std::mt19937 rng(12);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p = Eigen::Vector3d(1.0, -2.0, 4.0) + uniformIn(rng, 12.0);
    const ClosestPoint c = index.closestPoint(p);
    ASSERT_NEAR(c.distance, bruteForceDistance(b, p), 1e-9);
    expectConsistent(b, p, c);
  }
}

TEST(TriangleMesh, RaycastMatchesBruteForce) {
  const TriangleMesh sphere = icosphere(8.0, 3);
  const MeshIndex index(sphere);
  std::mt19937 rng(13);
  int hits = 0;
  const int n = sampleCount(1500);
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d origin = uniformIn(rng, 16.0);
    // Aim at a random point near the sphere so that both hits and misses occur; the length of
    // the direction is arbitrary (t is in its units).
    const Eigen::Vector3d direction = (uniformIn(rng, 10.0) - origin) * 0.7;
    const double max_t = i % 5 == 0 ? 0.5 : std::numeric_limits<double>::infinity();
    const auto hit = index.raycast(origin, direction, max_t);
    const auto reference = bruteForceRay(sphere, origin, direction, max_t);
    ASSERT_EQ(hit.has_value(), reference.has_value()) << "ray " << i;
    if (!hit) continue;
    ++hits;
    EXPECT_NEAR(hit->t, *reference, 1e-9);
    EXPECT_NEAR((hit->point - (origin + hit->t * direction)).norm(), 0.0, 1e-12);
    const auto& f = sphere.faces[hit->face];
    EXPECT_LT(triangleDistance(hit->point, sphere.vertices[f[0]], sphere.vertices[f[1]],
                               sphere.vertices[f[2]]),
              1e-9);
    EXPECT_NEAR((hit->normal - faceNormal(sphere, hit->face)).norm(), 0.0, 1e-12);
  }
  EXPECT_GT(hits, n / 5);
  EXPECT_LT(hits, n * 14 / 15);
}

TEST(TriangleMesh, RaycastFromInsideHitsTheWallAtTheRadius) {
  const double R = 5.0;
  const MeshIndex index(icosphere(R, 4));
  const auto hit = index.raycast(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.0, 0.0, 2.0));
  ASSERT_TRUE(hit);
  // The hit lies on the inscribed polyhedron: between its inradius and R from the centre, and t
  // is in units of the direction's length 2.
  EXPECT_LE(hit->t * 2.0, R + 1e-12);
  EXPECT_GE(hit->t * 2.0, R * 0.99);
  EXPECT_FALSE(index.raycast({0.0, 0.0, 0.0}, {0.0, 0.0, 1.0}, 1.0));
  EXPECT_THROW(index.raycast({0, 0, 0}, {0, 0, 0}), std::invalid_argument);
  EXPECT_THROW(index.raycast({0, 0, 0}, {0, std::nan(""), 0}), std::invalid_argument);
}

TEST(TriangleMesh, ContainsAgreesWithWindingNumberOnSphere) {
  const double R = 10.0;
  const TriangleMesh sphere = icosphere(R, 3);
  const MeshIndex index(sphere);
  const double r_in = inradius(sphere);
  std::mt19937 rng(14);
  int inside = 0, checked = 0;
  const int n = sampleCount(1500);
  for (int i = 0; i < n; ++i) {
    // Many points in the band between inradius and R, where the tessellation decides.
    const Eigen::Vector3d p =
        i % 3 == 0 ? uniformIn(rng, 1.5 * R)
                   : randomUnit(rng) * (r_in - 0.01 + (R - r_in + 0.02) * (i % 7) / 6.0);
    const double d = bruteForceDistance(sphere, p);
    if (d < 1e-6) continue;
    ++checked;
    const bool expected = windingNumber(sphere, p) > 0.5;
    ASSERT_EQ(index.contains(p), expected) << "point " << p.transpose();
    const double sd = index.signedDistance(p);
    EXPECT_NEAR(std::abs(sd), d, 1e-9);
    EXPECT_EQ(sd < 0.0, expected);
    if (p.norm() < r_in - 1e-6) {
      EXPECT_TRUE(expected);
    }
    if (p.norm() > R + 1e-6) {
      EXPECT_FALSE(expected);
    }
    inside += expected ? 1 : 0;
  }
  EXPECT_GT(checked, n * 14 / 15);
  EXPECT_GT(inside, n * 2 / 15);
  EXPECT_LT(inside, checked - n * 2 / 15);
}

TEST(TriangleMesh, ContainsAgreesWithWindingNumberOnBumpyMesh) {
  // An icosphere with every vertex moved radially by a random factor: still closed and wound
  // outward (scaling the corners by positive factors keeps det(a, b, c) > 0), but full of
  // concave edges and saddle vertices, where the sign of (p − c) · n depends on taking the
  // right pseudo-normal — any single face normal there gives wrong answers.
  const double R = 10.0;
  TriangleMesh bumpy = icosphere(R, 2);
  std::mt19937 rng(16);
  // Split every other face at a point near one of its corners (1 → 3 faces, still closed): the
  // corners then see faces of very different angles, where an unweighted average of the face
  // normals is not a valid pseudo-normal (Bærentzen & Aanæs 2005).
  const std::size_t original_faces = bumpy.faces.size();
  for (std::size_t f = 0; f < original_faces; f += 2) {
    const auto [a, b, c] = bumpy.faces[f];
    const auto m = static_cast<std::uint32_t>(bumpy.vertices.size());
    bumpy.vertices.push_back(
        (0.9 * bumpy.vertices[a] + 0.05 * bumpy.vertices[b] + 0.05 * bumpy.vertices[c]).normalized() *
        R);
    bumpy.faces[f] = {a, b, m};
    bumpy.faces.push_back({b, c, m});
    bumpy.faces.push_back({c, a, m});
  }
  std::uniform_real_distribution<double> factor(0.6, 1.4);
  for (auto& v : bumpy.vertices) v *= factor(rng);
  const MeshIndex index(bumpy);
  ASSERT_TRUE(index.closed());
  std::uniform_int_distribution<std::size_t> pick(0, bumpy.vertices.size() - 1);
  std::uniform_real_distribution<double> small(-0.5, 0.5);
  int checked = 0, inside = 0;
  const int n = sampleCount(3000);
  for (int i = 0; i < n; ++i) {
    // Most points within half a millimetre of a vertex, the rest anywhere around the mesh.
    const Eigen::Vector3d p = i % 4 == 0
                                  ? uniformIn(rng, 1.5 * R)
                                  : Eigen::Vector3d(bumpy.vertices[pick(rng)] +
                                                    Eigen::Vector3d(small(rng), small(rng), small(rng)));
    const double d = bruteForceDistance(bumpy, p);
    if (d < 1e-6) continue;
    ++checked;
    const bool expected = windingNumber(bumpy, p) > 0.5;
    ASSERT_EQ(index.contains(p), expected) << "point " << p.transpose();
    EXPECT_NEAR(std::abs(index.signedDistance(p)), d, 1e-9);
    inside += expected ? 1 : 0;
  }
  EXPECT_GT(checked, n * 29 / 30);
  EXPECT_GT(inside, n / 6);
  EXPECT_LT(inside, checked - n / 6);
}

TEST(TriangleMesh, SignedDistanceOfBoxIsAnalytic) {
  const Eigen::Vector3d half(2.0, 3.0, 4.0), centre(-1.0, 0.5, 2.0);
  const MeshIndex index(box(half, centre));
  std::mt19937 rng(15);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p = centre + uniformIn(rng, 8.0);
    const Eigen::Vector3d q = (p - centre).cwiseAbs() - half;  // per-axis excess over the faces
    // Outside: distance to the box; inside: minus the distance to the nearest face.
    const double expected = q.maxCoeff() > 0.0 ? q.cwiseMax(0.0).norm() : q.maxCoeff();
    if (std::abs(expected) < 1e-6) continue;
    ASSERT_NEAR(index.signedDistance(p), expected, 1e-9) << "point " << p.transpose();
    EXPECT_EQ(index.contains(p), expected < 0.0);
  }
  EXPECT_TRUE(index.contains(centre));
  EXPECT_TRUE(index.contains(centre + half - Eigen::Vector3d::Constant(1e-5)));
  EXPECT_FALSE(index.contains(centre + half + Eigen::Vector3d::Constant(1e-5)));
}

TEST(TriangleMesh, ContainsOnTwoSeparateBoxes) {
  // Two boxes sharing no vertices, seen as one closed mesh: points between them are outside,
  // which a convexity assumption would get wrong.
  TriangleMesh two = box({1.0, 1.0, 1.0}, {-3.0, 0.0, 0.0});
  const TriangleMesh right = box({1.0, 1.0, 1.0}, {3.0, 0.0, 0.0});
  const auto offset = static_cast<std::uint32_t>(two.vertices.size());
  two.vertices.insert(two.vertices.end(), right.vertices.begin(), right.vertices.end());
  for (auto f : right.faces) two.faces.push_back({f[0] + offset, f[1] + offset, f[2] + offset});
  const MeshIndex index(two);
  ASSERT_TRUE(index.closed());
  EXPECT_TRUE(index.contains({-3.0, 0.2, 0.1}));
  EXPECT_TRUE(index.contains({3.5, -0.5, 0.9}));
  EXPECT_FALSE(index.contains({0.0, 0.0, 0.0}));
  EXPECT_NEAR(index.signedDistance({0.0, 0.0, 0.0}), 2.0, 1e-12);
  EXPECT_NEAR(enclosedVolume(two), 16.0, 1e-12);
}

TEST(TriangleMesh, ClosedShapesAndAnOpenOne) {
  TriangleMesh sphere = icosphere(3.0, 2);
  const TriangleMesh b = box({1.0, 2.0, 3.0}, Eigen::Vector3d::Zero());
  EXPECT_TRUE(isClosed(sphere));
  EXPECT_TRUE(isClosed(b));
  sphere.faces.erase(sphere.faces.begin() + 17);
  EXPECT_FALSE(isClosed(sphere));
  EXPECT_THROW(enclosedVolume(sphere), MeshError);
  const MeshIndex open(sphere);
  EXPECT_FALSE(open.closed());
  EXPECT_THROW(open.contains(Eigen::Vector3d::Zero()), MeshError);
  EXPECT_THROW(open.signedDistance(Eigen::Vector3d::Zero()), MeshError);
  // Queries that need no inside still work on an open mesh.
  EXPECT_NEAR(open.closestPoint({0.0, 0.0, 9.0}).distance,
              bruteForceDistance(sphere, {0.0, 0.0, 9.0}), 1e-12);
  // An edge used by three faces is not a closed 2-manifold either.
  TriangleMesh fin = b;
  fin.vertices.emplace_back(5.0, 5.0, 5.0);
  fin.faces.push_back({b.faces[0][0], b.faces[0][1], 8});
  EXPECT_FALSE(isClosed(fin));
}

TEST(TriangleMesh, VolumeAndAreaOfBoxAreExact) {
  const TriangleMesh b = box({1.5, 2.0, 2.5}, {10.0, -20.0, 30.0});
  EXPECT_NEAR(enclosedVolume(b), 3.0 * 4.0 * 5.0, 1e-10);
  EXPECT_NEAR(surfaceArea(b), 2.0 * (3.0 * 4.0 + 4.0 * 5.0 + 3.0 * 5.0), 1e-10);
  // Reversed winding turns the volume negative.
  TriangleMesh inward = b;
  for (auto& f : inward.faces) std::swap(f[1], f[2]);
  EXPECT_NEAR(enclosedVolume(inward), -60.0, 1e-10);
  // A rigid motion keeps the volume and moves the bounds with the vertices.
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()));
  T.pretranslate(Eigen::Vector3d(4.0, 5.0, 6.0));
  const TriangleMesh moved = transformed(b, T);
  EXPECT_NEAR(enclosedVolume(moved), 60.0, 1e-10);
  for (std::size_t i = 0; i < b.vertices.size(); ++i) {
    EXPECT_NEAR((moved.vertices[i] - T * b.vertices[i]).norm(), 0.0, 1e-12);
  }
  const MeshBounds bb = bounds(b);
  EXPECT_NEAR((bb.min - Eigen::Vector3d(8.5, -22.0, 27.5)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((bb.max - Eigen::Vector3d(11.5, -18.0, 32.5)).norm(), 0.0, 1e-12);
}

TEST(TriangleMesh, VolumeOfFineSphereApproachesBall) {
  const double R = 25.0;
  const TriangleMesh sphere = icosphere(R, 5);  // 20480 faces
  const double ball = 4.0 / 3.0 * kPi * R * R * R;
  const double v = enclosedVolume(sphere);
  // Inscribed polyhedron: a little less than the ball, by the sagitta of the faces (~1e-4 R).
  EXPECT_LT(v, ball);
  EXPECT_GT(v, ball * (1.0 - 1e-3));
  EXPECT_LT(surfaceArea(sphere), 4.0 * kPi * R * R);
  EXPECT_GT(surfaceArea(sphere), 4.0 * kPi * R * R * (1.0 - 1e-3));
}

TEST(TriangleMesh, ValidateNamesTheProblem) {
  TriangleMesh empty;
  empty.name = "aorta";
  try {
    validate(empty);
    FAIL() << "an empty mesh passed";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("aorta"), std::string::npos) << e.what();
  }
  TriangleMesh no_faces = box({1, 1, 1}, {0, 0, 0});
  no_faces.faces.clear();
  EXPECT_THROW(validate(no_faces), MeshError);

  TriangleMesh bad_index = box({1, 1, 1}, {0, 0, 0});
  bad_index.faces[3][1] = 8;
  try {
    validate(bad_index);
    FAIL() << "an index out of range passed";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("face 3"), std::string::npos) << e.what();
  }
  TriangleMesh nan_vertex = box({1, 1, 1}, {0, 0, 0});
  nan_vertex.vertices[5].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(nan_vertex), MeshError);
  EXPECT_THROW(MeshIndex{nan_vertex}, MeshError);
  TriangleMesh inf_vertex = box({1, 1, 1}, {0, 0, 0});
  inf_vertex.vertices[0].x() = std::numeric_limits<double>::infinity();
  EXPECT_THROW(validate(inf_vertex), MeshError);
  EXPECT_NO_THROW(validate(box({1, 1, 1}, {0, 0, 0})));
}

TEST(TriangleMesh, CleanedDropsDegenerateFaces) {
  TriangleMesh b = box({1, 1, 1}, {0, 0, 0});
  const std::size_t faces = b.faces.size();
  b.faces.push_back({0, 0, 1});  // repeated index
  // Vertices 8 and 9 continue the line from corner 6 through 8: face (6, 8, 9) is collinear.
  b.vertices.emplace_back(2.0, 2.0, 2.0);
  b.vertices.push_back(b.vertices[8] + 0.5 * (b.vertices[8] - b.vertices[6]));
  b.faces.push_back({6, 8, 9});
  EXPECT_TRUE(isDegenerateFace(b, faces));
  EXPECT_TRUE(isDegenerateFace(b, faces + 1));
  EXPECT_FALSE(isDegenerateFace(b, 0));
  EXPECT_EQ(faceNormal(b, faces), Eigen::Vector3d::Zero());
  const CleanedMesh c = cleaned(b);
  EXPECT_EQ(c.degenerate_faces_removed, 2U);
  EXPECT_EQ(c.mesh.faces.size(), faces);
  EXPECT_TRUE(isClosed(c.mesh));
  const MeshIndex index(b);
  EXPECT_EQ(index.degenerateFacesRemoved(), 2U);
  EXPECT_TRUE(index.closed());
  EXPECT_TRUE(index.contains({0.5, 0.5, 0.5}));

  TriangleMesh only_degenerate;
  only_degenerate.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  only_degenerate.faces = {{0, 1, 2}};
  EXPECT_THROW(cleaned(only_degenerate), MeshError);
}

}  // namespace
}  // namespace cathnav::anatomy

namespace cathnav::anatomy {
namespace {

TEST(EllipsoidMesh, IsClosedOutwardWoundAndOnTheSurfaceWithTheEllipsoidsVolume) {
  const Eigen::Vector3d abc(22.5, 20.0, 17.5);
  const int rings = 48, segments = 96;
  const TriangleMesh m = ellipsoidMesh(abc, rings, segments);
  EXPECT_NO_THROW(validate(m));
  EXPECT_EQ(m.vertices.size(), static_cast<std::size_t>(2 + (rings - 1) * segments));
  EXPECT_EQ(m.faces.size(), static_cast<std::size_t>(2 * (rings - 1) * segments));
  EXPECT_TRUE(isClosed(m));
  for (std::size_t f = 0; f < m.faces.size(); ++f) ASSERT_FALSE(isDegenerateFace(m, f)) << f;
  for (const auto& v : m.vertices) EXPECT_NEAR(v.cwiseQuotient(abc).squaredNorm(), 1.0, 1e-12);
  // Outward winding gives a positive volume; the inscribed polyhedron is a little smaller than
  // the ellipsoid (here by about 0.2 %), never larger.
  const double exact = 4.0 / 3.0 * 3.14159265358979323846 * abc.prod();
  const double v = enclosedVolume(m);
  EXPECT_LT(v, exact);
  EXPECT_GT(v, 0.99 * exact);
  // Every face normal points away from the centre (the ellipsoid is convex).
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const auto& face = m.faces[f];
    const Eigen::Vector3d c = (m.vertices[face[0]] + m.vertices[face[1]] + m.vertices[face[2]]) / 3.0;
    ASSERT_GT(faceNormal(m, f).dot(c), 0.0) << f;
  }
  // The index sees the centre inside and a point beyond the longest axis outside.
  const MeshIndex index(m);
  EXPECT_TRUE(index.contains(Eigen::Vector3d::Zero()));
  EXPECT_FALSE(index.contains(Eigen::Vector3d(23.0, 0.0, 0.0)));
}

TEST(EllipsoidMesh, RefusesBadSemiAxesAndTooFewRingsOrSegments) {
  EXPECT_THROW(ellipsoidMesh({0.0, 1.0, 1.0}, 8, 8), MeshError);
  EXPECT_THROW(ellipsoidMesh({1.0, -1.0, 1.0}, 8, 8), MeshError);
  EXPECT_THROW(ellipsoidMesh({1.0, 1.0, std::nan("")}, 8, 8), MeshError);
  EXPECT_THROW(ellipsoidMesh({1.0, 1.0, 1.0}, 1, 8), MeshError);
  EXPECT_THROW(ellipsoidMesh({1.0, 1.0, 1.0}, 8, 2), MeshError);
  EXPECT_NO_THROW(ellipsoidMesh({1.0, 1.0, 1.0}, 2, 3));
}

}  // namespace
}  // namespace cathnav::anatomy
