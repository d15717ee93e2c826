#include "cathnav/common/realtime.hpp"
#include "cathnav/app/vxm_thread.hpp"
#include "cathnav/common/text_format.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "cathnav/devices/vxm_protocol.hpp"

namespace cathnav::app {

using model::Axis;
using Outcome = RobotMoveResult::Outcome;

namespace {
}  // namespace

const char* robotMoveOutcomeName(Outcome o) {
  switch (o) {
    case Outcome::Completed: return "completed";
    case Outcome::Stopped: return "stopped";
    case Outcome::TimedOut: return "timed out";
    case Outcome::LimitTripped: return "limit tripped";
    case Outcome::Refused: return "refused";
  }
  return "?";
}

const char* trackerPollStatusName(TrackerPoll::Status s) {
  switch (s) {
    case TrackerPoll::Status::Frame: return "frame";
    case TrackerPoll::Status::Rejected: return "rejected";
    case TrackerPoll::Status::Timeout: return "timeout";
    case TrackerPoll::Status::DeviceError: return "device error";
  }
  return "?";
}

VxmThread::VxmThread(RobotDevice& robot, MotionQueue& queue, MotionInterlock& interlock,
                     LatestValueBuffer<RobotState>& state_out, FaultLog& log, const Clock& clock, VxmThreadOptions options,
                     SessionSink* sink)
    : robot_(robot),
      queue_(queue),
      interlock_(interlock),
      state_out_(state_out),
      log_(log),
      clock_(clock),
      options_(std::move(options)),
      sink_(sink),
      policy_(options_.error_repeat_window_s) {}

VxmThread::~VxmThread() { stop(); }

void VxmThread::start() {
  if (thread_.joinable()) return;
  quit_ = false;
  thread_ = std::thread([this] {
    const RealtimeRequest rt = requestRealtimePriority(options_.realtime_priority);
    logEvent(EventSeverity::Info, EventCode::ThreadScheduling, "VXM thread: " + rt.detail);
    startUp();
    while (!quit_.load()) serviceOnce();
    robot_.shutdown();
    state_.device = robot_.state();
    state_.activity = RobotActivity::Idle;
    publish();
  });
}

void VxmThread::stop() {
  if (!thread_.joinable()) return;
  quit_ = true;
  // A move or homing in progress must end now, not when it would have finished.
  interlock_.engage(HaltReason::Shutdown);
  queue_.interrupt();
  thread_.join();
}

void VxmThread::requestHoming() {
  std::lock_guard<std::mutex> lock(requests_mutex_);
  want_homing_ = true;
  queue_.interrupt();
}

void VxmThread::acknowledgeFault() {
  std::lock_guard<std::mutex> lock(requests_mutex_);
  want_ack_ = true;
  queue_.interrupt();
}

void VxmThread::requestDeviceReset() {
  std::lock_guard<std::mutex> lock(requests_mutex_);
  want_reset_ = true;
  queue_.interrupt();
}

void VxmThread::raiseFault(const std::string& reason) {
  std::lock_guard<std::mutex> lock(requests_mutex_);
  external_fault_ = reason;
  queue_.interrupt();
}

void VxmThread::logEvent(EventSeverity sev, EventCode code, const std::string& msg) {
  log_.append(clock_.now_s(), sev, EventSource::Robot, code, msg);
}

void VxmThread::publish() {
  state_.updated_s = clock_.now_s();
  state_.device = robot_.state();
  state_.stop_latched = robot_.stopRequested();
  state_.homed = !needs_homing_;
  state_out_.publish(state_);
}

bool VxmThread::startUp() {
  idle_since_s_ = clock_.now_s();
  if (!bringUp()) return false;
  if (options_.home_on_start) homeAll();
  idle_since_s_ = clock_.now_s();
  return robot_.state() == devices::DeviceState::Active;
}

bool VxmThread::bringUp() {
  try {
    if (robot_.state() == devices::DeviceState::Error) robot_.reset();
    if (robot_.state() == devices::DeviceState::Unconfigured) robot_.configure();
    if (robot_.state() == devices::DeviceState::Inactive) robot_.activate();
    state_.commanded = robot_.readPositions();
    state_.move_from = state_.commanded;
    state_.target = state_.commanded;
    state_.activity = RobotActivity::Idle;
    needs_homing_ = true;  // a (re)configured device has lost its zero references
  } catch (const std::exception& e) {
    publish();
    deviceFailed(std::string("start-up failed: ") + e.what());
    return robot_.state() == devices::DeviceState::Active;
  }
  logEvent(EventSeverity::Info, EventCode::RobotStarted, robot_.name() + " active");
  publish();
  return true;
}

void VxmThread::deviceFailed(const std::string& what) {
  state_.last_error = what;
  logEvent(EventSeverity::Fault, EventCode::RobotLinkError, robot_.name() + ": " + what);
  if (policy_.onError(clock_.now_s(), what) == ErrorOutcome::StayDown) {
    logEvent(EventSeverity::Fault, EventCode::RobotDown,
             robot_.name() + " failed again within " + formatNumber(policy_.repeatWindow_s(), "%.3g") +
                 " s: it stays down until the operator resets it (" + what + ")");
    publish();
    return;
  }
  // First error: re-initialise (the driver goes back through Unconfigured, values reset).
  if (bringUp()) logEvent(EventSeverity::Warning, EventCode::RobotReinitialized, robot_.name() + " re-initialised after: " + what);
}

void VxmThread::latchFault(const std::string& reason, EventCode code) {
  interlock_.engage(HaltReason::Fault);
  const bool first = !state_.fault;
  if (first) ++state_.fault_generation;
  state_.fault = true;
  state_.fault_reason = reason;
  needs_homing_ = true;  // lost steps or a kill at speed: the zero references cannot be trusted
  if (first) logEvent(EventSeverity::Fault, code, reason);
  publish();
}

void VxmThread::processRequests() {
  bool homing = false, ack = false, reset = false;
  std::optional<std::string> fault;
  {
    std::lock_guard<std::mutex> lock(requests_mutex_);
    std::swap(homing, want_homing_);
    std::swap(ack, want_ack_);
    std::swap(reset, want_reset_);
    fault.swap(external_fault_);
  }
  if (fault) latchFault(*fault, EventCode::FollowingError);
  if (ack && state_.fault) {
    state_.fault = false;
    state_.fault_reason.clear();
    publish();
  }
  if (reset) {
    policy_.operatorReset();
    bringUp();
  }
  if (homing) homeAll();
}

void VxmThread::homeAll() {
  if (robot_.state() != devices::DeviceState::Active) {
    logEvent(EventSeverity::Warning, EventCode::HomingFailed,
             std::string("homing refused: the robot is ") + devices::deviceStateName(robot_.state()));
    return;
  }
  if (interlock_.engaged() || state_.fault) {
    logEvent(EventSeverity::Warning, EventCode::HomingFailed,
             "homing refused: motion is halted (" + haltReasonsText(interlock_.reasons()) +
                 (state_.fault ? "; acknowledge the fault first" : "") + ")");
    return;
  }
  logEvent(EventSeverity::Info, EventCode::HomingStarted, "homing all axes");
  state_.activity = RobotActivity::Homing;
  state_.move_started_s = clock_.now_s();
  publish();
  for (Axis a : options_.homing_order) {
    RobotMoveResult r;
    try {
      r = robot_.home(a);
    } catch (const std::exception& e) {
      state_.activity = RobotActivity::Idle;
      latchFault(std::string("homing ") + model::axisName(a) + " failed: " + e.what(), EventCode::HomingFailed);
      deviceFailed(e.what());
      return;
    }
    state_.commanded = r.position;
    if (r.outcome != Outcome::Completed) {
      state_.activity = RobotActivity::Idle;
      if (r.outcome == Outcome::Stopped) {
        logEvent(EventSeverity::Warning, EventCode::HomingFailed, std::string("homing ") + model::axisName(a) + " stopped");
        publish();
      } else {
        latchFault(std::string("homing ") + model::axisName(a) + " " + robotMoveOutcomeName(r.outcome) + ": " + r.message,
                   EventCode::HomingFailed);
        if (robot_.state() == devices::DeviceState::Error) deviceFailed(r.message);
      }
      return;
    }
  }
  try {
    state_.commanded = robot_.readPositions();
  } catch (const std::exception& e) {
    state_.activity = RobotActivity::Idle;
    latchFault(std::string("reading positions after homing failed: ") + e.what(), EventCode::RobotLinkError);
    deviceFailed(e.what());
    return;
  }
  state_.move_from = state_.target = state_.commanded;
  state_.activity = RobotActivity::Idle;
  needs_homing_ = false;
  ++state_.homing_count;
  logEvent(EventSeverity::Info, EventCode::HomingDone,
           "homed: travel " + formatNumber(state_.commanded.travel_mm, "%.2f") + " mm, twist " + formatNumber(state_.commanded.twist_deg, "%.2f") +
               "°, knob " + formatNumber(state_.commanded.knob_deg, "%.2f") + "°");
  publish();
}

void VxmThread::serviceOnce() {
  processRequests();
  interlock_.finishMomentaryHalt();
  const auto wait = std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::duration<double>(options_.queue_wait_s));
  const auto cmd = queue_.pop(wait);
  if (!cmd) return;
  executeCommand(*cmd, idle_since_s_);
  if (state_.last_finished_command_id < cmd->id) {
    state_.last_finished_command_id = cmd->id;
    publish();
  }
  interlock_.finishMomentaryHalt();
  idle_since_s_ = clock_.now_s();
}

bool VxmThread::gateAllows(const QueuedMotion& cmd, std::string& why) const {
  if (cmd.command.kind != control::MotionCommand::Kind::Move) {
    why = "only moves are queued (halts go through the interlock)";
    return false;
  }
  if (robot_.state() != devices::DeviceState::Active) {
    why = std::string("robot is ") + devices::deviceStateName(robot_.state()) + ", not active";
    return false;
  }
  if (interlock_.engaged()) {
    why = "motion halted: " + haltReasonsText(interlock_.reasons());
    return false;
  }
  if (state_.fault) {
    why = "robot fault not acknowledged: " + state_.fault_reason;
    return false;
  }
  if (needs_homing_) {
    why = "robot not homed";
    return false;
  }
  for (Axis a : model::kAllAxes) {
    const double v = model::handleValue(cmd.command.target, a);
    if (cmd.command.moves(a) && !(std::isfinite(v) && options_.robot.axis(a).withinLimits(v))) {
      why = std::string(model::axisName(a)) + " target " + formatNumber(v, "%.3g") + " outside [" + formatNumber(options_.robot.axis(a).min_units, "%.3g") + ", " +
            formatNumber(options_.robot.axis(a).max_units, "%.3g") + "]";
      return false;
    }
  }
  return true;
}

double VxmThread::estimateMoveTime_s(const model::HandlePosition& from, const model::HandlePosition& to,
                                     const std::array<double, 3>& speeds) const {
  // Sum over axes: the VXM runs one motor per unit at a time, so the sum bounds the run.
  double total = 0.0;
  for (Axis a : model::kAllAxes) {
    const model::AxisParams& p = options_.robot.axis(a);
    const std::int64_t steps = p.toSteps(model::handleValue(to, a)) - p.toSteps(model::handleValue(from, a));
    if (steps == 0) continue;
    const double v = speeds[static_cast<int>(a)] > 0 ? std::min(speeds[static_cast<int>(a)], p.max_speed_units_s) : p.max_speed_units_s;
    const int sps = std::clamp(static_cast<int>(std::lround(v / p.unitsPerStep())), devices::vxm::kMinSpeedSps, devices::vxm::kMaxSpeedSps);
    total += devices::vxm::trapezoidMoveTime_s(std::llabs(steps), sps, p.acceleration);
  }
  return total;
}

void VxmThread::executeCommand(const QueuedMotion& cmd, double idle_ref_s) {
  std::string why;
  if (!gateAllows(cmd, why)) {
    ++state_.commands_refused;
    if (why != state_.last_error) logEvent(EventSeverity::Warning, EventCode::MotionRefused, "move " + std::to_string(cmd.id) + " refused: " + why);
    state_.last_error = why;
    publish();
    return;
  }
  const bool pipeline_sample = cmd.decided_on_fresh_frame && cmd.source_frame_received_s >= idle_ref_s;
  if (!pipeline_sample) ++queued_behind_;
  const int phases = cmd.command.phaseCount();
  for (int phase = 0; phase < phases; ++phase) {
    model::HandlePosition target = state_.commanded;
    bool any = false;
    for (Axis a : model::kAllAxes) {
      if (cmd.command.phase[static_cast<int>(a)] != phase) continue;
      model::setHandleValue(target, a, model::handleValue(cmd.command.target, a));
      any = true;
    }
    if (!any) continue;
    state_.activity = RobotActivity::Moving;
    state_.active_command_id = cmd.id;
    state_.move_from = state_.commanded;
    state_.target = target;
    state_.move_started_s = clock_.now_s();
    state_.move_expected_end_s = state_.move_started_s + estimateMoveTime_s(state_.commanded, target, cmd.command.speed_units_s);
    publish();

    RobotMoveResult r;
    try {
      r = robot_.moveTo(target, cmd.command.speed_units_s);
    } catch (const std::exception& e) {
      state_.activity = RobotActivity::Idle;
      state_.active_command_id = 0;
      latchFault(std::string("move failed: ") + e.what(), EventCode::RobotLinkError);
      deviceFailed(e.what());
      return;
    }
    const double now = clock_.now_s();
    if (phase == 0 && pipeline_sample && std::isfinite(r.first_byte_written_s) && cmd.source_frame_received_s > 0.0) {
      latency_.add(r.first_byte_written_s - cmd.source_frame_received_s);
    }
    if (sink_) {
      // ControlThread records the command when it is decided (motion_commands); here what the
      // VXM did with it: the program sent, then (once the last phase is over) the outcome.
      if (!r.program.empty()) sink_->vxmReply(r.first_byte_written_s, 0, "sent " + r.program);
      const bool last = r.outcome != Outcome::Completed || phase == phases - 1;
      if (last) sink_->vxmReply(now, cmd.id, robotMoveOutcomeName(r.outcome) + (r.message.empty() ? std::string() : ": " + r.message));
      sink_->stagePositions(now, "vxm", r.position);
    }
    state_.commanded = r.position;
    state_.activity = RobotActivity::Idle;
    state_.active_command_id = 0;
    switch (r.outcome) {
      case Outcome::Completed:
        state_.last_completed_command_id = cmd.id;
        ++state_.moves_completed;
        state_.last_error.clear();
        break;
      case Outcome::Stopped:
        ++state_.moves_killed;
        logEvent(EventSeverity::Info, EventCode::RobotKilled, "move " + std::to_string(cmd.id) + " stopped: " + r.message);
        publish();
        return;
      case Outcome::Refused:
        ++state_.commands_refused;
        state_.last_error = r.message;
        logEvent(EventSeverity::Warning, EventCode::MotionRefused, "move " + std::to_string(cmd.id) + " refused by the driver: " + r.message);
        publish();
        return;
      case Outcome::TimedOut:
        ++state_.moves_killed;
        latchFault("VXM silent past the expected completion: " + r.message, EventCode::RobotCompletionTimeout);
        deviceFailed(r.message);
        return;
      case Outcome::LimitTripped:
        ++state_.moves_killed;
        latchFault("limit switch tripped: " + r.message, EventCode::RobotLimitTripped);
        deviceFailed(r.message);
        return;
    }
  }
  publish();
}

}  // namespace cathnav::app
