#pragma once
// Triangle meshes of patient anatomy (vessel and heart segmentations) and the geometric queries
// the simulator and the navigator need on them: closest point, ray casts, inside/outside and
// signed distance. Units are millimetres; coordinates are in the mesh's own frame (the image
// frame of the segmentation) until transformed() moves them, e.g. into the tracker frame.
//
// Winding convention: a closed mesh is "consistently wound" when every face is
// counter-clockwise seen from outside, so that (v1 − v0) × (v2 − v0) points out of the volume.
// Face normals, enclosedVolume()'s sign and MeshIndex::contains() rely on it.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace cathnav::anatomy {

/// A mesh that cannot be used: empty, bad indices, non-finite coordinates, or an operation that
/// needs a closed surface asked of an open one. The message says which.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An indexed triangle mesh (millimetres).
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<std::uint32_t, 3>> faces;
  std::string name;
};

/// Axis-aligned bounds of the vertices.
struct MeshBounds {
  Eigen::Vector3d min = Eigen::Vector3d::Zero();
  Eigen::Vector3d max = Eigen::Vector3d::Zero();
};

/// A validated copy of a mesh with its degenerate faces removed, and how many there were.
struct CleanedMesh {
  TriangleMesh mesh;
  std::size_t degenerate_faces_removed = 0;
};

/// Throws MeshError (with the mesh name) if the mesh has no vertices or no faces, a face index
/// is out of range, or a vertex coordinate is not finite.
void validate(const TriangleMesh& mesh);

/// True when the face has (numerically) zero area: a repeated vertex index, or a cross product
/// of its edges no larger than 1e-12 times the square of its longest edge (collinear corners).
/// Such a face has no normal and adds nothing to area, volume or the closest-point distance.
bool isDegenerateFace(const TriangleMesh& mesh, std::size_t face);

/// validate(), then a copy without degenerate faces (vertices are kept, so indices stay valid).
/// Throws MeshError if no face is left.
CleanedMesh cleaned(const TriangleMesh& mesh);

/// Bounds of the vertices; throws MeshError for a mesh without vertices.
MeshBounds bounds(const TriangleMesh& mesh);

/// The mesh with every vertex mapped through T (T_new_old); faces and name unchanged. A rigid
/// transform keeps the winding, so outward normals stay outward.
TriangleMesh transformed(const TriangleMesh& mesh, const Eigen::Isometry3d& T);

/// The ellipsoid x²/a² + y²/b² + z²/c² = 1 about the origin as a closed, outward-wound mesh of
/// `rings` latitude bands (≥ 2) and `segments` meridians (≥ 3): two poles on ±z and
/// (rings − 1)·segments vertices in between, every vertex on the surface. The simulator's
/// default chamber as an anatomy mesh (`cathnav-cli anatomy chamber-mesh`, the screenshot tour),
/// so the mesh workflow can be tried without a segmentation. Throws MeshError for semi-axes
/// that are not finite and positive, or too few rings or segments.
TriangleMesh ellipsoidMesh(const Eigen::Vector3d& semi_axes_mm, int rings, int segments);

/// Unit normal (v1 − v0) × (v2 − v0) / |…| of a face; zero for a degenerate face.
Eigen::Vector3d faceNormal(const TriangleMesh& mesh, std::size_t face);

/// True when every undirected edge is shared by exactly two faces (a watertight, manifold-edged
/// surface). Faces are taken as given (run cleaned() first to drop degenerate ones).
bool isClosed(const TriangleMesh& mesh);

/// Sum of the face areas (mm²).
double surfaceArea(const TriangleMesh& mesh);

/// Enclosed volume (mm³) by the divergence theorem: Σ v0 · (v1 × v2) / 6 over the faces.
/// Positive for a consistently wound (outward) closed mesh, negative if wound inward.
/// Throws MeshError if the mesh is not closed (the sum would depend on the origin).
double enclosedVolume(const TriangleMesh& mesh);

/// Which part of a triangle the closest point lies on; the sign of a signed distance is taken
/// from the pseudo-normal of that feature.
enum class TriangleFeature : std::uint8_t {
  Interior,
  Edge01,
  Edge12,
  Edge20,
  Vertex0,
  Vertex1,
  Vertex2,
};

struct ClosestPoint {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  /// Unit normal of the face the point lies on (outward for a consistently wound closed mesh).
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  std::size_t face = 0;
  double distance = 0.0;
  TriangleFeature feature = TriangleFeature::Interior;
};

struct RayHit {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  std::size_t face = 0;
  /// Distance along the ray in units of |direction| (the ray is origin + t·direction).
  double t = 0.0;
  /// Unit face normal as wound (not flipped towards the ray).
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
};

/// A mesh with an axis-aligned bounding-volume hierarchy over its faces, built once, for queries
/// in O(log n) typical time (the simulator asks them every step, ~1 kHz, of meshes with ~10⁵
/// faces). The mesh is the cleaned() copy of the one given: face indices in results refer to
/// mesh(), not to the input, when degenerate faces were dropped.
class MeshIndex {
 public:
  /// Throws MeshError as validate() and cleaned() do.
  explicit MeshIndex(const TriangleMesh& mesh);

  const TriangleMesh& mesh() const { return mesh_; }
  std::size_t degenerateFacesRemoved() const { return degenerate_removed_; }
  /// isClosed(mesh()), computed once.
  bool closed() const { return closed_; }
  const MeshBounds& bounds() const { return bounds_; }

  /// Nearest point of the surface to p (any face on a tie). Throws std::invalid_argument for a
  /// non-finite p.
  ClosestPoint closestPoint(const Eigen::Vector3d& p) const;

  /// Nearest intersection of the ray origin + t·direction, 0 ≤ t ≤ max_t, with any face, from
  /// either side (Möller & Trumbore 1997). Throws std::invalid_argument for a zero or non-finite
  /// direction or a non-finite origin.
  std::optional<RayHit> raycast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                double max_t = std::numeric_limits<double>::infinity()) const;

  /// Whether p is inside a closed mesh. Method: the sign of (p − c) · n where c is the closest
  /// point and n the angle-weighted pseudo-normal of the feature c lies on — the face normal
  /// inside a face, the sum of the two face normals on an edge, the angle-weighted sum of the
  /// incident face normals at a vertex (Bærentzen & Aanæs 2005, who prove the sign is exact for
  /// a closed, consistently wound manifold). Chosen over ray parity because it needs the
  /// closest point the simulator computes anyway, and has no failure cases for rays grazing
  /// edges or vertices that parity tests must detect and retry. A point on the surface
  /// (distance 0) counts as inside. Throws MeshError if the mesh is not closed.
  bool contains(const Eigen::Vector3d& p) const;

  /// Distance to the surface, negative inside (sign as contains()). Throws MeshError if the mesh
  /// is not closed.
  double signedDistance(const Eigen::Vector3d& p) const;

  /// The unit outward normal at a closest point: the angle-weighted pseudo-normal of the feature
  /// it lies on (a face's normal inside the face; averaged across edges and vertices, so it
  /// turns smoothly round them — what a contact model pushing the tip back needs). Throws
  /// MeshError if the mesh is not closed.
  Eigen::Vector3d outwardNormal(const ClosestPoint& c) const;
  /// Signed distance of p from its closest point c (as signedDistance(p), without searching
  /// again). Throws MeshError if the mesh is not closed.
  double signedDistance(const Eigen::Vector3d& p, const ClosestPoint& c) const;

 private:
  struct Node {
    Eigen::AlignedBox3d box;
    std::uint32_t left = 0;   // inner: index of the first child; leaf: first face in order_
    std::uint32_t right = 0;  // inner: index of the second child; leaf: one past the last face
    bool leaf = false;
  };

  std::uint32_t build(std::uint32_t begin, std::uint32_t end,
                      const std::vector<Eigen::Vector3d>& centroids);
  void computePseudoNormals();
  Eigen::Vector3d pseudoNormal(const ClosestPoint& c) const;
  void checkClosed(const char* what) const;

  TriangleMesh mesh_;
  std::size_t degenerate_removed_ = 0;
  bool closed_ = false;
  MeshBounds bounds_;
  std::vector<Node> nodes_;
  std::vector<std::uint32_t> order_;  // face indices, leaves refer to ranges of it
  std::vector<Eigen::Vector3d> face_normals_;
  std::vector<Eigen::Vector3d> vertex_normals_;                // angle-weighted, closed meshes
  std::vector<std::array<Eigen::Vector3d, 3>> edge_normals_;  // per face, edges 01, 12, 20
};

}  // namespace cathnav::anatomy
