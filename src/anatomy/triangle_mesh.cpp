#include "cathnav/anatomy/triangle_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <utility>

namespace cathnav::anatomy {
namespace {

std::string meshLabel(const TriangleMesh& mesh) {
  return mesh.name.empty() ? std::string("mesh") : "mesh '" + mesh.name + "'";
}

std::uint64_t edgeKey(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32U) | b;
}

struct Corners {
  const Eigen::Vector3d& a;
  const Eigen::Vector3d& b;
  const Eigen::Vector3d& c;
};

Corners corners(const TriangleMesh& mesh, std::size_t face) {
  const auto& f = mesh.faces[face];
  return {mesh.vertices[f[0]], mesh.vertices[f[1]], mesh.vertices[f[2]]};
}

struct TriangleClosest {
  Eigen::Vector3d point;
  TriangleFeature feature;
};

// Closest point of triangle abc to p by the Voronoi regions of its vertices, edges and interior,
// tested in turn with dot products only (Ericson, Real-Time Collision Detection, 2005, §5.1.5).
// The triangle must not be degenerate (the edge divisions below are then nonzero).
TriangleClosest closestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a;
  const Eigen::Vector3d ac = c - a;
  const Eigen::Vector3d ap = p - a;
  const double d1 = ab.dot(ap);
  const double d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, TriangleFeature::Vertex0};

  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp);
  const double d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, TriangleFeature::Vertex1};

  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) {
    return {a + (d1 / (d1 - d3)) * ab, TriangleFeature::Edge01};
  }

  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp);
  const double d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, TriangleFeature::Vertex2};

  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) {
    return {a + (d2 / (d2 - d6)) * ac, TriangleFeature::Edge20};
  }

  const double va = d3 * d6 - d5 * d4;
  const double along_bc_from_b = d4 - d3;
  const double along_bc_from_c = d5 - d6;
  if (va <= 0.0 && along_bc_from_b >= 0.0 && along_bc_from_c >= 0.0) {
    const double w = along_bc_from_b / (along_bc_from_b + along_bc_from_c);
    return {b + w * (c - b), TriangleFeature::Edge12};
  }

  const double inv = 1.0 / (va + vb + vc);
  return {a + ab * (vb * inv) + ac * (vc * inv), TriangleFeature::Interior};
}

// Ray–triangle intersection without the plane equation (Möller & Trumbore, "Fast, minimum
// storage ray-triangle intersection", J. Graphics Tools 2(1), 1997): solve
// o + t·d = (1 − u − v)·a + u·b + v·c by Cramer's rule. Both sides count (no culling).
std::optional<double> rayTriangle(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                  const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                  const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a;
  const Eigen::Vector3d e2 = c - a;
  const Eigen::Vector3d pvec = d.cross(e2);
  const double det = e1.dot(pvec);
  // det = d · (e1 × e2) = |d|·2·area·cos(angle to the normal): relative to those magnitudes a
  // value this small is a ray parallel to the plane, where u, v, t are not defined.
  const double scale = d.norm() * e1.norm() * e2.norm();
  if (std::abs(det) <= 1e-14 * scale) return std::nullopt;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tvec = o - a;
  const double u = tvec.dot(pvec) * inv;
  if (u < 0.0 || u > 1.0) return std::nullopt;
  const Eigen::Vector3d qvec = tvec.cross(e1);
  const double v = d.dot(qvec) * inv;
  if (v < 0.0 || u + v > 1.0) return std::nullopt;
  return e2.dot(qvec) * inv;
}

// Slab test: the parameter interval where the ray is inside the box, clipped to [0, t_max].
bool rayHitsBox(const Eigen::AlignedBox3d& box, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                double t_max) {
  double t0 = 0.0;
  double t1 = t_max;
  for (int axis = 0; axis < 3; ++axis) {
    if (d[axis] == 0.0) {
      if (o[axis] < box.min()[axis] || o[axis] > box.max()[axis]) return false;
      continue;
    }
    const double inv = 1.0 / d[axis];
    double near_t = (box.min()[axis] - o[axis]) * inv;
    double far_t = (box.max()[axis] - o[axis]) * inv;
    if (near_t > far_t) std::swap(near_t, far_t);
    t0 = std::max(t0, near_t);
    t1 = std::min(t1, far_t);
    if (t0 > t1) return false;
  }
  return true;
}

double angleBetween(const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
  // atan2 of |u × v| and u · v stays accurate for angles near 0 and π, unlike acos.
  return std::atan2(u.cross(v).norm(), u.dot(v));
}

// Leaves hold at most this many faces: below it, testing the triangles costs less than
// descending further.
constexpr std::uint32_t kLeafSize = 4;
// Median splits halve the face count per level, so depth ≤ log2(2³²) + 1; the traversal stack
// holds at most one pending sibling per level.
constexpr std::size_t kStackSize = 72;

}  // namespace

void validate(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) throw MeshError(meshLabel(mesh) + " has no vertices");
  if (mesh.faces.empty()) throw MeshError(meshLabel(mesh) + " has no faces");
  if (mesh.vertices.size() > std::numeric_limits<std::uint32_t>::max()) {
    throw MeshError(meshLabel(mesh) + " has more vertices than 32-bit indices can address");
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    if (!mesh.vertices[i].allFinite()) {
      throw MeshError(meshLabel(mesh) + ": vertex " + std::to_string(i) +
                      " has a non-finite coordinate");
    }
  }
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    for (const std::uint32_t index : mesh.faces[f]) {
      if (index >= mesh.vertices.size()) {
        throw MeshError(meshLabel(mesh) + ": face " + std::to_string(f) + " refers to vertex " +
                        std::to_string(index) + " of " + std::to_string(mesh.vertices.size()));
      }
    }
  }
}

bool isDegenerateFace(const TriangleMesh& mesh, std::size_t face) {
  const auto& f = mesh.faces.at(face);
  if (f[0] == f[1] || f[1] == f[2] || f[2] == f[0]) return true;
  const auto [a, b, c] = corners(mesh, face);
  const double longest_sq =
      std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  // |e1 × e2| ≤ |e1||e2| ≤ longest²; a ratio of 1e-12 is a triangle whose height is a trillionth
  // of its base, collinear within rounding of coordinates of ordinary magnitude.
  return (b - a).cross(c - a).norm() <= 1e-12 * longest_sq;
}

CleanedMesh cleaned(const TriangleMesh& mesh) {
  validate(mesh);
  CleanedMesh out;
  out.mesh.vertices = mesh.vertices;
  out.mesh.name = mesh.name;
  out.mesh.faces.reserve(mesh.faces.size());
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    if (isDegenerateFace(mesh, f)) {
      ++out.degenerate_faces_removed;
    } else {
      out.mesh.faces.push_back(mesh.faces[f]);
    }
  }
  if (out.mesh.faces.empty()) {
    throw MeshError(meshLabel(mesh) + ": all " + std::to_string(mesh.faces.size()) +
                    " faces have zero area");
  }
  return out;
}

MeshBounds bounds(const TriangleMesh& mesh) {
  if (mesh.vertices.empty()) throw MeshError(meshLabel(mesh) + " has no vertices");
  MeshBounds b{mesh.vertices.front(), mesh.vertices.front()};
  for (const auto& v : mesh.vertices) {
    b.min = b.min.cwiseMin(v);
    b.max = b.max.cwiseMax(v);
  }
  return b;
}

TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T) {
  TriangleMesh out = mesh;
  for (auto& v : out.vertices) v = T * v;
  return out;
}

TriangleMesh ellipsoidMesh(const Eigen::Vector3d& semi_axes_mm, int rings, int segments) {
  if (!semi_axes_mm.allFinite() || semi_axes_mm.minCoeff() <= 0.0) {
    throw MeshError("ellipsoid mesh: the semi-axes must be finite and positive");
  }
  if (rings < 2 || segments < 3) throw MeshError("ellipsoid mesh: needs at least 2 rings and 3 segments");
  constexpr double kPi = 3.14159265358979323846;
  TriangleMesh m;
  m.name = "ellipsoid";
  const auto on = [&](double polar, double azimuth) {
    return Eigen::Vector3d(semi_axes_mm.x() * std::sin(polar) * std::cos(azimuth),
                           semi_axes_mm.y() * std::sin(polar) * std::sin(azimuth), semi_axes_mm.z() * std::cos(polar));
  };
  m.vertices.push_back(Eigen::Vector3d(0.0, 0.0, semi_axes_mm.z()));  // north pole: index 0
  for (int r = 1; r < rings; ++r) {
    for (int s = 0; s < segments; ++s) m.vertices.push_back(on(kPi * r / rings, 2.0 * kPi * s / segments));
  }
  m.vertices.push_back(Eigen::Vector3d(0.0, 0.0, -semi_axes_mm.z()));  // south pole: last
  const auto ring = [&](int r, int s) {  // vertex s (mod segments) of inner ring r (1 … rings − 1)
    return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments));
  };
  const auto south = static_cast<std::uint32_t>(m.vertices.size() - 1);
  // Azimuth grows counter-clockwise seen from +z, so (north, s, s+1) is counter-clockwise seen
  // from outside; the bands and the south cap follow the same rule.
  for (int s = 0; s < segments; ++s) m.faces.push_back({0u, ring(1, s), ring(1, s + 1)});
  for (int r = 1; r + 1 < rings; ++r) {
    for (int s = 0; s < segments; ++s) {
      m.faces.push_back({ring(r, s), ring(r + 1, s), ring(r + 1, s + 1)});
      m.faces.push_back({ring(r, s), ring(r + 1, s + 1), ring(r, s + 1)});
    }
  }
  for (int s = 0; s < segments; ++s) m.faces.push_back({south, ring(rings - 1, s + 1), ring(rings - 1, s)});
  return m;
}

Eigen::Vector3d faceNormal(const TriangleMesh& mesh, std::size_t face) {
  if (isDegenerateFace(mesh, face)) return Eigen::Vector3d::Zero();
  const auto [a, b, c] = corners(mesh, face);
  return (b - a).cross(c - a).normalized();
}

bool isClosed(const TriangleMesh& mesh) {
  if (mesh.faces.empty()) return false;
  std::unordered_map<std::uint64_t, int> uses;
  uses.reserve(mesh.faces.size() * 2);
  for (const auto& f : mesh.faces) {
    for (int k = 0; k < 3; ++k) ++uses[edgeKey(f[k], f[(k + 1) % 3])];
  }
  return std::all_of(uses.begin(), uses.end(), [](const auto& e) { return e.second == 2; });
}

double surfaceArea(const TriangleMesh& mesh) {
  double area = 0.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto [a, b, c] = corners(mesh, f);
    area += 0.5 * (b - a).cross(c - a).norm();
  }
  return area;
}

double enclosedVolume(const TriangleMesh& mesh) {
  if (!isClosed(mesh)) {
    throw MeshError(meshLabel(mesh) + " is not closed: its enclosed volume is undefined");
  }
  // Each face with the origin spans a tetrahedron of signed volume a · (b × c) / 6; on a closed
  // surface the parts outside the volume cancel (Gauss's divergence theorem with F = x/3).
  double six_volume = 0.0;
  for (std::size_t f = 0; f < mesh.faces.size(); ++f) {
    const auto [a, b, c] = corners(mesh, f);
    six_volume += a.dot(b.cross(c));
  }
  return six_volume / 6.0;
}

MeshIndex::MeshIndex(const TriangleMesh& mesh) {
  CleanedMesh c = cleaned(mesh);
  mesh_ = std::move(c.mesh);
  degenerate_removed_ = c.degenerate_faces_removed;
  if (mesh_.faces.size() >= std::numeric_limits<std::uint32_t>::max()) {
    throw MeshError(meshLabel(mesh_) + " has more faces than the index addresses");
  }
  closed_ = isClosed(mesh_);
  bounds_ = anatomy::bounds(mesh_);

  const std::size_t n = mesh_.faces.size();
  face_normals_.resize(n);
  std::vector<Eigen::Vector3d> centroids(n);
  order_.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    const auto [a, b, cc] = corners(mesh_, f);
    face_normals_[f] = (b - a).cross(cc - a).normalized();
    centroids[f] = (a + b + cc) / 3.0;
    order_[f] = static_cast<std::uint32_t>(f);
  }
  nodes_.reserve(2 * (n / kLeafSize + 1));
  build(0, static_cast<std::uint32_t>(n), centroids);
  if (closed_) computePseudoNormals();
}

std::uint32_t MeshIndex::build(std::uint32_t begin, std::uint32_t end,
                               const std::vector<Eigen::Vector3d>& centroids) {
  const auto index = static_cast<std::uint32_t>(nodes_.size());
  nodes_.emplace_back();
  Eigen::AlignedBox3d box;
  Eigen::AlignedBox3d centroid_box;
  for (std::uint32_t i = begin; i < end; ++i) {
    const auto [a, b, c] = corners(mesh_, order_[i]);
    box.extend(a).extend(b).extend(c);
    centroid_box.extend(centroids[order_[i]]);
  }
  nodes_[index].box = box;

  const Eigen::Vector3d extent = centroid_box.sizes();
  int axis = 0;
  extent.maxCoeff(&axis);
  if (end - begin <= kLeafSize || extent[axis] <= 0.0) {
    nodes_[index].leaf = true;
    nodes_[index].left = begin;
    nodes_[index].right = end;
    return index;
  }
  // Median split on the widest axis of the centroids: balanced, so the depth stays logarithmic
  // whatever the triangle distribution.
  const std::uint32_t mid = begin + (end - begin) / 2;
  std::nth_element(order_.begin() + begin, order_.begin() + mid, order_.begin() + end,
                   [&](std::uint32_t x, std::uint32_t y) {
                     return centroids[x][axis] < centroids[y][axis];
                   });
  const std::uint32_t left = build(begin, mid, centroids);
  const std::uint32_t right = build(mid, end, centroids);
  nodes_[index].left = left;
  nodes_[index].right = right;
  return index;
}

void MeshIndex::computePseudoNormals() {
  const std::size_t n = mesh_.faces.size();
  vertex_normals_.assign(mesh_.vertices.size(), Eigen::Vector3d::Zero());
  std::unordered_map<std::uint64_t, Eigen::Vector3d> edge_sum;
  edge_sum.reserve(n * 2);
  for (std::size_t f = 0; f < n; ++f) {
    const auto& face = mesh_.faces[f];
    const Eigen::Vector3d& nf = face_normals_[f];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d& here = mesh_.vertices[face[k]];
      const Eigen::Vector3d& next = mesh_.vertices[face[(k + 1) % 3]];
      const Eigen::Vector3d& prev = mesh_.vertices[face[(k + 2) % 3]];
      vertex_normals_[face[k]] += angleBetween(next - here, prev - here) * nf;
      auto [it, inserted] = edge_sum.try_emplace(edgeKey(face[k], face[(k + 1) % 3]), nf);
      if (!inserted) it->second += nf;
    }
  }
  edge_normals_.resize(n);
  for (std::size_t f = 0; f < n; ++f) {
    const auto& face = mesh_.faces[f];
    for (int k = 0; k < 3; ++k) edge_normals_[f][k] = edge_sum[edgeKey(face[k], face[(k + 1) % 3])];
  }
}

ClosestPoint MeshIndex::closestPoint(const Eigen::Vector3d& p) const {
  if (!p.allFinite()) throw std::invalid_argument("closestPoint: the query point is not finite");
  double best_sq = std::numeric_limits<double>::infinity();
  ClosestPoint best;
  std::array<std::uint32_t, kStackSize> stack{};
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (node.box.squaredExteriorDistance(p) >= best_sq) continue;
    if (node.leaf) {
      for (std::uint32_t i = node.left; i < node.right; ++i) {
        const std::uint32_t f = order_[i];
        const auto [a, b, c] = corners(mesh_, f);
        const TriangleClosest tc = closestOnTriangle(p, a, b, c);
        const double d_sq = (tc.point - p).squaredNorm();
        if (d_sq < best_sq) {
          best_sq = d_sq;
          best.point = tc.point;
          best.feature = tc.feature;
          best.face = f;
        }
      }
      continue;
    }
    // Visit the nearer child first (pushed last) so the bound tightens early.
    const double d_left = nodes_[node.left].box.squaredExteriorDistance(p);
    const double d_right = nodes_[node.right].box.squaredExteriorDistance(p);
    const bool left_first = d_left <= d_right;
    const std::uint32_t near_child = left_first ? node.left : node.right;
    const std::uint32_t far_child = left_first ? node.right : node.left;
    const double d_far = left_first ? d_right : d_left;
    const double d_near = left_first ? d_left : d_right;
    if (d_far < best_sq) stack[top++] = far_child;
    if (d_near < best_sq) stack[top++] = near_child;
  }
  best.distance = std::sqrt(best_sq);
  best.normal = face_normals_[best.face];
  return best;
}

std::optional<RayHit> MeshIndex::raycast(const Eigen::Vector3d& origin,
                                         const Eigen::Vector3d& direction, double max_t) const {
  if (!origin.allFinite() || !direction.allFinite()) {
    throw std::invalid_argument("raycast: origin or direction is not finite");
  }
  if (direction.squaredNorm() == 0.0) throw std::invalid_argument("raycast: zero direction");
  if (std::isnan(max_t) || max_t < 0.0) {
    throw std::invalid_argument("raycast: max_t must be a non-negative number");
  }
  double best_t = max_t;
  std::optional<std::uint32_t> best_face;
  std::array<std::uint32_t, kStackSize> stack{};
  std::size_t top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& node = nodes_[stack[--top]];
    if (!rayHitsBox(node.box, origin, direction, best_t)) continue;
    if (node.leaf) {
      for (std::uint32_t i = node.left; i < node.right; ++i) {
        const std::uint32_t f = order_[i];
        const auto [a, b, c] = corners(mesh_, f);
        const std::optional<double> t = rayTriangle(origin, direction, a, b, c);
        if (t && *t >= 0.0 && *t <= best_t) {
          best_t = *t;
          best_face = f;
        }
      }
      continue;
    }
    stack[top++] = node.right;
    stack[top++] = node.left;
  }
  if (!best_face) return std::nullopt;
  return RayHit{origin + best_t * direction, *best_face, best_t, face_normals_[*best_face]};
}

Eigen::Vector3d MeshIndex::pseudoNormal(const ClosestPoint& c) const {
  const auto& face = mesh_.faces[c.face];
  switch (c.feature) {
    case TriangleFeature::Interior: return face_normals_[c.face];
    case TriangleFeature::Edge01: return edge_normals_[c.face][0];
    case TriangleFeature::Edge12: return edge_normals_[c.face][1];
    case TriangleFeature::Edge20: return edge_normals_[c.face][2];
    case TriangleFeature::Vertex0: return vertex_normals_[face[0]];
    case TriangleFeature::Vertex1: return vertex_normals_[face[1]];
    case TriangleFeature::Vertex2: return vertex_normals_[face[2]];
  }
  return face_normals_[c.face];
}

void MeshIndex::checkClosed(const char* what) const {
  if (!closed_) {
    throw MeshError(std::string(what) + ": " + meshLabel(mesh_) +
                    " is not closed, so inside and outside are undefined");
  }
}

bool MeshIndex::contains(const Eigen::Vector3d& p) const {
  checkClosed("contains");
  return signedDistance(p) <= 0.0;
}

double MeshIndex::signedDistance(const Eigen::Vector3d& p) const {
  checkClosed("signedDistance");
  return signedDistance(p, closestPoint(p));
}

double MeshIndex::signedDistance(const Eigen::Vector3d& p, const ClosestPoint& c) const {
  checkClosed("signedDistance");
  if (c.distance == 0.0) return 0.0;
  const bool inside = (p - c.point).dot(pseudoNormal(c)) <= 0.0;
  return inside ? -c.distance : c.distance;
}

Eigen::Vector3d MeshIndex::outwardNormal(const ClosestPoint& c) const {
  checkClosed("outwardNormal");
  const Eigen::Vector3d n = pseudoNormal(c);
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : face_normals_[c.face];
}

}  // namespace cathnav::anatomy
