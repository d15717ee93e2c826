#pragma once
// Numeric constants shared by every layer (π and its kin, angle conversions, a quiet NaN) and
// the one angle wrap: one definition each instead of one per source file, which also lets a
// unity build put those files into one translation unit.
#include <cmath>
#include <limits>

namespace cathnav {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kHalfPi = kPi / 2.0;
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;
inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// `a` wrapped into [−π, π] (the nearest representative of a modulo 2π).
inline double wrapToPi(double a) { return std::remainder(a, kTwoPi); }

}  // namespace cathnav
