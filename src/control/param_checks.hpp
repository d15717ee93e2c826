#pragma once
// Private helpers of the control layer: parameter checks that name the offending field.
#include <cmath>
#include <stdexcept>
#include <string>

#include "cathnav/common/numbers.hpp"

namespace cathnav::control::detail {

[[noreturn]] inline void badParam(const char* field, const std::string& why, double value) {
  throw std::invalid_argument(std::string(field) + " " + why + " (got " + std::to_string(value) + ")");
}
inline void requireFinite(double v, const char* field) {
  if (!std::isfinite(v)) badParam(field, "must be set to a finite value", v);
}
inline void requirePositive(double v, const char* field) {
  requireFinite(v, field);
  if (!(v > 0.0)) badParam(field, "must be > 0", v);
}
inline void requireNonNegative(double v, const char* field) {
  requireFinite(v, field);
  if (v < 0.0) badParam(field, "must be >= 0", v);
}
inline void requireInRange(double v, double lo, double hi, const char* field) {
  requireFinite(v, field);
  if (v < lo || v > hi) badParam(field, "must lie in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]", v);
}
inline void requirePositiveInt(int v, const char* field) {
  if (v <= 0) badParam(field, "must be a positive integer", static_cast<double>(v));
}
inline void requireLess(double lo, double hi, const char* lo_field, const char* hi_field) {
  requireFinite(lo, lo_field);
  requireFinite(hi, hi_field);
  if (!(lo < hi)) badParam(lo_field, std::string("must be < ") + hi_field + " = " + std::to_string(hi), lo);
}

using cathnav::kDegToRad;
using cathnav::kPi;
using cathnav::kRadToDeg;

}  // namespace cathnav::control::detail
