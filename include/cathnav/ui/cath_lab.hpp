#pragma once
// What the console drives: one cath lab, simulated or real, behind the app layer's
// NavigationStack. The console only reads the stack's snapshots and sends it operator calls;
// the extras below (the chamber for the 3D view, landmarks, fault switches) exist only for the
// simulated cath lab and have inert defaults for hardware.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "cathnav/app/navigation_stack.hpp"
#include "cathnav/common/clock.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/control/navigator.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/ui/scene_geometry.hpp"

namespace cathnav::igtl {
class IgtlServer;
}

namespace cathnav::ui {

/// How a lab is run beyond its devices.
struct LabOptions {
  std::string record_path;       ///< record the session into this new file (empty: no recording)
  bool igtl = false;             ///< run the OpenIGTLink server even if `[igtl] enabled` is false
  std::optional<int> igtl_port;  ///< another port than `[igtl] port` (0: any free port, for tests)
};

/// A landmark of the anatomy, for the target list and the 3D view (tracker frame, at rest).
struct SceneLandmark {
  std::string name;
  Eigen::Vector3d wall_mm = Eigen::Vector3d::Zero();
};

/// The anatomy the 3D view shows: the chamber surface at rest and its landmarks.
struct ChamberScene {
  Eigen::Isometry3d T_tracker_chamber = Eigen::Isometry3d::Identity();
  Eigen::Vector3d semi_axes_mm = Eigen::Vector3d::Zero();
  std::vector<SceneLandmark> landmarks;
  AnatomicalAxes axes;
};

class CathLab {
 public:
  virtual ~CathLab() = default;

  /// One line for the title bar and the status bar ("simulated cath lab (in-process)").
  virtual std::string description() const = 0;
  virtual const config::AppConfig& config() const = 0;
  /// The clock the stack's threads run on (3D-input samples are stamped with it).
  virtual const Clock& clock() const = 0;
  /// The navigator's parameters (the assisted mode's full-scale δp_d, the workspace radius).
  virtual const control::NavigatorParams& navigatorParams() const = 0;
  double assistedFullScale_mm() const { return navigatorParams().assisted.sensitivity_mm; }
  virtual app::NavigationStack& stack() = 0;
  virtual const app::NavigationStack& stack() const = 0;

  /// Connect: starts the stack's threads (the devices start up on them). Never blocks on a device.
  virtual void start() = 0;
  virtual bool started() const = 0;
  /// Halts motion and stops the threads (idempotent).
  virtual void shutdown() = 0;

  // ---- simulation only ---------------------------------------------------------------------
  virtual bool simulated() const { return false; }
  virtual std::optional<ChamberScene> chamber() const { return std::nullopt; }
  /// Moves the simulated reference coil onto a landmark (the target of automatic navigation).
  virtual bool placeReferenceAt(const std::string& /*landmark*/) { return false; }
  virtual std::string referenceLandmark() const { return {}; }
  /// Fault switch: the simulated Aurora's serial line hangs up (true) or is reconnected (false,
  /// only where trackerLineReconnectable()).
  virtual void setTrackerLineClosed(bool /*closed*/) {}
  virtual bool trackerLineClosed() const { return false; }
  virtual bool trackerLineReconnectable() const { return false; }

  /// The sensor-to-shaft vectors the navigator uses (the console draws the catheter with them).
  virtual model::CalibrationVectors calibration() const;

  /// The OpenIGTLink server streaming this lab's poses (docs/interop.md), or nullptr when it
  /// does not run one. Its "targets from network" switch is the navigation panel's checkbox.
  virtual igtl::IgtlServer* networkServer() { return nullptr; }
  /// Why the server is not running although it should (e.g. its port is taken); empty otherwise.
  virtual std::string networkServerError() const { return {}; }

  /// The session file this lab records into (every frame, command, state and event, from
  /// construction to shutdown; docs/session-format.md), or empty when it does not record.
  virtual std::string recordingPath() const { return {}; }
  /// The configuration file's text as loaded (what a session records as meta.config_text).
  virtual std::string configText() const { return {}; }
};

/// Where a console session is recorded when the user names no file: $CATHNAV_SESSION_DIR, else
/// $XDG_DATA_HOME/cathnav/sessions, else ~/.local/share/cathnav/sessions (created), named by
/// the local start time: cathnav-YYYYMMDD-HHMMSS.session. Throws std::runtime_error when no
/// directory can be made.
std::string defaultSessionPath();
/// The same directory, another name: `<prefix>-YYYYMMDD-HHMMSS.session` (e.g. the scenario
/// panel's "scenario-twist-linear").
std::string newSessionPath(const std::string& prefix);

/// The simulated cath lab in this process, the way `cathnav-cli navigate --sim` runs it
/// (app/live_setup.hpp): the plant's Aurora, VXM pair and encoder line emulated on
/// pseudo-terminals and opened by the real drivers. Throws config::ConfigError or
/// std::exception with a message on bad files.
std::unique_ptr<CathLab> makeSimulatedCathLab(const std::string& app_config_path, const std::string& plant_config_path,
                                              const LabOptions& options = {});

/// The lighter simulated cath lab: the app layer's in-process devices (app/sim_devices.hpp)
/// directly over the plant, no wire protocol. Starts in well under a second; its Aurora line can
/// be closed and reconnected.
std::unique_ptr<CathLab> makeDirectSimulatedCathLab(const std::string& app_config_path, const std::string& plant_config_path,
                                              const LabOptions& options = {});

/// Hardware on named serial ports (CathNav never probes ports); `encoder_device` may be empty.
/// Every factory records the session into `options.record_path` when it is not empty (the file
/// must not exist yet: a session is never overwritten) and runs the OpenIGTLink server when
/// `options.igtl` or the configuration's `[igtl] enabled` says so.
std::unique_ptr<CathLab> makeHardwareCathLab(const std::string& app_config_path, const std::string& aurora_device,
                                             const std::string& vxm_device, const std::string& encoder_device,
                                             const LabOptions& options = {});

/// The shipped defaults: config/cathnav.toml and config/plant/default.toml (CATHNAV_CONFIG_DIR
/// in the environment overrides the directory).
std::string defaultAppConfigPath();
std::string defaultPlantConfigPath();

}  // namespace cathnav::ui
