#pragma once
// Novint Falcon as a 3-D position input (issue 5), behind Input3dDevice.
//
// Every protocol and geometry number in this header comes from libnifalcon (Kyle Machulis et
// al., BSD licence, github.com/libnifalcon/libnifalcon): the FTDI set-up and firmware upload
// (FalconComm.h, FalconCommLibFTDI.cpp, FalconFirmware.cpp), the packet format of the firmware
// shipped with Novint's SDK (FalconFirmwareNovintSDK.h/.cpp) and the delta-robot geometry after
// R. E. Stamper's 1997 thesis (FalconGeometry.h, FalconKinematicStamper.cpp). The code is
// CathNav's own.
//
// Three parts:
//   - the packet codec (falcon_protocol.cpp): pure byte <-> value conversion;
//   - the kinematics (falcon_kinematics.cpp): pure, encoder ticks -> joint angles -> handle
//     position in mm, and the inverse for tests and workspace checks;
//   - the USB driver (falcon_input.cpp): built only when libftdi1 is found. CathNav reads the
//     Falcon as a position input only and always commands zero motor torque.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cathnav/common/clock.hpp"
#include "cathnav/devices/input3d.hpp"

namespace cathnav::devices {

// ---------------------------------------------------------------------------------------------
// Packet codec (Novint SDK firmware).
//
// Both directions use 16-byte printable frames: '<', 14 payload bytes, '>'. Every payload byte
// carries its value offset by 0x41 ('A'). Bytes 1-12 are three 16-bit signed values, four nibbles
// each, least significant nibble first (host->device: motor torques; device->host: encoder
// counts). Byte 13 host->device: LED bits | homing-mode bit; device->host: grip buttons in the low
// nibble and the per-encoder "homed" flags in bits 4-6 (after removing the 0x41 offset). Byte 14
// is unused ('A' when sent).

inline constexpr std::size_t kFalconPacketSize = 16;
using FalconPacket = std::array<std::uint8_t, kFalconPacketSize>;

/// LED bits of byte 13, host->device (libnifalcon FalconFirmware::GREEN_LED/BLUE_LED/RED_LED).
inline constexpr std::uint8_t kFalconLedGreen = 0x02;
inline constexpr std::uint8_t kFalconLedBlue = 0x04;
inline constexpr std::uint8_t kFalconLedRed = 0x08;
/// Homing-mode request bit of byte 13, host->device.
inline constexpr std::uint8_t kFalconHomingBit = 0x01;

/// Host -> device: one command frame.
struct FalconCommand {
  std::array<std::int16_t, 3> torque{};  ///< raw motor torque per leg; CathNav always sends 0
  std::uint8_t leds = 0;                 ///< any of kFalconLed*
  bool homing = false;                   ///< ask the firmware to home the encoders
};

/// Device -> host: one report frame.
struct FalconReport {
  std::array<std::int16_t, 3> encoder{};  ///< signed encoder count per leg
  std::uint8_t buttons = 0;               ///< grip buttons, bits 0-3
  std::uint8_t homed = 0;                 ///< bit i = encoder i homed (valid while homing mode is on)
  bool allHomed() const { return (homed & 0x07u) == 0x07u; }
};

/// A frame that does not follow the format: wrong length, wrong frame markers, or a payload
/// byte outside what the firmware sends.
class FalconPacketError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Builds the 16 bytes of a command frame. Throws std::invalid_argument when `leds` has bits
/// other than the three LED bits.
FalconPacket encodeFalconCommand(const FalconCommand& command);

/// Decodes exactly one report frame of `size` bytes. Throws FalconPacketError when it is not one.
FalconReport decodeFalconReport(const std::uint8_t* bytes, std::size_t size);
FalconReport decodeFalconReport(const FalconPacket& packet);

/// Finds report frames in a byte stream that arrives in arbitrary pieces (USB reads return
/// whatever has arrived). Bytes before a '<' are skipped; a 16-byte candidate that fails to
/// decode is counted and scanning resumes after its '<'. Keeps at most one partial frame.
class FalconReportStream {
 public:
  /// Consumes `size` bytes; returns the newest complete report in them, if any.
  std::optional<FalconReport> feed(const std::uint8_t* bytes, std::size_t size);
  std::size_t reportCount() const { return reports_; }
  std::size_t malformedCount() const { return malformed_; }
  std::size_t pendingBytes() const { return pending_.size(); }

 private:
  std::vector<std::uint8_t> pending_;
  std::size_t reports_ = 0;
  std::size_t malformed_ = 0;
};

// ---------------------------------------------------------------------------------------------
// Kinematics (delta robot, Stamper 1997 as parameterised by libnifalcon).
//
// Frame: libnifalcon's, in mm instead of m: origin at the centre of the three leg bases, z along
// the mechanism's axis of symmetry toward the grip. Leg i's own (u, v, w) frame is rotated by
// kFalconLegAngleRad[i] about z and offset by (r, s) in its u-v plane.

namespace falcon_geometry {
inline constexpr double kA = 60.0;          ///< leg base to knee (upper arm), mm
inline constexpr double kB = 102.5;         ///< shin parallelogram side, mm
inline constexpr double kC = 14.0;          ///< shin joint to effector centre, u component, mm
inline constexpr double kD = 11.25;         ///< shin to effector joint, mm
inline constexpr double kE = 11.25;         ///< knee to shin joint, mm
inline constexpr double kF = -25.0;         ///< shin joint to effector centre, v component, mm
inline constexpr double kR = 37.233758;     ///< frame origin to leg base, u component, mm
inline constexpr double kS = -27.330909;    ///< frame origin to leg base, v component, mm
inline constexpr double kWheelSlots = 320;  ///< slots on the optical encoder wheel (x4 quadrature)
inline constexpr double kShaftDiameterMm = 14.25;     ///< motor capstan
inline constexpr double kArmDrumDiameterMm = 110.0;   ///< arm drum driven by the capstan cable
inline constexpr double kJointAngleAtZeroDeg = 35.0;  ///< joint angle at encoder count 0
}  // namespace falcon_geometry

/// Leg directions about z: 90, -30, -150 degrees plus libnifalcon's 15-degree tilt offset.
extern const std::array<double, 3> kFalconLegAngleRad;

/// Joint (upper-arm) angle in radians for an encoder count, and back (the inverse is exact in
/// floating point up to rounding; real counts are integers).
double falconTicksToJointRad(double ticks);
double falconJointRadToTicks(double angle_rad);
Eigen::Vector3d falconJointAngles(const std::array<std::int16_t, 3>& encoder);

/// Joint angles are outside the mechanism, the Newton iteration did not converge, or a position
/// cannot be reached.
class FalconKinematicsError : public std::domain_error {
 public:
  using std::domain_error::domain_error;
};

/// Position (mm) -> the three joint angles (rad), closed form per leg (the root of libnifalcon's
/// tan-half-angle quadratic that the Falcon's elbows take). Throws FalconKinematicsError when the
/// point is out of reach.
Eigen::Vector3d falconInverseKinematics(const Eigen::Vector3d& position_mm);

/// Joint angles (rad) -> position (mm): damped Newton on the three leg-closure equations from
/// `start_mm`, then checked by running the inverse on the result (which rejects the mirrored
/// assembly mode). Converges to machine precision from anywhere in the workspace.
Eigen::Vector3d falconForwardKinematics(const Eigen::Vector3d& joint_rad, const Eigen::Vector3d& start_mm);
Eigen::Vector3d falconForwardKinematics(const Eigen::Vector3d& joint_rad);

/// Residual of leg `leg`'s closure equation at `position_mm` for joint angle `joint_rad` (mm^2;
/// zero on the mechanism). Exposed for tests.
double falconLegResidual(int leg, const Eigen::Vector3d& position_mm, double joint_rad);

/// The usable workspace: an axis-aligned cube on the z axis inside which every point has a real
/// inverse with all joint angles within the range libnifalcon's kinematic table covers
/// (35 deg +- 65 deg). CathNav reports positions relative to its centre (about +-35 mm).
struct FalconWorkspace {
  Eigen::Vector3d centre_mm;
  double half_extent_mm;
  double min_joint_rad;
  double max_joint_rad;
  bool contains(const Eigen::Vector3d& position_mm) const;
};
FalconWorkspace falconWorkspace();

// ---------------------------------------------------------------------------------------------
// Device.

/// True when CathNav was built with libftdi1 (CMake found `libftdi1` and defined CATHNAV_HAVE_FTDI).
bool novintFalconAvailable();
/// True when a USB device 0403:cb48 (the Falcon's FTDI chip) enumerates. False without libftdi1
/// or when USB cannot be enumerated (e.g. in a container).
bool novintFalconAttached();

/// Opens the first Falcon, uploads the Novint firmware from `firmware_path` (Novint's firmware
/// cannot be shipped with CathNav; it comes with Novint's SDK/driver) and returns a Position
/// device: mm relative to falconWorkspace().centre_mm, buttons = grip buttons. poll() returns
/// nothing until the firmware reports all three encoders homed (pull the grip fully out, then
/// push it all the way in; the LED turns from red to green). Throws std::runtime_error, naming
/// what is missing, when built without libftdi1, when the firmware file cannot be read, when no
/// Falcon is attached, or when the upload fails.
std::unique_ptr<Input3dDevice> openNovintFalcon(const Clock& clock, const std::string& firmware_path);

}  // namespace cathnav::devices
