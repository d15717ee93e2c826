#pragma once
// Forward and differential kinematics of the constant-curvature distal shaft (thesis §2.3).
// Frames: O0/O1 is the shaft base (z along the undeflected shaft), O4 the end of the bending
// section, O6 the tip (ablation cap centre). All lengths in mm, angles in radians.
//
// Physical domain of the deflection: θ3 ∈ [−π/2, 3π/2]. θ3 = π/2 is straight, θ3 ↓ −π/2 bends
// one way until O4 touches O1, θ3 ↑ 3π/2 is the mirror bend (see mirrorConfiguration). The
// formulas stay smooth outside that range (the estimator may probe there) but d4 < 0 there.
// Printed-formula issues found while implementing this file are listed in docs/model.md.
#include <array>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cathnav/common/numbers.hpp"
#include "cathnav/model/types.hpp"

namespace cathnav::model {

using cathnav::kHalfPi;
using cathnav::kPi;
inline constexpr double kMinPhysicalTheta3 = -kHalfPi;
inline constexpr double kMaxPhysicalTheta3 = 3.0 * kHalfPi;

/// Throws std::invalid_argument unless L > 0 and d7 ≥ 0 (both finite).
void validateCatheterParams(const CatheterParams& cat);

/// (2.11) chord O1→O4 of the bent section, d4 = L cos θ3 / (π/2 − θ3); equals L at θ3 = π/2
/// (removable singularity) and is evaluated there without loss of precision.
double chordLength(double bending_length_mm, double theta3_rad);
/// ∂d4/∂θ3, also exact through θ3 = π/2 (where it is 0).
double chordLengthDerivative(double bending_length_mm, double theta3_rad);

/// Closed form (2.2)/(3.7): position of O6 in the O0 frame.
Eigen::Vector3d tipPosition(const CatheterParams& cat, const ShaftJoints& q);
/// Position of O4 (end of the bending section) in the O0 frame.
Eigen::Vector3d bendEndPosition(const CatheterParams& cat, const ShaftJoints& q);
/// Closed form T_0^7 of (2.2) (rotation and position of the tip frame). The tip axis (unit
/// vector O4→O6) is the *y* column of the rotation, a consequence of α6 = π/2 in table 2.2.
Eigen::Isometry3d tipPose(const CatheterParams& cat, const ShaftJoints& q);
/// The same transform composed link by link from the D-H table 2.2 (θ5 = π/2 − θ3, θ6 = π − θ2).
Eigen::Isometry3d tipPoseDenavitHartenberg(const CatheterParams& cat, const ShaftJoints& q);
/// Unit vector O4→O6 in the O0 frame: (cθ2 s2θ3, sθ2 s2θ3, −c2θ3).
Eigen::Vector3d tipDirection(const ShaftJoints& q);

/// One row of a D-H table, standard convention: A_i = Rz(θ)·Tz(d)·Tx(a)·Rx(α).
struct DenavitHartenbergLink {
  double a_mm = 0.0;
  double alpha_rad = 0.0;
  double d_mm = 0.0;
  double theta_rad = 0.0;
};
enum class DhTableVersion {
  Corrected,  ///< d7 belongs to link 6 (reproduces the position and rotation printed in (2.2))
  AsPrinted,  ///< table 2.2 exactly as printed: link 7 translates d7 along z6, off the tip axis
};
/// Table 2.2 evaluated at q (joint coupling θ5 = π/2 − θ3, θ6 = π − θ2, d4 from (2.11)).
std::array<DenavitHartenbergLink, 7> denavitHartenbergTable(const CatheterParams& cat, const ShaftJoints& q,
                                                            DhTableVersion version = DhTableVersion::Corrected);
Eigen::Isometry3d denavitHartenbergTransform(const DenavitHartenbergLink& link);
/// Product A_1 ⋯ A_7 of a table.
Eigen::Isometry3d composeDenavitHartenberg(const std::array<DenavitHartenbergLink, 7>& table);

/// (2.12) analytic position Jacobian ∂p/∂[d1, θ2, θ3].
Eigen::Matrix3d positionJacobian(const CatheterParams& cat, const ShaftJoints& q);
/// (2.13) orientation Jacobian (rank ≤ 2, Corollary 2): the angular velocity of the tip frame
/// of (2.2), expressed in O0, per unit [ḋ1, θ̇2, θ̇3]. The printed matrix is correct.
Eigen::Matrix3d orientationJacobian(const ShaftJoints& q);

/// Radial distance r of the tip from the shaft axis, signed (negative: on the far side of the
/// axis from the bending direction): r = d4 cθ3 + d7 s2θ3, the left side of (2.14).
double radialReach(const CatheterParams& cat, double theta3_rad);
/// ∂r/∂θ3, the left side of (2.15).
double radialReachDerivative(const CatheterParams& cat, double theta3_rad);
/// Axial tip coordinate for d1 = 0: z = d4 sθ3 − d7 c2θ3.
double axialReach(const CatheterParams& cat, double theta3_rad);
/// ∂z/∂θ3.
double axialReachDerivative(const CatheterParams& cat, double theta3_rad);
/// det J_p = −r·∂r/∂θ3 (independent of d1 and θ2).
double positionJacobianDeterminant(const CatheterParams& cat, const ShaftJoints& q);

/// A deflection at which J_p is singular. Both flags may hold at once (e.g. θ3 = −π/2 when
/// d7 = 0).
struct SingularDeflection {
  double theta3_rad = 0.0;
  bool tip_on_shaft_axis = false;        ///< r = 0: θ2 does not move the tip ((2.14) alone)
  bool radial_reach_stationary = false;  ///< ∂r/∂θ3 = 0: a fold of the workspace ((2.15) alone)
};
/// Every θ3 in [−π/2, 3π/2] with det J_p = 0, sorted ascending, accurate to ~1e-12 rad.
/// Throws std::invalid_argument for invalid parameters.
std::vector<SingularDeflection> singularDeflections(const CatheterParams& cat);

/// The second configuration that reaches the same tip position on a symmetric bidirectional
/// catheter: (θ2 + π, π − θ3). (§2.3.4 prints "−θ3", which is the mirror of the deflection
/// angle θ = π/2 − θ3, not of θ3; see docs/model.md.)
ShaftJoints mirrorConfiguration(const ShaftJoints& q);

}  // namespace cathnav::model
