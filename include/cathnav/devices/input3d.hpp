#pragma once
// 3-D input devices for manual (teleoperated) navigation, behind one small interface:
//   - SpaceNavigatorInput: 3Dconnexion SpaceNavigator through libspnav + spacenavd. A rate
//     device: the cap's deflection, normalized to −1…1 per axis. Compiled only when
//     <spnav.h> is present and CMake defines CATHNAV_HAVE_SPNAV (it links libspnav/libX11);
//     otherwise spaceNavigatorAvailable() is false and openSpaceNavigator() throws.
//   - the simulator's 3-D input (see emulator_devices.hpp).
//   - NovintFalconInput (falcon.hpp): the Novint Falcon over libftdi1, a Position device (mm
//     about its workspace centre), compiled when CMake defines CATHNAV_HAVE_FTDI; see
//     docs/devices.md.
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

#include <Eigen/Core>

#include "cathnav/common/clock.hpp"

namespace cathnav::devices {

enum class Input3dKind {
  Rate,      ///< value = deflection per axis in −1…1 (SpaceNavigator)
  Position,  ///< value = position in mm in the device's workspace frame (Falcon, simulator)
};

struct Input3dSample {
  Eigen::Vector3d value = Eigen::Vector3d::Zero();
  std::uint32_t buttons = 0;  ///< bit i = button i pressed
  double host_time_s = 0.0;
};

class Input3dDevice {
 public:
  virtual ~Input3dDevice() = default;
  virtual std::string name() const = 0;
  virtual Input3dKind kind() const = 0;
  /// Drains pending device events without blocking and returns the latest state, or
  /// nullopt when the device has produced nothing yet. Throws std::runtime_error when the
  /// device is gone.
  virtual std::optional<Input3dSample> poll() = 0;
};

/// Normalizes one raw SpaceNavigator axis value (about ±350 at full deflection) to −1…1,
/// with a dead band around rest so that a released cap reads exactly 0.
double normalizeSpaceNavigatorAxis(int raw, int full_scale = 350, int dead_band = 10);

bool spaceNavigatorAvailable();
/// Connects to spacenavd (SPNAV_SOCKET or /var/run/spnav.sock). Throws std::runtime_error
/// when CathNav was built without libspnav or no daemon answers.
std::unique_ptr<Input3dDevice> openSpaceNavigator(const Clock& clock);

}  // namespace cathnav::devices
