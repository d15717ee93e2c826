// Paired-point rigid registration against known transforms, the expected FRE under noise
// (Fitzpatrick, West & Maurer 1998), rejected configurations, and the text form.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "cathnav/anatomy/registration.hpp"

namespace cathnav::anatomy {
namespace {

Eigen::Isometry3d randomTransform(std::mt19937& rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  // A normalized 4D Gaussian is a uniformly distributed unit quaternion.
  const Eigen::Quaterniond q = Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
  std::uniform_real_distribution<double> u(-200.0, 200.0);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.toRotationMatrix();
  T.translation() = Eigen::Vector3d(u(rng), u(rng), u(rng));
  return T;
}

std::vector<Eigen::Vector3d> randomPoints(std::mt19937& rng, int n, double half = 60.0) {
  std::uniform_real_distribution<double> u(-half, half);
  std::vector<Eigen::Vector3d> p;
  for (int i = 0; i < n; ++i) p.emplace_back(u(rng) + 20.0, u(rng) - 40.0, u(rng) + 100.0);
  return p;
}

std::vector<Eigen::Vector3d> mapped(const Eigen::Isometry3d& T,
                                    const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& p : points) out.push_back(T * p);
  return out;
}

double transformError(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return (a.matrix() - b.matrix()).cwiseAbs().maxCoeff();
}

double rotationAngle(const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
  return Eigen::AngleAxisd(a.transpose() * b).angle();
}

TEST(Registration, NoiseFreePointsRecoverTheTransform) {
  std::mt19937 rng(21);
  for (int n = 4; n <= 10; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      const Eigen::Isometry3d T = randomTransform(rng);
      const auto moving = randomPoints(rng, n);
      const RigidRegistration reg = registerPairedPoints(moving, mapped(T, moving));
      ASSERT_LE(transformError(reg.T_fixed_moving, T), 1e-9) << "n = " << n;
      EXPECT_LE(reg.fre_rms_mm, 0.1);
      EXPECT_LE(reg.fre_rms_mm, 1e-9);
      EXPECT_NEAR(reg.T_fixed_moving.linear().determinant(), 1.0, 1e-12);
      ASSERT_EQ(reg.residuals_mm.size(), static_cast<std::size_t>(n));
      for (const double r : reg.residuals_mm) EXPECT_LE(r, 1e-9);
    }
  }
}

TEST(Registration, ThreePointsAndCoplanarPointsGiveAProperRotation) {
  // Three points, and four in one plane: the configurations where an unconstrained SVD solution
  // can be a reflection (Umeyama's correction keeps det = +1).
  std::mt19937 rng(22);
  const Eigen::Isometry3d T = randomTransform(rng);
  const std::vector<Eigen::Vector3d> three = {{0, 0, 0}, {50, 0, 0}, {0, 30, 0}};
  const std::vector<Eigen::Vector3d> plane = {{0, 0, 5}, {40, 0, 5}, {40, 40, 5}, {0, 40, 5}};
  for (const auto& moving : {three, plane}) {
    const RigidRegistration reg = registerPairedPoints(moving, mapped(T, moving));
    EXPECT_LE(transformError(reg.T_fixed_moving, T), 1e-9);
    EXPECT_NEAR(reg.T_fixed_moving.linear().determinant(), 1.0, 1e-12);
  }
}

TEST(Registration, FreUnderNoiseMatchesTheExpectedValue) {
  // Isotropic Gaussian localisation noise σ per axis on the fixed points: FLE² = 3σ², and a
  // rigid fit of N points uses 6 of the 3N degrees of freedom, so E[FRE²] = 3σ²(1 − 2/N)
  // (Fitzpatrick, West & Maurer, IEEE TMI 17(5), 1998, eq. 10 to first order).
  const double sigma = 0.5;
  const int n = 20;
  const double expected_fre_sq = 3.0 * sigma * sigma * (1.0 - 2.0 / n);
  std::mt19937 rng(23);
  std::normal_distribution<double> noise(0.0, sigma);
  double sum_fre_sq = 0.0;
  const int trials = 300;
  for (int trial = 0; trial < trials; ++trial) {
    const Eigen::Isometry3d T = randomTransform(rng);
    const auto moving = randomPoints(rng, n);
    auto fixed = mapped(T, moving);
    for (auto& p : fixed) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const RigidRegistration reg = registerPairedPoints(moving, fixed);
    sum_fre_sq += reg.fre_rms_mm * reg.fre_rms_mm;
    // Points spread ±60 mm: the rotation is good to a few milliradians and a target at the
    // centre of the points lands within about σ of its true place.
    EXPECT_LT(rotationAngle(reg.T_fixed_moving.linear(), T.linear()), 0.01);
    const Eigen::Vector3d centre(20.0, -40.0, 100.0);
    EXPECT_LT((reg.T_fixed_moving * centre - T * centre).norm(), 1.0);
    EXPECT_LT(reg.fre_rms_mm, 2.0 * std::sqrt(expected_fre_sq));
  }
  // FRE² of one trial has a relative spread of √(2/54) ≈ 0.19; over 300 trials about 1.1 %.
  EXPECT_NEAR(sum_fre_sq / trials, expected_fre_sq, 0.05 * expected_fre_sq);
}

TEST(Registration, TargetRegistrationError) {
  std::mt19937 rng(24);
  const Eigen::Isometry3d T = randomTransform(rng);
  const auto moving = randomPoints(rng, 6);
  const RigidRegistration reg = registerPairedPoints(moving, mapped(T, moving));
  const auto targets = randomPoints(rng, 3);
  auto fixed_targets = mapped(T, targets);
  EXPECT_LE(targetRegistrationError(reg, targets, fixed_targets), 1e-9);
  // Displace the targets by 3, 4 and 0 mm: RMS = √((9 + 16 + 0) / 3).
  fixed_targets[0].x() += 3.0;
  fixed_targets[1].z() -= 4.0;
  EXPECT_NEAR(targetRegistrationError(reg, targets, fixed_targets), std::sqrt(25.0 / 3.0), 1e-9);
  EXPECT_THROW(targetRegistrationError(reg, {}, {}), std::invalid_argument);
  EXPECT_THROW(targetRegistrationError(reg, targets, {targets[0]}), std::invalid_argument);
}

TEST(Registration, RejectsUnusableConfigurations) {
  const std::vector<Eigen::Vector3d> line = {{0, 0, 0}, {10, 10, 10}, {25, 25, 25}, {40, 40, 40}};
  EXPECT_THROW(registerPairedPoints(line, line), std::invalid_argument);
  // Off the line by 10 µm over a 70 mm extent: below the spread ratio.
  std::vector<Eigen::Vector3d> nearly = line;
  nearly[2] += Eigen::Vector3d(0.01, -0.01, 0.0);
  EXPECT_THROW(registerPairedPoints(nearly, nearly), std::invalid_argument);
  // A fixed set that is collinear though the moving one is not.
  const std::vector<Eigen::Vector3d> triangle = {{0, 0, 0}, {40, 0, 0}, {0, 40, 0}, {10, 10, 30}};
  EXPECT_THROW(registerPairedPoints(triangle, line), std::invalid_argument);
  EXPECT_NO_THROW(registerPairedPoints(triangle, triangle));

  const std::vector<Eigen::Vector3d> same(4, Eigen::Vector3d(1.0, 2.0, 3.0));
  EXPECT_THROW(registerPairedPoints(same, same), std::invalid_argument);
  const std::vector<Eigen::Vector3d> two = {{0, 0, 0}, {10, 0, 0}};
  try {
    registerPairedPoints(two, two);
    FAIL() << "two pairs accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("at least 3"), std::string::npos) << e.what();
  }
  EXPECT_THROW(registerPairedPoints(triangle, {triangle[0], triangle[1], triangle[2]}),
               std::invalid_argument);
  std::vector<Eigen::Vector3d> with_nan = triangle;
  with_nan[1].y() = std::nan("");
  EXPECT_THROW(registerPairedPoints(triangle, with_nan), std::invalid_argument);
  EXPECT_THROW(registerPairedPoints(with_nan, triangle), std::invalid_argument);
}

TEST(Registration, TextRoundTripIsExact) {
  std::mt19937 rng(25);
  std::normal_distribution<double> noise(0.0, 0.3);
  for (int trial = 0; trial < 50; ++trial) {
    const Eigen::Isometry3d T = randomTransform(rng);
    const auto moving = randomPoints(rng, 8);
    auto fixed = mapped(T, moving);
    for (auto& p : fixed) p += Eigen::Vector3d(noise(rng), noise(rng), noise(rng));
    const RigidRegistration reg = registerPairedPoints(moving, fixed);
    const RigidRegistration back = parseRegistrationText(registrationText(reg));
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) {
        ASSERT_EQ(back.T_fixed_moving.matrix()(r, c), reg.T_fixed_moving.matrix()(r, c));
      }
    }
    ASSERT_EQ(back.fre_rms_mm, reg.fre_rms_mm);
    ASSERT_EQ(back.residuals_mm, reg.residuals_mm);
  }
}

TEST(Registration, TextFormLooksAsDocumented) {
  RigidRegistration reg;
  reg.T_fixed_moving.translation() = Eigen::Vector3d(1.5, -2.0, 0.1);
  reg.fre_rms_mm = 0.25;
  reg.residuals_mm = {0.5, 0.0, 0.125};
  const std::string text = registrationText(reg);
  EXPECT_NE(text.find("rotation_row_0 = [1, 0, 0]\n"), std::string::npos) << text;
  EXPECT_NE(text.find("translation_mm = [1.5, -2, 0.10000000000000001]\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("fre_rms_mm = 0.25\n"), std::string::npos) << text;
  EXPECT_NE(text.find("point_count = 3\n"), std::string::npos) << text;
  EXPECT_NE(text.find("residuals_mm = [0.5, 0, 0.125]\n"), std::string::npos) << text;
}

void expectParseError(const std::string& text, const std::string& fragment) {
  try {
    parseRegistrationText(text);
    FAIL() << "accepted:\n" << text;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(Registration, ParseErrorsNameTheLine) {
  RigidRegistration reg;
  reg.residuals_mm = {0.1, 0.2, 0.3};
  const std::string good = registrationText(reg);
  ASSERT_NO_THROW(parseRegistrationText(good));
  const auto replaced = [&good](const std::string& from, const std::string& to) {
    std::string s = good;
    s.replace(s.find(from), from.size(), to);
    return s;
  };
  // Line 1 is the comment, so translation_mm is line 5.
  expectParseError(replaced("translation_mm = [0, 0, 0]", "translation_mm = [0, x, 0]"),
                   "line 5");
  expectParseError(replaced("translation_mm = [0, 0, 0]", "translation_mm = [0, 0]"),
                   "expected 3 numbers");
  expectParseError(replaced("fre_rms_mm = 0", "fre_rms_mm = nan"), "fre_rms_mm = nan");
  expectParseError(replaced("fre_rms_mm = 0", "fre_rms_mm = -1"), "negative");
  expectParseError(replaced("point_count = 3", "point_count = 4"), "point_count is 4");
  expectParseError(replaced("point_count = 3", "point_count = three"), "line 7");
  expectParseError(replaced("rotation_row_1 = [0, 1, 0]", "rotation_row_1 = [0, 2, 0]"),
                   "not a rotation");
  expectParseError(replaced("rotation_row_1 = [0, 1, 0]", "rotation_row_1 = [0, -1, 0]"),
                   "not a rotation");  // a reflection
  expectParseError(good + "scale = 1\n", "unknown key 'scale'");
  expectParseError(good + "fre_rms_mm = 0\n", "repeated key");
  expectParseError(good + "just words\n", "expected 'key = value'");
  expectParseError(replaced("residuals_mm = ", "residuals = "), "unknown key");
  std::string missing = good;
  missing.erase(missing.find("fre_rms_mm"), std::string("fre_rms_mm = 0\n").size());
  expectParseError(missing, "missing key 'fre_rms_mm'");
}

}  // namespace
}  // namespace cathnav::anatomy
