#pragma once
// Procedural test meshes and brute-force reference geometry, written independently of the
// library's algorithms (no Voronoi regions, no Möller–Trumbore, no pseudo-normals) so that the
// tests compare two different computations of the same quantity.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <utility>

#include "cathnav/anatomy/triangle_mesh.hpp"

namespace cathnav::anatomy::test_shapes {

// Turns every face of a convex mesh so that its normal points away from `inside`: the winding
// the library expects (counter-clockwise seen from outside).
inline void orientOutward(TriangleMesh& mesh, const Eigen::Vector3d& inside) {
  for (auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.dot((a + b + c) / 3.0 - inside) < 0.0) std::swap(f[1], f[2]);
  }
}

// Icosahedron subdivided `levels` times (20·4^levels faces), vertices on the sphere of radius r
// about the origin.
inline TriangleMesh icosphere(double r, int levels) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  TriangleMesh mesh;
  mesh.name = "icosphere";
  mesh.vertices = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                   {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  mesh.faces = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
                {3, 8, 9},  {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (auto& v : mesh.vertices) v.normalize();
  for (int level = 0; level < levels; ++level) {
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> midpoint;
    const auto middle = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      const auto found = midpoint.find(key);
      if (found != midpoint.end()) return found->second;
      const auto index = static_cast<std::uint32_t>(mesh.vertices.size());
      mesh.vertices.push_back((mesh.vertices[a] + mesh.vertices[b]).normalized());
      midpoint.emplace(key, index);
      return index;
    };
    std::vector<std::array<std::uint32_t, 3>> finer;
    finer.reserve(mesh.faces.size() * 4);
    for (const auto& f : mesh.faces) {
      const std::uint32_t ab = middle(f[0], f[1]);
      const std::uint32_t bc = middle(f[1], f[2]);
      const std::uint32_t ca = middle(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    mesh.faces = std::move(finer);
  }
  for (auto& v : mesh.vertices) v *= r;
  orientOutward(mesh, Eigen::Vector3d::Zero());
  return mesh;
}

// Axis-aligned box with the given half extents about `centre`: 8 vertices, 12 faces.
inline TriangleMesh box(const Eigen::Vector3d& half, const Eigen::Vector3d& centre) {
  TriangleMesh mesh;
  mesh.name = "box";
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d sign((i & 1) ? 1.0 : -1.0, (i & 2) ? 1.0 : -1.0, (i & 4) ? 1.0 : -1.0);
    mesh.vertices.push_back(centre + sign.cwiseProduct(half));
  }
  // Each side: the four corners with one coordinate bit fixed, in cyclic order around it.
  for (int axis = 0; axis < 3; ++axis) {
    const int u = 1 << ((axis + 1) % 3);
    const int v = 1 << ((axis + 2) % 3);
    for (int side = 0; side < 2; ++side) {
      const auto base = static_cast<std::uint32_t>(side ? (1 << axis) : 0);
      const std::uint32_t q0 = base;
      const std::uint32_t q1 = base + static_cast<std::uint32_t>(u);
      const std::uint32_t q2 = base + static_cast<std::uint32_t>(u + v);
      const std::uint32_t q3 = base + static_cast<std::uint32_t>(v);
      mesh.faces.push_back({q0, q1, q2});
      mesh.faces.push_back({q0, q2, q3});
    }
  }
  orientOutward(mesh, centre);
  return mesh;
}

// Distance from p to the segment ab by the clamped projection parameter.
inline double segmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                              const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double s = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
  return (a + s * ab - p).norm();
}

// Barycentric coordinates of q in the plane of abc, from a 2×2 least-squares solve.
inline Eigen::Vector3d barycentric(const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  Eigen::Matrix<double, 3, 2> E;
  E.col(0) = b - a;
  E.col(1) = c - a;
  const Eigen::Vector2d uv = (E.transpose() * E).ldlt().solve(E.transpose() * (q - a));
  return {1.0 - uv[0] - uv[1], uv[0], uv[1]};
}

// Distance from p to triangle abc: the plane distance when the foot of the perpendicular lies
// inside the triangle, otherwise the nearest of the three edges.
inline double triangleDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                               const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
  const Eigen::Vector3d foot = p - n.dot(p - a) * n;
  if (barycentric(foot, a, b, c).minCoeff() >= 0.0) return (p - foot).norm();
  return std::min({segmentDistance(p, a, b), segmentDistance(p, b, c), segmentDistance(p, c, a)});
}

inline double bruteForceDistance(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& f : mesh.faces) {
    best = std::min(best, triangleDistance(p, mesh.vertices[f[0]], mesh.vertices[f[1]],
                                           mesh.vertices[f[2]]));
  }
  return best;
}

// Nearest ray parameter by intersecting each face's plane and testing the barycentric
// coordinates of the intersection.
inline std::optional<double> bruteForceRay(const TriangleMesh& mesh, const Eigen::Vector3d& o,
                                           const Eigen::Vector3d& d, double max_t) {
  std::optional<double> best;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d& a = mesh.vertices[f[0]];
    const Eigen::Vector3d& b = mesh.vertices[f[1]];
    const Eigen::Vector3d& c = mesh.vertices[f[2]];
    const Eigen::Vector3d n = (b - a).cross(c - a);
    const double denom = n.dot(d);
    if (denom == 0.0) continue;
    const double t = n.dot(a - o) / denom;
    if (t < 0.0 || t > max_t) continue;
    if (barycentric(o + t * d, a, b, c).minCoeff() < 0.0) continue;
    if (!best || t < *best) best = t;
  }
  return best;
}

// Generalized winding number: the solid angles of the faces seen from p, summed, over 4π
// (solid angle of a triangle: Van Oosterom & Strackee 1983). About 1 inside a closed outward
// mesh, about 0 outside.
inline double windingNumber(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double total = 0.0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]] - p;
    const Eigen::Vector3d b = mesh.vertices[f[1]] - p;
    const Eigen::Vector3d c = mesh.vertices[f[2]] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2.0 * std::atan2(numerator, denominator);
  }
  return total / (4.0 * 3.14159265358979323846);
}

}  // namespace cathnav::anatomy::test_shapes
