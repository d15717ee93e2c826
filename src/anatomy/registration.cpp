#include "cathnav/anatomy/registration.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <iterator>
#include <locale>
#include <map>
#include <sstream>
#include <stdexcept>

namespace cathnav::anatomy {
namespace {

void requireFinite(const std::vector<Eigen::Vector3d>& points, const char* which) {
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite()) {
      throw std::invalid_argument(std::string(which) + " point " + std::to_string(i) +
                                  " has a non-finite coordinate");
    }
  }
}

Eigen::Matrix3Xd asMatrix(const std::vector<Eigen::Vector3d>& points) {
  Eigen::Matrix3Xd m(3, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) m.col(static_cast<Eigen::Index>(i)) = points[i];
  return m;
}

// The singular values of the centred 3×N matrix X are the square roots of the eigenvalues of
// the 3×3 scatter matrix X·Xᵀ, which is cheaper to decompose than X itself.
void requireSpread(const Eigen::Matrix3Xd& points, const char* which) {
  const Eigen::Matrix3Xd centred = points.colwise() - points.rowwise().mean();
  const Eigen::Matrix3d scatter = centred * centred.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(scatter, Eigen::EigenvaluesOnly);
  // Ascending eigenvalues; rounding can make the smallest slightly negative.
  const double sigma1 = std::sqrt(std::max(0.0, solver.eigenvalues()[2]));
  const double sigma2 = std::sqrt(std::max(0.0, solver.eigenvalues()[1]));
  if (!(sigma1 > 0.0)) {
    throw std::invalid_argument(std::string(which) + " points all coincide");
  }
  if (sigma2 < kMinSpreadRatio * sigma1) {
    std::ostringstream msg;
    msg << which << " points are (nearly) collinear: singular values " << sigma1 << " and "
        << sigma2 << " mm, ratio below " << kMinSpreadRatio
        << " leaves the rotation about their line undetermined";
    throw std::invalid_argument(msg.str());
  }
}

std::vector<double> residuals(const Eigen::Isometry3d& T, const std::vector<Eigen::Vector3d>& moving,
                              const std::vector<Eigen::Vector3d>& fixed) {
  std::vector<double> r(moving.size());
  for (std::size_t i = 0; i < moving.size(); ++i) r[i] = (T * moving[i] - fixed[i]).norm();
  return r;
}

double rms(const std::vector<double>& values) {
  double sum_sq = 0.0;
  for (const double v : values) sum_sq += v * v;
  return std::sqrt(sum_sq / static_cast<double>(values.size()));
}

// ---- text form -------------------------------------------------------------------------------

std::string trim(const std::string& s) {
  std::size_t b = 0;
  std::size_t e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return s.substr(b, e - b);
}

struct Line {
  std::size_t number = 0;
  std::string text;
  std::string value;
};

[[noreturn]] void badLine(const Line& line, const std::string& why) {
  throw std::invalid_argument("registration text line " + std::to_string(line.number) + " ('" +
                              line.text + "'): " + why);
}

double parseNumber(const std::string& token, const Line& line) {
  std::istringstream in(token);
  in.imbue(std::locale::classic());
  double value = 0.0;
  in >> value;
  if (in.fail() || !(in >> std::ws).eof() || token.empty()) {
    badLine(line, "'" + token + "' is not a number");
  }
  if (!std::isfinite(value)) badLine(line, "'" + token + "' is not finite");
  return value;
}

std::vector<double> parseList(const Line& line) {
  const std::string& v = line.value;
  if (v.size() < 2 || v.front() != '[' || v.back() != ']') {
    badLine(line, "expected a list in brackets [a, b, ...]");
  }
  const std::string inner = trim(v.substr(1, v.size() - 2));
  std::vector<double> out;
  if (inner.empty()) return out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = inner.find(',', start);
    out.push_back(parseNumber(trim(inner.substr(start, comma - start)), line));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

Eigen::Vector3d parseVector3(const Line& line) {
  const std::vector<double> v = parseList(line);
  if (v.size() != 3) badLine(line, "expected 3 numbers, found " + std::to_string(v.size()));
  return {v[0], v[1], v[2]};
}

std::size_t parseCount(const Line& line) {
  const std::string& v = line.value;
  if (v.empty() || v.size() > 9 ||
      !std::all_of(v.begin(), v.end(), [](unsigned char c) { return std::isdigit(c) != 0; })) {
    badLine(line, "expected a non-negative whole number");
  }
  return static_cast<std::size_t>(std::stoul(v));
}

}  // namespace

RigidRegistration registerPairedPoints(const std::vector<Eigen::Vector3d>& moving,
                                       const std::vector<Eigen::Vector3d>& fixed) {
  if (moving.size() != fixed.size()) {
    throw std::invalid_argument("registration needs paired points: " +
                                std::to_string(moving.size()) + " moving and " +
                                std::to_string(fixed.size()) + " fixed");
  }
  if (moving.size() < 3) {
    throw std::invalid_argument("registration needs at least 3 point pairs, got " +
                                std::to_string(moving.size()));
  }
  requireFinite(moving, "moving");
  requireFinite(fixed, "fixed");
  const Eigen::Matrix3Xd src = asMatrix(moving);
  const Eigen::Matrix3Xd dst = asMatrix(fixed);
  requireSpread(src, "moving");
  requireSpread(dst, "fixed");

  // Umeyama (1991), "Least-squares estimation of transformation parameters between two point
  // patterns", IEEE TPAMI 13(4): the SVD of the cross-covariance with the sign correction that
  // keeps det R = +1 (no reflection) even for noisy or planar configurations.
  const Eigen::Matrix4d m = Eigen::umeyama(src, dst, false);
  RigidRegistration out;
  out.T_fixed_moving.linear() = m.topLeftCorner<3, 3>();
  out.T_fixed_moving.translation() = m.topRightCorner<3, 1>();
  const double det = out.T_fixed_moving.linear().determinant();
  if (!(std::abs(det - 1.0) < 1e-9)) {
    throw std::invalid_argument("registration produced no proper rotation (det " +
                                std::to_string(det) + ")");
  }
  out.residuals_mm = residuals(out.T_fixed_moving, moving, fixed);
  out.fre_rms_mm = rms(out.residuals_mm);
  return out;
}

double targetRegistrationError(const RigidRegistration& registration,
                               const std::vector<Eigen::Vector3d>& moving_targets,
                               const std::vector<Eigen::Vector3d>& fixed_targets) {
  if (moving_targets.empty() || moving_targets.size() != fixed_targets.size()) {
    throw std::invalid_argument("target registration error needs the same nonzero number of " +
                                std::string("moving and fixed targets, got ") +
                                std::to_string(moving_targets.size()) + " and " +
                                std::to_string(fixed_targets.size()));
  }
  requireFinite(moving_targets, "moving target");
  requireFinite(fixed_targets, "fixed target");
  return rms(residuals(registration.T_fixed_moving, moving_targets, fixed_targets));
}

std::string registrationText(const RigidRegistration& registration) {
  std::ostringstream out;
  out.imbue(std::locale::classic());
  // 17 significant digits identify every double uniquely (IEEE 754 binary64, max_digits10).
  out.precision(17);
  const auto list = [&out](const auto& values, Eigen::Index n) {
    out << '[';
    for (Eigen::Index i = 0; i < n; ++i) out << (i == 0 ? "" : ", ") << values[i];
    out << "]\n";
  };
  const Eigen::Matrix3d R = registration.T_fixed_moving.linear();
  const Eigen::Vector3d t = registration.T_fixed_moving.translation();
  out << "# CathNav rigid registration: fixed = R * moving + t (millimetres)\n";
  for (int r = 0; r < 3; ++r) {
    const Eigen::Vector3d row = R.row(r).transpose();
    out << "rotation_row_" << r << " = ";
    list(row, 3);
  }
  out << "translation_mm = ";
  list(t, 3);
  out << "fre_rms_mm = " << registration.fre_rms_mm << '\n';
  out << "point_count = " << registration.residuals_mm.size() << '\n';
  out << "residuals_mm = ";
  list(registration.residuals_mm, static_cast<Eigen::Index>(registration.residuals_mm.size()));
  return out.str();
}

RigidRegistration parseRegistrationText(const std::string& text) {
  static const char* const kKeys[] = {"rotation_row_0", "rotation_row_1", "rotation_row_2",
                                      "translation_mm", "fre_rms_mm",     "point_count",
                                      "residuals_mm"};
  std::map<std::string, Line> lines;
  std::istringstream in(text);
  std::string raw;
  std::size_t number = 0;
  while (std::getline(in, raw)) {
    ++number;
    const std::string content = trim(raw);
    if (content.empty() || content.front() == '#') continue;
    Line line{number, content, {}};
    const std::size_t eq = content.find('=');
    if (eq == std::string::npos) badLine(line, "expected 'key = value'");
    const std::string key = trim(content.substr(0, eq));
    line.value = trim(content.substr(eq + 1));
    if (std::find(std::begin(kKeys), std::end(kKeys), key) == std::end(kKeys)) {
      badLine(line, "unknown key '" + key + "'");
    }
    if (!lines.emplace(key, line).second) badLine(line, "repeated key '" + key + "'");
  }
  for (const char* key : kKeys) {
    if (lines.count(key) == 0) {
      throw std::invalid_argument(std::string("registration text: missing key '") + key + "'");
    }
  }

  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    R.row(r) = parseVector3(lines.at("rotation_row_" + std::to_string(r))).transpose();
  }
  const double orthonormality = (R.transpose() * R - Eigen::Matrix3d::Identity()).norm();
  if (!(orthonormality <= 1e-9) || !(std::abs(R.determinant() - 1.0) <= 1e-9)) {
    throw std::invalid_argument(
        "registration text: rotation_row_0..2 are not a rotation (orthonormal, det +1)");
  }
  RigidRegistration out;
  out.T_fixed_moving.linear() = R;
  out.T_fixed_moving.translation() = parseVector3(lines.at("translation_mm"));
  const Line& fre = lines.at("fre_rms_mm");
  out.fre_rms_mm = parseNumber(fre.value, fre);
  if (out.fre_rms_mm < 0.0) badLine(fre, "an RMS error cannot be negative");
  const std::size_t count = parseCount(lines.at("point_count"));
  out.residuals_mm = parseList(lines.at("residuals_mm"));
  if (out.residuals_mm.size() != count) {
    throw std::invalid_argument("registration text: residuals_mm has " +
                                std::to_string(out.residuals_mm.size()) +
                                " values but point_count is " + std::to_string(count));
  }
  return out;
}

}  // namespace cathnav::anatomy
