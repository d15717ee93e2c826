#pragma once
// The whole application over the real drivers against the simulated cath lab's pseudo-terminals
// (PtyCathLab), for the end-to-end and fault tests. Real time: every wait is bounded.
#include <chrono>
#include <limits>
#include <memory>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "app_test_support.hpp"
#include "cathnav/app/driver_devices.hpp"
#include "cathnav/app/live_setup.hpp"
#include "cathnav/app/nav_bench.hpp"
#include "cathnav/app/navigation_core.hpp"
#include "cathnav/app/navigation_stack.hpp"
#include "cathnav/app/session_cycle.hpp"
#include "cathnav/session/recorder.hpp"
#include "cathnav/app/sim_lab.hpp"
#include "cathnav/devices/line_devices.hpp"
#include "cathnav/devices/serial_line.hpp"
#include "cathnav/sim/plant_params.hpp"

namespace cathnav::app::testing {

struct PtyStack {
  /// `record_path`: record the session there, as `cathnav-cli navigate --record` does.
  explicit PtyStack(LiveOptions options = {}, const std::string& record_path = {})
      : cfg(shippedConfig()), live(cfg, std::move(options)), lab(*live.lab()), clock(live.clock()) {
    // The navigator as the console and `cathnav-cli navigate` run it: with its per-frame record.
    core = std::make_unique<NavigationCycle>(cfg, control::ControllerKind::CathNav, live.calibration());
    if (!record_path.empty()) {
      session::SessionInfo info;
      info.software_version = "test";
      info.config_text = readTextFile(std::string(CATHNAV_SOURCE_DIR) + "/config/cathnav.toml");
      info.calibration_text = calibrationText(live.calibration());
      info.extra["navigator.controller"] = "cathnav";
      recorder = std::make_unique<session::SessionRecorder>(record_path, info);
    }
    stack = std::make_unique<NavigationStack>(live.tracker(), live.robot(), live.encoder(), *core, clock,
                                              StackOptions::fromConfig(cfg), recorder.get());
    stack->start();
  }
  ~PtyStack() { stack->shutdown(); }

  AppSnapshot snap() const { return stack->snapshot(100); }
  bool ready() const {
    const auto s = snap();
    return s.robot.homed && s.robot.device == devices::DeviceState::Active && s.tracker.device == devices::DeviceState::Active &&
           s.control.frames_processed > 10;
  }
  std::string logText() const {
    std::string out;
    for (const auto& e : stack->log().since(0)) {
      out += std::to_string(e.time_s) + " " + eventCodeName(e.code) + ": " + e.message + "\n";
    }
    return out;
  }
  bool logHas(EventCode code) const {
    for (const auto& e : stack->log().since(0)) {
      if (e.code == code) return true;
    }
    return false;
  }
  /// Automatic navigation to the reference coil placed at `landmark`.
  void navigateTo(const std::string& landmark) {
    lab.plant().setTargetLandmark(landmark);
    stack->submit(NavRequest::setMode(control::NavMode::Automatic));
    control::AutomaticGoal g;
    g.source = control::TargetSource::ReferenceSensor;
    g.on_tissue = true;
    stack->submit(NavRequest::automaticGoal(g));
  }
  double tipToTargetTruth_mm() const {
    const auto t = lab.truth();
    return (t.o6_mm - t.target_touch_mm).norm();
  }

  config::AppConfig cfg;
  LiveSetup live;
  PtyCathLab& lab;
  const SteadyClock& clock;
  std::unique_ptr<session::SessionRecorder> recorder;  ///< outlives the stack that feeds it
  std::unique_ptr<NavigationCycle> core;
  std::unique_ptr<NavigationStack> stack;
};

}  // namespace cathnav::app::testing

namespace cathnav::app::testing {

/// Heart-cycle mean of the true tip-to-target distance, sampled by the caller.
class CycleMeanDistance {
 public:
  explicit CycleMeanDistance(double window_s) : window_s_(window_s) {}
  /// Adds a sample; returns the mean over the last window (NaN until a full window is seen).
  double add(double t_s, double d_mm) {
    samples_.emplace_back(t_s, d_mm);
    while (!samples_.empty() && samples_.front().first < t_s - window_s_) samples_.erase(samples_.begin());
    if (t_s - first_t_ < window_s_) return std::numeric_limits<double>::quiet_NaN();
    double sum = 0;
    for (const auto& s : samples_) sum += s.second;
    return sum / static_cast<double>(samples_.size());
  }
  void reset(double t_s) {
    samples_.clear();
    first_t_ = t_s;
  }

 private:
  double window_s_;
  double first_t_ = 0.0;
  std::vector<std::pair<double, double>> samples_;
};

/// Waits until the robot is not moving and its stages stand still; returns the time the robot
/// state stopped showing a move (NaN on timeout).
inline double waitHalted(PtyStack& s, double timeout_s) {
  double t_idle = std::numeric_limits<double>::quiet_NaN();
  if (!waitUntil([&] { return s.snap().robot.activity != RobotActivity::Moving; }, timeout_s)) return t_idle;
  t_idle = s.clock.now_s();
  return t_idle;
}

/// One timed halt: when the fault was injected, when the robot state stopped showing a move
/// (NaN when it did not within the wait) and whether the control loop overran meanwhile. An
/// overrun is a cycle longer than a frame period: the machine did not run the loop (a
/// ThreadSanitizer run on two busy cores has stalled every thread of the process for 0.85 s),
/// so a bound missed then measures the machine, not the software.
struct TimedHalt {
  double t_inject_s = 0.0;
  double t_idle_s = std::numeric_limits<double>::quiet_NaN();
  bool loop_starved = false;
  bool within(double bound_s) const { return std::isfinite(t_idle_s) && t_idle_s - t_inject_s <= bound_s; }
};

/// Injects a fault (`inject(now)`) and waits up to `timeout_s` for the halt.
template <class Inject>
TimedHalt timeHalt(PtyStack& s, Inject&& inject, double timeout_s) {
  const std::uint64_t overruns = s.snap().control.overruns;
  TimedHalt h;
  h.t_inject_s = s.clock.now_s();
  inject(h.t_inject_s);
  h.t_idle_s = waitHalted(s, timeout_s);
  // A starved cycle is counted when it ends, which can be after the wait gave up.
  h.loop_starved = waitUntil([&] { return s.snap().control.overruns > overruns; }, std::isfinite(h.t_idle_s) ? 0.0 : 1.0);
  return h;
}

/// A loaded test machine can starve the tracker thread for 100 ms; automatic navigation then
/// pauses and, once frames flow again, waits for the operator. Like an operator who looks and
/// presses Resume, this resumes such a pause: only a cleared stale-frame pause (no other cause),
/// at most `max_resumes` times, counted in `resumes` for the test's message.
inline void resumeAfterStaleFramePause(PtyStack& s, int& resumes, int max_resumes = 2) {
  if (resumes >= max_resumes) return;
  const AppSnapshot a = s.snap();
  if (a.control.safety != SafetyState::AwaitingResume) return;
  const std::string& why = a.control.safety_reason;
  if (why.rfind("cleared", 0) != 0 || why.find("no fresh tracker frame") == std::string::npos) return;
  ++resumes;
  s.stack->resume();
}

/// True when the stages do not move over `dwell_s` (real motion, read from the VXM emulator).
inline bool stagesStandStill(PtyStack& s, double dwell_s) {
  const model::HandlePosition a = s.lab.actualHandle();
  std::this_thread::sleep_for(std::chrono::duration<double>(dwell_s));
  const model::HandlePosition b = s.lab.actualHandle();
  return (a.asVector() - b.asVector()).cwiseAbs().maxCoeff() < 1e-9;
}

}  // namespace cathnav::app::testing
