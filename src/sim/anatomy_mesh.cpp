#include "cathnav/sim/anatomy.hpp"

#include <algorithm>
#include <stdexcept>

namespace cathnav::sim {

MeshChamber::MeshChamber(const anatomy::TriangleMesh& mesh_chamber_mm) : index_(mesh_chamber_mm) {
  const std::string label = mesh_chamber_mm.name.empty() ? std::string("the chamber mesh") : "chamber mesh '" + mesh_chamber_mm.name + "'";
  if (!index_.closed()) {
    throw anatomy::MeshError(label + " is not closed: the wall must enclose the chamber (fill its holes in 3D Slicer)");
  }
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const anatomy::ClosestPoint c = index_.closestPoint(origin);
  if (index_.signedDistance(origin, c) >= 0.0) {
    throw anatomy::MeshError(label + " does not contain the chamber origin (0, 0, 0): centre the mesh on the chamber, "
                             "or its faces are wound inwards");
  }
  origin_clearance_mm_ = c.distance;
}

WallPoint MeshChamber::nearestWallPoint(const Eigen::Vector3d& p) const {
  const anatomy::ClosestPoint c = index_.closestPoint(p);
  WallPoint w;
  w.point_mm = c.point;
  w.outward_normal = index_.outwardNormal(c);
  w.signed_distance_mm = index_.signedDistance(p, c);
  return w;
}

Eigen::Vector3d MeshChamber::wallPointAlong(const Eigen::Vector3d& direction) const {
  if (!(direction.norm() > 0.0) || !direction.allFinite()) throw std::invalid_argument("MeshChamber: zero direction");
  // The first wall crossing from the origin (inside) along the ray: the wall that direction sees.
  const auto hit = index_.raycast(Eigen::Vector3d::Zero(), direction.normalized());
  if (!hit) throw anatomy::MeshError("MeshChamber: the ray from the chamber origin leaves the mesh without meeting a wall");
  return hit->point;
}

Eigen::Vector3d MeshChamber::outwardNormalAt(const Eigen::Vector3d& wall_point_mm) const {
  return index_.outwardNormal(index_.closestPoint(wall_point_mm));
}

bool MeshChamber::contains(const Eigen::Vector3d& p) const { return index_.contains(p); }

double MeshChamber::clearanceLowerBound(const Eigen::Vector3d& p) const {
  // The ball of radius origin_clearance about the origin is inside the wall, so a point inside
  // that ball is at least origin_clearance − |p| from the wall.
  return std::max(0.0, origin_clearance_mm_ - p.norm());
}

}  // namespace cathnav::sim
