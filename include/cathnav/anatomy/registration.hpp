#pragma once
// Point-based rigid registration from paired landmarks: the anatomy mesh's frame (the image
// frame of the segmentation, "moving") to the Aurora tracker frame ("fixed"), in millimetres.
// Naming as in model/frames.hpp: T_fixed_moving takes moving coordinates to fixed coordinates.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <string>
#include <vector>

namespace cathnav::anatomy {

struct RigidRegistration {
  Eigen::Isometry3d T_fixed_moving = Eigen::Isometry3d::Identity();
  /// Fiducial registration error: RMS over the pairs of |T·moving_i − fixed_i| (mm).
  double fre_rms_mm = 0.0;
  /// |T·moving_i − fixed_i| per pair, in the order given (mm).
  std::vector<double> residuals_mm;
};

/// The configuration is rejected as (nearly) collinear when the second singular value of the
/// centred 3×N point matrix is below this fraction of the first. The rotation about the points'
/// principal axis is fixed only by their spread across it (σ₂); a landmark error δ then turns
/// it by about δ/σ₂. At σ₂/σ₁ = 10⁻³ an error of a thousandth of the configuration's extent —
/// 0.1 mm on landmarks 100 mm apart, below the Aurora's accuracy — already turns it by about a
/// radian, so such a registration would not mean anything.
inline constexpr double kMinSpreadRatio = 1e-3;

/// Least-squares rigid transform with fixed_i ≈ T·moving_i (Umeyama 1991, through
/// Eigen::umeyama without scaling), a proper rotation (det +1). Throws std::invalid_argument
/// for fewer than 3 pairs, different counts, a non-finite coordinate, coincident points or a
/// (nearly) collinear configuration of either set (see kMinSpreadRatio).
RigidRegistration registerPairedPoints(const std::vector<Eigen::Vector3d>& moving,
                                       const std::vector<Eigen::Vector3d>& fixed);

/// Target registration error: RMS of |T·moving_i − fixed_i| over points not used in the fit
/// (mm). Throws std::invalid_argument for empty or different-length lists or non-finite points.
double targetRegistrationError(const RigidRegistration& registration,
                               const std::vector<Eigen::Vector3d>& moving_targets,
                               const std::vector<Eigen::Vector3d>& fixed_targets);

/// A registration as text lines `key = value` (TOML-compatible), numbers with 17 significant
/// digits so parseRegistrationText() gives back exactly the same doubles:
///   rotation_row_0 = [r00, r01, r02]   (and rows 1, 2)
///   translation_mm = [tx, ty, tz]
///   fre_rms_mm = f
///   point_count = n
///   residuals_mm = [e1, …, en]
std::string registrationText(const RigidRegistration& registration);

/// Inverse of registrationText(). Blank lines and lines starting with '#' are skipped. Throws
/// std::invalid_argument naming the line (number and text) for: a malformed line, an unknown or
/// repeated key, a number that does not parse or is not finite, a vector of the wrong length;
/// and naming the key for one that is missing, a rotation that is not orthonormal with det +1
/// (within 1e-9), or residuals_mm whose length is not point_count.
RigidRegistration parseRegistrationText(const std::string& text);

}  // namespace cathnav::anatomy
