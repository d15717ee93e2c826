#pragma once
// The chamber wall the catheter tip cannot cross. A ChamberSurface describes the wall at rest
// in its own chamber frame; the plant moves and scales it with heart and breathing. The
// ellipsoid is the default; a triangle mesh (a 3D Slicer segmentation) can replace it.
#include <Eigen/Core>
#include <memory>
#include <string>

#include "cathnav/anatomy/triangle_mesh.hpp"

namespace cathnav::sim {

struct WallPoint {
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();         ///< nearest point on the wall
  Eigen::Vector3d outward_normal = Eigen::Vector3d::UnitX();  ///< unit, pointing out of the chamber
  double signed_distance_mm = 0.0;                            ///< query point to wall, < 0 inside
};

class ChamberSurface {
 public:
  virtual ~ChamberSurface() = default;
  /// Nearest wall point to `p_chamber_mm` (chamber frame), with the signed distance.
  virtual WallPoint nearestWallPoint(const Eigen::Vector3d& p_chamber_mm) const = 0;
  /// Where the ray from the chamber origin along `direction` meets the wall.
  virtual Eigen::Vector3d wallPointAlong(const Eigen::Vector3d& direction) const = 0;
  /// Outward unit normal at a point on the wall.
  virtual Eigen::Vector3d outwardNormalAt(const Eigen::Vector3d& wall_point_mm) const = 0;
  virtual bool contains(const Eigen::Vector3d& p_chamber_mm) const = 0;
  /// A cheap lower bound on the distance from an inside point to the wall (0 if unknown or
  /// outside), so that points far from the wall skip the nearest-point search.
  virtual double clearanceLowerBound(const Eigen::Vector3d& /*p_chamber_mm*/) const { return 0.0; }
};

/// Axis-aligned ellipsoid x²/a² + y²/b² + z²/c² = 1 in the chamber frame.
class EllipsoidChamber final : public ChamberSurface {
 public:
  explicit EllipsoidChamber(const Eigen::Vector3d& semi_axes_mm);

  WallPoint nearestWallPoint(const Eigen::Vector3d& p_chamber_mm) const override;
  Eigen::Vector3d wallPointAlong(const Eigen::Vector3d& direction) const override;
  Eigen::Vector3d outwardNormalAt(const Eigen::Vector3d& wall_point_mm) const override;
  bool contains(const Eigen::Vector3d& p_chamber_mm) const override;
  double clearanceLowerBound(const Eigen::Vector3d& p_chamber_mm) const override;

  const Eigen::Vector3d& semiAxes() const { return semi_axes_mm_; }

 private:
  Eigen::Vector3d semi_axes_mm_;
};

/// A closed, outward-wound triangle mesh in the chamber frame (mm), e.g. a right atrium
/// segmented in 3D Slicer and exported as STL/OBJ/PLY. The chamber frame's origin must be inside
/// it: landmark directions are rays from there, and a ball round it gives the cheap clearance
/// bound that lets points far from the wall skip the search.
class MeshChamber final : public ChamberSurface {
 public:
  /// Throws anatomy::MeshError for an open mesh or one whose inside does not hold the origin.
  explicit MeshChamber(const anatomy::TriangleMesh& mesh_chamber_mm);

  WallPoint nearestWallPoint(const Eigen::Vector3d& p_chamber_mm) const override;
  Eigen::Vector3d wallPointAlong(const Eigen::Vector3d& direction) const override;
  Eigen::Vector3d outwardNormalAt(const Eigen::Vector3d& wall_point_mm) const override;
  bool contains(const Eigen::Vector3d& p_chamber_mm) const override;
  double clearanceLowerBound(const Eigen::Vector3d& p_chamber_mm) const override;

  const anatomy::MeshIndex& index() const { return index_; }
  /// Distance from the chamber origin to the wall (the inscribed ball's radius about it).
  double originClearance_mm() const { return origin_clearance_mm_; }

 private:
  anatomy::MeshIndex index_;
  double origin_clearance_mm_ = 0.0;
};

/// A named anatomical target ON the wall (chamber frame, at rest).
struct Landmark {
  std::string name;
  Eigen::Vector3d wall_point_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d outward_normal = Eigen::Vector3d::UnitX();
};

}  // namespace cathnav::sim
