// Specification of the Novint Falcon input: the packet codec against frames built by hand from
// the format libnifalcon documents (FalconFirmwareNovintSDK), the kinematics against
// closed-form geometry and round trips, and the driver's error paths without hardware.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "cathnav/devices/falcon.hpp"

using namespace cathnav;
using namespace cathnav::devices;

namespace {

constexpr double kPi = 3.14159265358979323846;
double deg(double d) { return d * kPi / 180.0; }

FalconPacket bytesOf(const std::string& s) {
  FalconPacket p{};
  EXPECT_EQ(s.size(), p.size());
  for (std::size_t i = 0; i < p.size() && i < s.size(); ++i) p[i] = static_cast<std::uint8_t>(s[i]);
  return p;
}

std::string textOf(const FalconPacket& p) { return std::string(p.begin(), p.end()); }

// A report with encoder nibbles J F K P | B A A A | P P P H, buttons 0101, all homed, built by
// hand: J-A = 9, F-A = 5, K-A = 10, P-A = 15, low nibble first -> 0xFA59 = -1447 as int16;
// B A A A -> 1; P P P H -> 0x7FFF; status (0x7 << 4) | 0x5 = 0x75 -> byte 0x41 + 0x75 = 0xB6.
FalconPacket knownReport() {
  FalconPacket p = bytesOf("<JFKPBAAAPPPHxA>");
  p[13] = 0xB6;
  return p;
}

}  // namespace

// ---- codec -------------------------------------------------------------------------------

TEST(FalconProtocol, ZeroCommandIsTheNullFrame) {
  EXPECT_EQ(textOf(encodeFalconCommand(FalconCommand{})), "<AAAAAAAAAAAAAA>");
}

TEST(FalconProtocol, CommandCarriesTorqueNibblesLowFirstAndLedHomingByte) {
  FalconCommand c;
  c.torque = {0x1234, -1, -32768};
  c.leds = kFalconLedGreen | kFalconLedRed;
  c.homing = true;
  // 0x1234 -> nibbles 4 3 2 1 -> E D C B; -1 = 0xFFFF -> P P P P; -32768 = 0x8000 -> A A A I;
  // byte 13: 0x02 | 0x08 | 0x01 = 0x0B -> 'L'; byte 14 'A'.
  EXPECT_EQ(textOf(encodeFalconCommand(c)), "<EDCBPPPPAAAILA>");
  c.torque = {};
  c.leds = kFalconLedBlue;
  c.homing = false;
  EXPECT_EQ(textOf(encodeFalconCommand(c)), "<AAAAAAAAAAAAEA>");
}

TEST(FalconProtocol, CommandWithUnknownLedBitsIsRefused) {
  FalconCommand c;
  c.leds = 0x10;
  EXPECT_THROW(encodeFalconCommand(c), std::invalid_argument);
  c.leds = kFalconHomingBit;  // homing goes through `homing`, not the LED mask
  EXPECT_THROW(encodeFalconCommand(c), std::invalid_argument);
}

TEST(FalconProtocol, DecodesAHandBuiltReport) {
  const FalconReport r = decodeFalconReport(knownReport());
  EXPECT_EQ(r.encoder[0], -1447);
  EXPECT_EQ(r.encoder[1], 1);
  EXPECT_EQ(r.encoder[2], 32767);
  EXPECT_EQ(r.buttons, 0x5);
  EXPECT_EQ(r.homed, 0x7);
  EXPECT_TRUE(r.allHomed());

  FalconPacket partly = bytesOf("<AAAAAAAAAAAAAA>");
  partly[13] = 0x41 + 0x20 + 0x08;  // encoder 1 homed, far-left button
  const FalconReport q = decodeFalconReport(partly);
  EXPECT_EQ(q.encoder, (std::array<std::int16_t, 3>{0, 0, 0}));
  EXPECT_EQ(q.homed, 0x2);
  EXPECT_EQ(q.buttons, 0x8);
  EXPECT_FALSE(q.allHomed());
}

TEST(FalconProtocol, EncoderFieldsUseTheTorqueNibbleLayoutOverTheWholeInt16Range) {
  // The two directions share the nibble layout; a command frame with its status byte read as a
  // report must return the torques as counts.
  for (int v = -32768; v <= 32767; v += 257) {
    FalconCommand c;
    c.torque = {static_cast<std::int16_t>(v), static_cast<std::int16_t>(-v - 1), static_cast<std::int16_t>(v / 3)};
    const FalconReport r = decodeFalconReport(encodeFalconCommand(c));
    ASSERT_EQ(r.encoder, c.torque) << v;
  }
}

TEST(FalconProtocol, MalformedReportsAreRejectedWithATypedError) {
  const FalconPacket good = knownReport();
  EXPECT_THROW(decodeFalconReport(good.data(), 15), FalconPacketError);
  EXPECT_THROW(decodeFalconReport(good.data(), 0), FalconPacketError);
  EXPECT_THROW(decodeFalconReport(nullptr, 16), FalconPacketError);
  const std::uint8_t longer[17] = {'<', 'A', 'A', 'A', 'A', 'A', 'A', 'A', 'A', 'A', 'A', 'A', 'A', 'A', 'A', '>', '>'};
  EXPECT_THROW(decodeFalconReport(longer, sizeof longer), FalconPacketError);
  auto mutated = [&](std::size_t i, std::uint8_t b) {
    FalconPacket p = good;
    p[i] = b;
    return p;
  };
  EXPECT_THROW(decodeFalconReport(mutated(0, 'A')), FalconPacketError);   // no start marker
  EXPECT_THROW(decodeFalconReport(mutated(15, 'A')), FalconPacketError);  // no end marker
  EXPECT_THROW(decodeFalconReport(mutated(5, 'Q')), FalconPacketError);   // above 'P'
  EXPECT_THROW(decodeFalconReport(mutated(12, '@')), FalconPacketError);  // below 'A'
  EXPECT_THROW(decodeFalconReport(mutated(13, 0x40)), FalconPacketError); // status below 'A'
  EXPECT_NO_THROW(decodeFalconReport(mutated(14, 'Z')));                  // byte 14 is unused
  try {
    decodeFalconReport(mutated(5, 'Q'));
  } catch (const FalconPacketError& e) {
    EXPECT_NE(std::string(e.what()).find("byte 5"), std::string::npos) << e.what();
  }
}

TEST(FalconProtocol, StreamReassemblesFramesFromArbitraryPieces) {
  const FalconPacket good = knownReport();
  FalconReportStream s;
  const std::uint8_t noise[] = {0x00, 'x', '>', 0x13};
  EXPECT_FALSE(s.feed(noise, sizeof noise).has_value());
  for (std::size_t i = 0; i + 1 < good.size(); ++i) EXPECT_FALSE(s.feed(&good[i], 1).has_value()) << i;
  const std::optional<FalconReport> r = s.feed(&good[15], 1);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->encoder[0], -1447);
  EXPECT_EQ(s.reportCount(), 1u);
  EXPECT_EQ(s.malformedCount(), 0u);
  EXPECT_EQ(s.pendingBytes(), 0u);
}

TEST(FalconProtocol, StreamKeepsTheNewestAndResynchronisesAfterADamagedFrame) {
  FalconReportStream s;
  // A truncated frame whose successor starts inside it: the 16-byte candidate fails, scanning
  // resumes at the second '<' and the full frame is still found.
  std::vector<std::uint8_t> bytes = {'<', 'A', 'A', 'A', 'A'};
  const FalconPacket first = encodeFalconCommand(FalconCommand{});  // all-zero counts
  const FalconPacket second = knownReport();
  bytes.insert(bytes.end(), first.begin(), first.end());
  bytes.insert(bytes.end(), second.begin(), second.end());
  const std::optional<FalconReport> r = s.feed(bytes.data(), bytes.size());
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->encoder[0], -1447);  // the newest of the two good frames
  EXPECT_EQ(s.reportCount(), 2u);
  EXPECT_EQ(s.malformedCount(), 1u);
}

// ---- kinematics -------------------------------------------------------------------------

TEST(FalconKinematics, EncoderCountsScaleThroughTheCapstanRatio) {
  EXPECT_NEAR(falconTicksToJointRad(0), deg(35.0), 1e-15);
  // One full joint turn is 4 x 320 counts per motor turn times the drum/capstan ratio 110/14.25.
  const double ticks_per_joint_turn = 4.0 * 320.0 * 110.0 / 14.25;
  EXPECT_NEAR(falconTicksToJointRad(ticks_per_joint_turn) - falconTicksToJointRad(0), 2.0 * kPi, 1e-12);
  EXPECT_NEAR(falconTicksToJointRad(-1) - falconTicksToJointRad(0), -2.0 * kPi / ticks_per_joint_turn, 1e-15);
  for (double t : {-4000.0, -1.0, 0.0, 17.0, 3210.5}) EXPECT_NEAR(falconJointRadToTicks(falconTicksToJointRad(t)), t, 1e-9);
  const Eigen::Vector3d a = falconJointAngles({0, 100, -100});
  EXPECT_NEAR(a[1] - a[0], a[0] - a[2], 1e-15);
}

TEST(FalconKinematics, ZeroCountsPutTheGripOnTheAxisAtTheClosedFormHeight) {
  // libnifalcon documents no home position, so the reference is computed here: with all three
  // joints equal the grip is on the z axis (x = y = 0), where every leg sees u = -r, v = -s, and
  // the closure reduces to (c - r - a cos t)^2 + (z - a sin t)^2 = L^2, L = d + e + b sin(t3).
  namespace g = falcon_geometry;
  const double t = deg(35.0);
  const double ct3 = (-g::kS + g::kF) / g::kB;
  const double L = g::kD + g::kE + g::kB * std::sqrt(1.0 - ct3 * ct3);
  const double q = g::kC - g::kR - g::kA * std::cos(t);
  const double z = g::kA * std::sin(t) + std::sqrt(L * L - q * q);  // the elbows-out root
  const Eigen::Vector3d p = falconForwardKinematics(falconJointAngles({0, 0, 0}));
  EXPECT_NEAR(p.x(), 0.0, 1e-9);
  EXPECT_NEAR(p.y(), 0.0, 1e-9);
  EXPECT_NEAR(p.z(), z, 1e-9);
  EXPECT_NEAR(p.z(), 136.2924, 1e-3);  // the same number, evaluated independently
}

TEST(FalconKinematics, InverseThenForwardRoundTripsOverTheWorkspaceGrid) {
  const FalconWorkspace ws = falconWorkspace();
  const int n = 10;
  double worst = 0.0;
  for (int i = 0; i <= n; ++i) {
    for (int j = 0; j <= n; ++j) {
      for (int k = 0; k <= n; ++k) {
        const Eigen::Vector3d p = ws.centre_mm + ws.half_extent_mm * Eigen::Vector3d(-1.0 + 2.0 * i / n, -1.0 + 2.0 * j / n, -1.0 + 2.0 * k / n);
        ASSERT_TRUE(ws.contains(p));
        const Eigen::Vector3d th = falconInverseKinematics(p);
        for (int leg = 0; leg < 3; ++leg) {
          // The angles close every leg (an equation written independently of the quadratic)...
          EXPECT_NEAR(falconLegResidual(leg, p, th[leg]), 0.0, 1e-8);
          // ...and stay inside the range the workspace is defined by.
          EXPECT_GE(th[leg], ws.min_joint_rad);
          EXPECT_LE(th[leg], ws.max_joint_rad);
        }
        const Eigen::Vector3d back = falconForwardKinematics(th);  // from the centre
        worst = std::max(worst, (back - p).norm());
      }
    }
  }
  EXPECT_LE(worst, 1e-6);
  EXPECT_FALSE(ws.contains(ws.centre_mm + Eigen::Vector3d(ws.half_extent_mm + 0.01, 0.0, 0.0)));
  EXPECT_FALSE(ws.contains(ws.centre_mm - Eigen::Vector3d(0.0, 0.0, ws.half_extent_mm + 0.01)));
}

TEST(FalconKinematics, JointAnglesRiseMonotonicallyAsTheGripMovesOutAlongTheAxis) {
  // Implicit differentiation of the closure g at the zero-count pose gives the sign:
  // dg/dz = 2 (z - a sin t) = 2 * 101.9 > 0 and dg/dt = 2 a [(c - r - a cos t) sin t -
  // (z - a sin t) cos t] = 2 a (-41.5 - 83.5) < 0, so dt/dz = -(dg/dz)/(dg/dt) > 0.
  double previous = -1e9;
  for (double z = 95.0; z <= 165.0; z += 1.0) {
    const Eigen::Vector3d th = falconInverseKinematics(Eigen::Vector3d(0.0, 0.0, z));
    EXPECT_NEAR(th[0], th[1], 1e-12);  // three-fold symmetry about z
    EXPECT_NEAR(th[0], th[2], 1e-12);
    EXPECT_GT(th[0], previous) << z;
    previous = th[0];
  }
}

TEST(FalconKinematics, ForwardKinematicsMovesByAFractionOfAMillimetrePerCount) {
  // Sweep each joint by single counts with a warm start, as the driver does: the position moves
  // continuously (no jump to another solution) and a count is a small step (the arm is 60 mm, a
  // count turns the joint by 0.036 degrees, so about 0.04 mm at the knee).
  for (int leg = 0; leg < 3; ++leg) {
    std::array<std::int16_t, 3> enc{0, 0, 0};
    Eigen::Vector3d prev = falconForwardKinematics(falconJointAngles(enc));
    for (int t = 1; t <= 800; ++t) {
      enc[static_cast<std::size_t>(leg)] = static_cast<std::int16_t>(t);
      const Eigen::Vector3d p = falconForwardKinematics(falconJointAngles(enc), prev);
      const double step = (p - prev).norm();
      ASSERT_GT(step, 0.0) << leg << " " << t;
      ASSERT_LT(step, 0.2) << leg << " " << t;
      prev = p;
    }
  }
}

TEST(FalconKinematics, ImpossibleInputsAreTypedErrorsNotGarbage) {
  EXPECT_THROW(falconInverseKinematics(Eigen::Vector3d(0.0, 0.0, 1000.0)), FalconKinematicsError);
  EXPECT_THROW(falconInverseKinematics(Eigen::Vector3d(0.0, 0.0, std::nan(""))), FalconKinematicsError);
  EXPECT_THROW(falconForwardKinematics(Eigen::Vector3d(deg(179.0), deg(-179.0), deg(179.0))), FalconKinematicsError);
  EXPECT_THROW(falconForwardKinematics(Eigen::Vector3d(std::nan(""), 0.0, 0.0)), FalconKinematicsError);
  EXPECT_THROW(falconLegResidual(3, Eigen::Vector3d::Zero(), 0.0), std::invalid_argument);
  // Started on the mirrored assembly (the other z on the axis where the closures also hold for
  // 35 degrees), the solver must refuse rather than return a point the Falcon cannot be at.
  namespace g = falcon_geometry;
  const double t = deg(35.0);
  const double ct3 = (-g::kS + g::kF) / g::kB;
  const double L = g::kD + g::kE + g::kB * std::sqrt(1.0 - ct3 * ct3);
  const double q = g::kC - g::kR - g::kA * std::cos(t);
  const Eigen::Vector3d mirrored(0.0, 0.0, g::kA * std::sin(t) - std::sqrt(L * L - q * q));
  EXPECT_THROW(falconForwardKinematics(Eigen::Vector3d::Constant(t), mirrored), FalconKinematicsError);
}

// ---- driver without hardware --------------------------------------------------------------

TEST(FalconDevice, MissingFirmwareIsAClearError) {
  VirtualClock clock;
  const std::string path = "/nonexistent/cathnav/falcon_firmware.bin";
  try {
    openNovintFalcon(clock, path);
    FAIL() << "opened a Falcon without firmware";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (novintFalconAvailable()) {
      EXPECT_NE(what.find(path), std::string::npos) << what;
      EXPECT_NE(what.find("firmware"), std::string::npos) << what;
    } else {
      EXPECT_NE(what.find("libftdi1-dev"), std::string::npos) << what;
    }
  }
}

TEST(FalconDevice, NoFalconAttachedIsAClearError) {
  if (novintFalconAttached()) GTEST_SKIP() << "a Falcon is attached; this test would upload a dummy firmware to it";
  const std::filesystem::path fw = std::filesystem::temp_directory_path() / ("cathnav_falcon_test_firmware-" + std::to_string(::getpid()) + ".bin");
  {
    std::ofstream out(fw, std::ios::binary);
    out << "not a firmware";
  }
  VirtualClock clock;
  try {
    openNovintFalcon(clock, fw.string());
    FAIL() << "opened a Falcon that is not attached";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    if (novintFalconAvailable()) {
      EXPECT_NE(what.find("no Novint Falcon found"), std::string::npos) << what;
    } else {
      EXPECT_NE(what.find("libftdi1-dev"), std::string::npos) << what;
    }
  }
  std::filesystem::remove(fw);
}
