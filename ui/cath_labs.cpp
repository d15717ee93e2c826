// The cath labs the console can drive. Only composition lives here: the devices, the navigator
// and the NavigationStack are the app layer's, wired the way `cathnav-cli navigate` wires them.
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "cathnav/app/live_setup.hpp"
#include "cathnav/app/nav_bench.hpp"
#include "cathnav/app/navigation_core.hpp"
#include "cathnav/app/session_cycle.hpp"
#include "cathnav/app/navigation_stack.hpp"
#include "cathnav/app/sim_devices.hpp"
#include "cathnav/app/virtual_session.hpp"
#include "cathnav/igtl/igtl_server.hpp"
#include "cathnav/session/recorder.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/sim/plant.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "cathnav/ui/cath_lab.hpp"

namespace cathnav::ui {

model::CalibrationVectors CathLab::calibration() const { return app::calibrationFrom(config()); }

namespace {

std::string readWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string configDir() {
  if (const char* env = std::getenv("CATHNAV_CONFIG_DIR"); env && *env) return env;
#ifdef CATHNAV_UI_CONFIG_DIR
  return CATHNAV_UI_CONFIG_DIR;
#else
  return "config";
#endif
}

/// The chamber and its landmarks at rest, in the tracker frame. Chamber frame: x superior,
/// y lateral; z = x × y points anterior for the supine animal of the plant files (Aurora −X up).
ChamberScene chamberSceneOf(const sim::CathLabPlant& plant) {
  ChamberScene scene;
  const auto& ch = plant.params().chamber;
  scene.T_tracker_chamber.linear() = sim::frameFromXY(ch.axis_x, ch.axis_y);
  scene.T_tracker_chamber.translation() = ch.center_mm;
  scene.semi_axes_mm = ch.semi_axes_mm;
  for (const auto& lm : plant.landmarks()) scene.landmarks.push_back({lm.name, scene.T_tracker_chamber * lm.wall_point_mm});
  const Eigen::Matrix3d R = scene.T_tracker_chamber.linear();
  scene.axes = {R.col(0), R.col(1), R.col(2)};
  return scene;
}

/// The parts every lab shares: the configuration, the navigator and the stack over some devices.
class StackedCathLab : public CathLab {
 public:
  const config::AppConfig& config() const override { return cfg_; }
  const control::NavigatorParams& navigatorParams() const override { return nav_params_; }
  app::NavigationStack& stack() override { return *stack_; }
  const app::NavigationStack& stack() const override { return *stack_; }
  model::CalibrationVectors calibration() const override { return calibration_; }

  void start() override {
    if (started_) return;
    started_ = true;
    stack_->start();
    if (igtl_) {
      // A taken port must not keep the console from running the cath lab: it is said in the
      // event log and the navigation panel, and the stream is simply not there.
      try {
        igtl_->start();
      } catch (const std::exception& e) {
        igtl_error_ = e.what();
        stack_->log().append(stack_clock_->now_s(), app::EventSeverity::Warning, app::EventSource::Network,
                             app::EventCode::NetworkConnection, "OpenIGTLink server not started: " + igtl_error_);
      }
    }
  }
  bool started() const override { return started_; }
  void shutdown() override {
    if (igtl_) igtl_->stop();  // before the stack whose buffers it reads
    if (started_) stack_->shutdown();
  }
  igtl::IgtlServer* networkServer() override { return igtl_.get(); }
  std::string networkServerError() const override { return igtl_error_; }

 protected:
  StackedCathLab(config::AppConfig cfg, std::string config_path, LabOptions options)
      : cfg_(std::move(cfg)),
        nav_params_(app::navigatorParamsFrom(cfg_, control::ControllerKind::CathNav)),
        config_path_(std::move(config_path)),
        record_path_(options.record_path),
        options_(std::move(options)) {}
  /// Called by the derived constructor once its devices exist. `devices` names them in the
  /// session's meta.
  void buildStack(app::TrackerDevice& tracker, app::RobotDevice& robot, app::EncoderDevice* encoder, const Clock& clock,
                  const model::CalibrationVectors& calibration, const std::string& devices) {
    calibration_ = calibration;
    stack_clock_ = &clock;
    // NavigationCycle: the navigator plus its per-frame record (what a session stores).
    nav_ = std::make_unique<app::NavigationCycle>(cfg_, control::ControllerKind::CathNav, calibration_);
    if (!record_path_.empty()) {
      // Recorded the way `cathnav-cli navigate --record` records (docs/session-format.md): the
      // configuration file's text and the calibration in force, so that `cathnav-cli replay`
      // re-runs the session with what the console ran.
      session::SessionInfo info;
      info.software_version = app::kCathNavVersion;
      info.config_text = readWholeFile(config_path_);
      info.calibration_text = app::calibrationText(calibration_);
      info.extra["session.kind"] = "console";
      info.extra["session.recorded_by"] = "cathnav (console)";
      info.extra["navigator.controller"] = "cathnav";
      info.extra["devices"] = devices;
      recorder_ = std::make_unique<session::SessionRecorder>(record_path_, info);
    }
    stack_ = std::make_unique<app::NavigationStack>(tracker, robot, encoder, *nav_, clock, app::StackOptions::fromConfig(cfg_),
                                                    recorder_.get());
    if (options_.igtl || cfg_.igtl.enabled) {
      igtl::IgtlServerOptions o = igtl::IgtlServerOptions::fromConfig(cfg_.igtl);
      if (options_.igtl_port) o.port = *options_.igtl_port;
      igtl_ = std::make_unique<igtl::IgtlServer>(*stack_, calibration_, clock, o);
    }
  }
  /// The derived destructor calls this before its devices go away.
  void tearDown() {
    shutdown();
    igtl_.reset();
    stack_.reset();
    nav_.reset();
    if (recorder_) recorder_->close();  // marks the file cleanly closed
    recorder_.reset();
  }

 public:
  std::string recordingPath() const override { return recorder_ ? record_path_ : std::string(); }
  std::string configText() const override { return readWholeFile(config_path_); }

 protected:

  config::AppConfig cfg_;
  control::NavigatorParams nav_params_;
  model::CalibrationVectors calibration_;
  std::string config_path_;
  std::string record_path_;
  std::unique_ptr<session::SessionRecorder> recorder_;  ///< outlives the stack that feeds it
  std::unique_ptr<app::NavigationCycle> nav_;
  std::unique_ptr<app::NavigationStack> stack_;
  LabOptions options_;
  std::unique_ptr<igtl::IgtlServer> igtl_;  ///< reads the stack's buffers: goes first
  std::string igtl_error_;
  const Clock* stack_clock_ = nullptr;
  bool started_ = false;
};

// ---- the simulated cath lab through the real drivers (the default) ----------------------------

class LiveCathLab final : public StackedCathLab {
 public:
  LiveCathLab(config::AppConfig cfg, app::LiveOptions options, std::string config_path, LabOptions lab_options)
      : StackedCathLab(std::move(cfg), std::move(config_path), std::move(lab_options)), live_(cfg_, std::move(options)) {
    buildStack(live_.tracker(), live_.robot(), live_.encoder(), live_.clock(), live_.calibration(), description());
    if (live_.lab()) {
      scene_ = chamberSceneOf(live_.lab()->plant());
      reference_ = live_.lab()->plant().params().reference_landmark;
    }
  }
  ~LiveCathLab() override { tearDown(); }

  std::string description() const override {
    return live_.options().sim ? "simulated cath lab (drivers on pseudo-terminals)"
                               : "hardware: Aurora " + live_.options().aurora_device + ", VXM " + live_.options().vxm_device;
  }
  const Clock& clock() const override { return live_.clock(); }
  bool simulated() const override { return live_.options().sim; }
  std::optional<ChamberScene> chamber() const override { return scene_; }
  bool placeReferenceAt(const std::string& landmark) override {
    if (!live_.lab() || !live_.lab()->plant().setTargetLandmark(landmark)) return false;
    reference_ = landmark;
    return true;
  }
  std::string referenceLandmark() const override { return reference_; }
  void setTrackerLineClosed(bool closed) override {
    // The emulator hangs up like an unplugged cable; it has no way to plug it back in.
    if (!closed || !live_.lab() || line_closed_) return;
    line_closed_ = true;
    live_.lab()->closeAuroraLine();
  }
  bool trackerLineClosed() const override { return line_closed_; }

 private:
  app::LiveSetup live_;
  std::optional<ChamberScene> scene_;
  std::string reference_;
  bool line_closed_ = false;
};

// ---- the simulated cath lab without wire protocols --------------------------------------------

class DirectCathLab final : public StackedCathLab {
 public:
  DirectCathLab(config::AppConfig cfg, sim::PlantParams plant_params, std::string config_path, LabOptions lab_options)
      : StackedCathLab(std::move(cfg), std::move(config_path), std::move(lab_options)),
        plant_(std::move(plant_params)),
        robot_(cfg_.robot, clock_, robotOptions(plant_)),
        encoders_(robot_, clock_),
        source_(plant_, robot_),
        tracker_(source_, clock_, trackerOptions(cfg_)) {
    // Like the pseudo-terminal lab (app/live_setup.cpp): the navigator gets the vectors the
    // calibration procedure (Alg 3.1/3.2) measures on this plant, not the file's bench values.
    buildStack(tracker_, robot_, &encoders_, clock_,
               app::VirtualCathLab(cfg_, plant_.params(), plant_.params().seed).calibrate(cfg_.calibration),
               "simulated cath lab (direct, plant " + plant_.params().name + ")");
    scene_ = chamberSceneOf(plant_);
    reference_ = plant_.params().reference_landmark;
  }
  ~DirectCathLab() override { tearDown(); }

  std::string description() const override { return "simulated cath lab (direct, plant " + plant_.params().name + ")"; }
  const Clock& clock() const override { return clock_; }
  bool simulated() const override { return true; }
  std::optional<ChamberScene> chamber() const override { return scene_; }
  bool placeReferenceAt(const std::string& landmark) override {
    if (!plant_.setTargetLandmark(landmark)) return false;
    reference_ = landmark;
    return true;
  }
  std::string referenceLandmark() const override { return reference_; }
  void setTrackerLineClosed(bool closed) override {
    line_closed_ = closed;
    tracker_.setLineClosed(closed);
  }
  bool trackerLineClosed() const override { return line_closed_; }
  bool trackerLineReconnectable() const override { return true; }

 private:
  static app::SimRobotOptions robotOptions(const sim::CathLabPlant& plant) {
    app::SimRobotOptions o;
    o.start = plant.startHandle();
    return o;
  }
  static app::SimTrackerOptions trackerOptions(const config::AppConfig& cfg) {
    app::SimTrackerOptions o;
    o.frame_rate_hz = cfg.tracker.frame_rate_hz;
    return o;
  }

  SteadyClock clock_;
  sim::CathLabPlant plant_;
  app::SimRobot robot_;
  app::SimEncoders encoders_;
  app::PlantTrackerSource source_;
  app::SimTracker tracker_;
  ChamberScene scene_;
  std::string reference_;
  bool line_closed_ = false;
};

}  // namespace

std::string defaultAppConfigPath() { return (std::filesystem::path(configDir()) / "cathnav.toml").string(); }
std::string defaultPlantConfigPath() { return (std::filesystem::path(configDir()) / "plant" / "default.toml").string(); }

std::string defaultSessionPath() { return newSessionPath("cathnav"); }

std::string newSessionPath(const std::string& prefix) {
  std::filesystem::path dir;
  if (const char* env = std::getenv("CATHNAV_SESSION_DIR"); env && *env) {
    dir = env;
  } else if (const char* xdg = std::getenv("XDG_DATA_HOME"); xdg && *xdg) {
    dir = std::filesystem::path(xdg) / "cathnav" / "sessions";
  } else if (const char* home = std::getenv("HOME"); home && *home) {
    dir = std::filesystem::path(home) / ".local" / "share" / "cathnav" / "sessions";
  } else {
    throw std::runtime_error("no directory for session files: set CATHNAV_SESSION_DIR or HOME, or pass --record FILE");
  }
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error("cannot create the session directory " + dir.string() + ": " + ec.message());
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
  // Two consoles started in the same second get -2, -3, …: a session is never overwritten.
  std::filesystem::path p = dir / (prefix + "-" + stamp + ".session");
  for (int i = 2; std::filesystem::exists(p); ++i) p = dir / (prefix + "-" + stamp + "-" + std::to_string(i) + ".session");
  return p.string();
}

std::unique_ptr<CathLab> makeSimulatedCathLab(const std::string& app_config_path, const std::string& plant_config_path,
                                              const LabOptions& options) {
  app::LiveOptions o;
  o.sim = true;
  o.plant_file = plant_config_path;
  return std::make_unique<LiveCathLab>(config::loadAppConfig(app_config_path), std::move(o), app_config_path, options);
}

std::unique_ptr<CathLab> makeDirectSimulatedCathLab(const std::string& app_config_path, const std::string& plant_config_path,
                                                    const LabOptions& options) {
  return std::make_unique<DirectCathLab>(config::loadAppConfig(app_config_path), sim::loadPlantParams(plant_config_path),
                                         app_config_path, options);
}

std::unique_ptr<CathLab> makeHardwareCathLab(const std::string& app_config_path, const std::string& aurora_device,
                                             const std::string& vxm_device, const std::string& encoder_device,
                                             const LabOptions& options) {
  app::LiveOptions o;
  o.sim = false;
  o.aurora_device = aurora_device;
  o.vxm_device = vxm_device;
  o.encoder_device = encoder_device;
  return std::make_unique<LiveCathLab>(config::loadAppConfig(app_config_path), std::move(o), app_config_path, options);
}

}  // namespace cathnav::ui
