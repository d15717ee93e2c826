#pragma once
// Doubles and helpers for the application-thread tests: a scripted navigation core, a scripted
// tracker source, and a bounded wait on the stack's snapshots. Waiting polls a condition; no
// test asserts on how long a sleep took.
#include <chrono>
#include <fstream>
#include <functional>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <thread>

#include "cathnav/app/navigation_core.hpp"
#include "cathnav/app/navigation_stack.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/sim/tracker_source.hpp"

namespace cathnav::app::testing {

/// A file's whole text (empty when it cannot be read).
inline std::string readTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline config::AppConfig shippedConfig() {
  return config::loadAppConfig(std::string(CATHNAV_SOURCE_DIR) + "/config/cathnav.toml");
}

inline sim::PlantParams defaultPlant() {
  return sim::loadPlantParams(std::string(CATHNAV_SOURCE_DIR) + "/config/plant/default.toml");
}

/// Polls `done` every millisecond until it holds or `timeout_s` passes; returns whether it held.
inline bool waitUntil(const std::function<bool()>& done, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return done();
}

/// Moves the travel axis back and forth between two targets whenever the robot is free and a
/// task is engaged; honours stop() and acknowledge() like the navigator's state machine does.
class ShuttleCore final : public NavigationCore {
 public:
  ShuttleCore(model::HandlePosition a, model::HandlePosition b, control::NavMode mode = control::NavMode::Motorized)
      : a_(a), b_(b), mode_(mode) {}

  void request(const NavRequest& r) override {
    std::lock_guard<std::mutex> lock(m_);
    if (r.kind == NavRequest::Kind::SetMode) mode_ = r.mode;
    if (r.engagesMotion()) {
      state_ = control::NavState::Navigating;
      ++engagements_;
    }
  }
  void stop() override {
    std::lock_guard<std::mutex> lock(m_);
    if (state_ != control::NavState::Fault) state_ = control::NavState::Stopped;
  }
  void acknowledge() override {
    std::lock_guard<std::mutex> lock(m_);
    state_ = control::NavState::Idle;
  }
  control::MotionCommand step(const control::TrackerFrame& frame, const control::RobotState& robot, double now_s) override {
    std::lock_guard<std::mutex> lock(m_);
    (void)now_s;
    last_frame_ = frame;
    last_robot_ = robot;
    if (state_ != control::NavState::Navigating || robot.busy) return control::MotionCommand::none();
    control::MotionCommand c;
    c.kind = control::MotionCommand::Kind::Move;
    c.target = toward_b_ ? b_ : a_;
    if (!one_way_) toward_b_ = !toward_b_;
    c.phase = {0, 0, 0};
    c.speed_units_s = speed_;
    ++moves_;
    return c;
  }
  control::NavStatus status() const override {
    std::lock_guard<std::mutex> lock(m_);
    control::NavStatus s;
    s.state = state_;
    s.mode = mode_;
    return s;
  }
  control::NavMode mode() const override {
    std::lock_guard<std::mutex> lock(m_);
    return mode_;
  }
  std::optional<TipPair> tipCrossCheck() const override {
    std::lock_guard<std::mutex> lock(m_);
    return tip_pair_;
  }

  void setTipPair(std::optional<TipPair> p) {
    std::lock_guard<std::mutex> lock(m_);
    tip_pair_ = p;
  }
  /// Only ever move to b (the robot then stands still there).
  void setOneWay(bool one_way) {
    std::lock_guard<std::mutex> lock(m_);
    one_way_ = one_way;
  }
  void setSpeeds(std::array<double, 3> s) {
    std::lock_guard<std::mutex> lock(m_);
    speed_ = s;
  }
  int engagements() const {
    std::lock_guard<std::mutex> lock(m_);
    return engagements_;
  }
  control::TrackerFrame lastFrame() const {
    std::lock_guard<std::mutex> lock(m_);
    return last_frame_;
  }

 private:
  mutable std::mutex m_;
  model::HandlePosition a_, b_;
  control::NavMode mode_;
  control::NavState state_ = control::NavState::Idle;
  bool toward_b_ = true;
  bool one_way_ = false;
  std::array<double, 3> speed_{0, 0, 0};
  int moves_ = 0;
  int engagements_ = 0;
  std::optional<TipPair> tip_pair_;
  control::TrackerFrame last_frame_;
  control::RobotState last_robot_;
};

/// Three coils at fixed poses; status and RMS of each can be changed from the test.
class ScriptedSource final : public sim::TrackerSource {
 public:
  sim::TrackerSample sample(double t_s) override {
    (void)t_s;
    std::lock_guard<std::mutex> lock(m_);
    return sample_;
  }
  ScriptedSource() {
    for (int i = 0; i < 3; ++i) {
      sample_[static_cast<std::size_t>(i)].pose.position_mm = Eigen::Vector3d(10.0 * i, 0, -200);
      sample_[static_cast<std::size_t>(i)].rms_error = 0.05;
    }
  }
  template <class F>
  void edit(sim::SensorSlot slot, F f) {
    std::lock_guard<std::mutex> lock(m_);
    f(sample_[static_cast<std::size_t>(slot)]);
  }

 private:
  std::mutex m_;
  sim::TrackerSample sample_{};
};

}  // namespace cathnav::app::testing
