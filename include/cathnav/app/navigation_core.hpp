#pragma once
// What ControlThread runs once per cycle: the navigator of the control layer behind a small
// interface, so that the same thread (with its watchdogs and cross-checks) can also run the
// latency probe of `cathnav-cli bench latency`. NavigatorCore is the real one: it forwards to
// control::Navigator, the same object and the same step() the virtual-time benchmark drives.
#include <memory>
#include <optional>
#include <utility>

#include <Eigen/Core>

#include "cathnav/control/navigator.hpp"
#include "cathnav/session/records.hpp"

namespace cathnav::app {

/// One operator request for the navigator (what the GUI's navigation panel and the CLI send).
struct NavRequest {
  enum class Kind { SetMode, AutomaticGoal, MotorizedGoal, Jog, Assisted, Finish, MarkUndo, StartUndo };
  Kind kind = Kind::Finish;
  control::NavMode mode = control::NavMode::Automatic;
  control::AutomaticGoal automatic;
  control::MotorizedGoal motorized;
  control::JogInput jog;
  control::AssistedInput assisted;

  /// Requests that start (or continue) motion; the others only change settings.
  bool engagesMotion() const {
    return kind == Kind::AutomaticGoal || kind == Kind::MotorizedGoal || kind == Kind::Jog || kind == Kind::StartUndo;
  }
  static NavRequest setMode(control::NavMode m) {
    NavRequest r;
    r.kind = Kind::SetMode;
    r.mode = m;
    return r;
  }
  static NavRequest automaticGoal(const control::AutomaticGoal& g) {
    NavRequest r;
    r.kind = Kind::AutomaticGoal;
    r.automatic = g;
    return r;
  }
};

/// The tracked tip and the tip the model predicts from the robot's positions, in one frame.
struct TipPair {
  Eigen::Vector3d tracked_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d predicted_mm = Eigen::Vector3d::Zero();
};

class NavigationCore {
 public:
  virtual ~NavigationCore() = default;
  virtual void request(const NavRequest& r) = 0;
  virtual void stop() = 0;
  virtual void acknowledge() = 0;
  virtual control::MotionCommand step(const control::TrackerFrame& frame, const control::RobotState& robot, double now_s) = 0;
  virtual control::NavStatus status() const = 0;
  virtual control::NavMode mode() const = 0;
  /// nullopt while no registered prediction exists (no estimate yet, robot moving).
  virtual std::optional<TipPair> tipCrossCheck() const = 0;
  /// The control_cycles row of the last step() (calibration, estimate, λ, δq, target) when this
  /// core keeps one (NavigationCycle, session_cycle.hpp), so that the threads record what the
  /// virtual-time sessions record; nullptr otherwise.
  virtual const session::ControlCycleRecord* lastCycleRecord() const { return nullptr; }
};

class NavigatorCore final : public NavigationCore {
 public:
  NavigatorCore(const control::NavigatorParams& params, const model::CatheterParams& catheter,
                const model::RobotParams& robot, const model::CalibrationVectors& calibration);

  void request(const NavRequest& r) override;
  void stop() override { nav_.stop(); }
  void acknowledge() override { nav_.acknowledge(); }
  control::MotionCommand step(const control::TrackerFrame& frame, const control::RobotState& robot, double now_s) override;
  control::NavStatus status() const override { return nav_.status(); }
  control::NavMode mode() const override { return nav_.mode(); }
  std::optional<TipPair> tipCrossCheck() const override;

  const control::Navigator& navigator() const { return nav_; }

 private:
  model::CatheterParams catheter_;
  control::Navigator nav_;
  bool robot_idle_ = false;
  // Offset between the joints the handle maps give and the navigator's estimate in its frame F.
  // The twist θ2 cannot be observed while the shaft is nearly straight, so the offset follows
  // the navigator's estimates until one is taken at a deflection of at least
  // kRegistrationDeflectionRad; from then on (for the rest of the task) the prediction follows
  // the robot alone and the check is armed.
  static constexpr double kRegistrationDeflectionRad = 15.0 * 3.14159265358979323846 / 180.0;
  std::optional<Eigen::Vector2d> registration_theta_;  // (θ2, θ3) estimate − map
  Eigen::Vector3d registration_offset_mm_ = Eigen::Vector3d::Zero();  // tracked − predicted then
  model::ShaftJoints registered_estimate_;
  bool registration_frozen_ = false;
  model::ShaftJoints predictedJoints() const;
};

}  // namespace cathnav::app
