#include "cathnav/common/realtime.hpp"
#include "cathnav/app/control_thread.hpp"

#include "cathnav/app/session_cycle.hpp"
#include "cathnav/common/text_format.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

namespace cathnav::app {

namespace {
// How much later than the VXM thread's own report (deadline + K time-out) the control thread's
// backstop fires: above the host stalls seen on the development VM (up to about 110 ms).
constexpr double kBackstopSlack_s = 0.15;
}  // namespace

using model::Axis;

namespace {
const char* unitOf(Axis a) { return a == Axis::Travel ? "mm" : "°"; }
}  // namespace

const char* safetyStateName(SafetyState s) {
  switch (s) {
    case SafetyState::Normal: return "normal";
    case SafetyState::Slowed: return "slowed";
    case SafetyState::Paused: return "paused";
    case SafetyState::AwaitingResume: return "awaiting resume";
    case SafetyState::Stopped: return "stopped";
    case SafetyState::Fault: return "FAULT";
  }
  return "?";
}

ControlThreadOptions ControlThreadOptions::fromConfig(const config::AppConfig& cfg) {
  ControlThreadOptions o;
  o.frame_period_s = 1.0 / cfg.tracker.frame_rate_hz;
  o.stale_after_s = cfg.tracker.stale_after_s;
  o.quality.rms_slow = cfg.tracker.rms_slow_threshold;
  o.quality.rms_stop = cfg.tracker.rms_stop_threshold;
  o.quality.degraded_stop_after_s = cfg.safety.degraded_stop_after_s;
  o.quality.slow_speed_fraction = cfg.safety.slow_speed_fraction;
  o.quality.not_tracked_after_s = cfg.safety.sensor_lost_after_s;
  o.following_distance_units = {cfg.safety.following_error_travel_mm, cfg.safety.following_error_twist_deg,
                                cfg.safety.following_error_knob_deg};
  o.following_latency_s = cfg.safety.following_error_latency_s;
  o.tip_disagreement_mm = cfg.safety.tip_disagreement_mm;
  o.tip_disagreement_fault_s = cfg.safety.tip_disagreement_fault_s;
  o.completion_factor = 1.0 + cfg.safety.vxm_completion_margin_fraction;
  o.completion_margin_s = cfg.safety.vxm_completion_margin_s;
  // After its deadline the VXM thread sends K and waits kill_reply_timeout_s for the '^' before
  // it reports the timeout. One frame period more left 25 ms for that report to arrive, and a
  // 100-ms host stall on this VM made the backstop fire first (FaultsPty.WhenTheVxmFreezes…,
  // release tree, session 18). The backstop is for a VXM thread that is stuck, not late.
  o.backstop_margin_s = cfg.safety.kill_reply_timeout_s + kBackstopSlack_s;
  o.timing_fault_factor = cfg.safety.timing_fault_factor;
  o.timing_window_s = cfg.safety.timing_window_s;
  return o;
}

ControlThread::ControlThread(NavigationCore& nav, LatestValueBuffer<PoseFrame>& frames,
                             LatestValueBuffer<TrackerStatus>& tracker_status, LatestValueBuffer<RobotState>& robot_state,
                             MotionQueue& queue, MotionInterlock& interlock, VxmThread& vxm, FaultLog& log, const Clock& clock,
                             LatestValueBuffer<ControlStatus>& status_out, ControlThreadOptions options,
                             const LatestValueBuffer<EncoderReading>* encoder_readings, SessionSink* sink)
    : nav_(nav),
      frames_(frames),
      tracker_status_(tracker_status),
      robot_state_(robot_state),
      queue_(queue),
      interlock_(interlock),
      vxm_(vxm),
      log_(log),
      clock_(clock),
      status_out_(status_out),
      options_(options),
      encoder_readings_(encoder_readings),
      sink_(sink),
      frame_watchdog_(options.stale_after_s),
      timing_(options.frame_period_s, options.timing_fault_factor,
              std::max(options.timing_window_s, 2.0 * options.frame_period_s)),
      quality_(options.quality),
      following_(options.following_distance_units, options.following_latency_s),
      tip_check_(options.tip_disagreement_mm, options.tip_disagreement_fault_s) {
  status_.encoder.present = encoder_readings_ != nullptr;
}

ControlThread::~ControlThread() { stop(); }

void ControlThread::arm() {
  const double now = clock_.now_s();
  frame_watchdog_.arm(now);
  if (sink_ && sink_->active()) {
    // The navigator is handed a stale frame with no valid pose (toNavFrame). The replay rebuilds
    // that judgement from the recorded frames with the same watchdog, started at the same time
    // (session_cycle.hpp: kMetaFrameWatchdog*).
    char b[40];
    std::snprintf(b, sizeof b, "%.17g", options_.stale_after_s);
    sink_->push(session::MetaRecord{kMetaFrameWatchdogPeriod, b});
    std::snprintf(b, sizeof b, "%.17g", now);
    sink_->push(session::MetaRecord{kMetaFrameWatchdogArmed, b});
    // Every call on the navigator is recorded from here on (recordNavigatorCall): the replay
    // takes those rows, not the operator's, even in a session where none was made.
    sink_->push(session::MetaRecord{kMetaNavigatorCalls, "1"});
  }
}

void ControlThread::start() {
  if (thread_.joinable()) return;
  quit_ = false;
  arm();
  thread_ = std::thread([this] {
    {
      const RealtimeRequest rt = requestRealtimePriority(options_.realtime_priority);
      logEvent(EventSeverity::Info, EventSource::System, EventCode::ThreadScheduling,
               "control thread: " + rt.detail);
    }
    while (!quit_.load()) {
      const double now = clock_.now_s();
      // Frames wake the cycle. Without one, wake half a period after the next frame was due
      // (so that cycles between frames stay rare), and right at the watchdog's deadline so a
      // silent tracker is noticed within a millisecond of it.
      const double last_fresh = frame_watchdog_.deadline_s() - options_.stale_after_s;
      double wake = std::max(now + 0.001, last_fresh + 1.5 * options_.frame_period_s);
      wake = std::min(wake, std::max(now, frame_watchdog_.deadline_s()) + 0.0005);
      const double timeout_s = std::max(wake - now, 0.0005);
      const auto f = frames_.waitNewerThan(last_frame_seq_, std::chrono::duration_cast<std::chrono::nanoseconds>(
                                                                 std::chrono::duration<double>(timeout_s)));
      if (quit_.load()) break;
      cycle(f);
    }
  });
}

void ControlThread::stop() {
  if (!thread_.joinable()) return;
  quit_ = true;
  frames_.close();
  thread_.join();
}

// ---- operator ---------------------------------------------------------------------------------

void ControlThread::stopNow(const std::string& source) {
  interlock_.engage(HaltReason::OperatorStop);
  log_.append(clock_.now_s(), EventSeverity::Warning, EventSource::Operator, EventCode::StopRequested, "STOP (" + source + ")");
  std::lock_guard<std::mutex> lock(operator_mutex_);
  operator_.stop = true;
  operator_.stop_source = source;
}

void ControlThread::resume() {
  std::lock_guard<std::mutex> lock(operator_mutex_);
  operator_.resume = true;
}

void ControlThread::acknowledgeFault() {
  std::lock_guard<std::mutex> lock(operator_mutex_);
  operator_.ack = true;
}

void ControlThread::submit(const NavRequest& request) {
  std::lock_guard<std::mutex> lock(operator_mutex_);
  operator_.requests.push_back(request);
}

void ControlThread::requestHoming() {
  std::lock_guard<std::mutex> lock(operator_mutex_);
  operator_.homing = true;
}

void ControlThread::logEvent(EventSeverity sev, EventSource src, EventCode code, const std::string& msg) {
  log_.append(clock_.now_s(), sev, src, code, msg);
}

void ControlThread::applyOperator(double now) {
  Operator op;
  {
    std::lock_guard<std::mutex> lock(operator_mutex_);
    std::swap(op, operator_);
  }
  if (op.stop) {
    navStop(now);
    stop_reason_ = "STOP pressed (" + op.stop_source + "): press Resume or start a new task";
    if (sink_) sink_->userAction(now, SessionAction::kStop, op.stop_source);
  }
  if (op.ack) {
    if (sink_) sink_->userAction(now, SessionAction::kAcknowledge, fault_reason_);
    if (!fault_) {
      navAcknowledge(now);  // a stalled or stopped navigator goes back to Idle
    } else {
      const auto ts = tracker_status_.latest();
      const auto rs = robot_state_.latest();
      std::string refusal;
      if (ts && ts->value.down) refusal = "the tracker is still down: reset it first";
      if (rs && rs->value.device == devices::DeviceState::Error) refusal = "the robot is still down: reset it first";
      if (!refusal.empty()) {
        logEvent(EventSeverity::Warning, EventSource::Operator, EventCode::FaultAcknowledged, "acknowledgement refused: " + refusal);
      } else {
        fault_ = false;
        if (rs) acked_robot_fault_generation_ = rs->value.fault_generation;
        logEvent(EventSeverity::Info, EventSource::Operator, EventCode::FaultAcknowledged,
                 "fault acknowledged: " + fault_reason_ + (fault_robot_related_ ? " (home the robot before it moves)" : ""));
        fault_reason_.clear();
        vxm_.acknowledgeFault();
        navAcknowledge(now);
        tip_check_.reset();
        following_.reset();
        timing_.reset();
        interlock_.release(HaltReason::Fault);
      }
    }
  }
  if (op.resume) {
    if (sink_) sink_->userAction(now, "resume", "");
    std::string refusal;
    if (fault_) refusal = "acknowledge the fault first (" + fault_reason_ + ")";
    else if (pauseConditionActive()) refusal = "still " + pause_causes_;
    else if (status_.quality.level == QualityLevel::Stop) refusal = "tracking quality still too poor: " + status_.quality.reason;
    if (!refusal.empty()) {
      logEvent(EventSeverity::Warning, EventSource::Operator, EventCode::ResumeRequested, "resume refused: " + refusal);
    } else {
      const bool was_halted = !stop_reason_.empty() || !awaiting_reason_.empty();
      stop_reason_.clear();
      awaiting_reason_.clear();
      interlock_.release(HaltReason::OperatorStop);
      interlock_.release(HaltReason::QualityStop);
      interlock_.release(HaltReason::SafetyPause);
      logEvent(EventSeverity::Info, EventSource::Operator, EventCode::ResumeRequested, "resumed");
      if (was_halted) reengage(now);
    }
  }
  if (op.homing) {
    if (sink_) sink_->userAction(now, "home", "");
    vxm_.requestHoming();
  }
  for (const NavRequest& r : op.requests) {
    if (sink_) sink_->userAction(now, SessionAction::kNavRequest, encodeNavRequest(r));
    if (r.engagesMotion()) {
      if (fault_) {
        logEvent(EventSeverity::Warning, EventSource::Operator, EventCode::MotionRefused,
                 "request refused: acknowledge the fault first (" + fault_reason_ + ")");
        continue;
      }
      if (pauseConditionActive()) {
        logEvent(EventSeverity::Warning, EventSource::Operator, EventCode::MotionRefused,
                 "request refused: still " + pause_causes_);
        continue;
      }
      // A new task is the operator's decision to move again: it ends STOP and a quality stop
      // (the quality monitor stops again at once if the cause persists).
      stop_reason_.clear();
      interlock_.release(HaltReason::OperatorStop);
      interlock_.release(HaltReason::QualityStop);
      awaiting_reason_.clear();
      interlock_.release(HaltReason::SafetyPause);
      last_task_ = r;
    }
    navRequest(now, r);
  }
}

void ControlThread::reengage(double now) {
  if (last_task_) navRequest(now, *last_task_);
}

// Every call into the navigator goes through these three and is recorded as it is made: the
// operator's rows (estop, acknowledge, nav_request) say what was asked, and not every request is
// passed on (refused in Fault), while pauses, faults and quality stops stop the navigator and a
// resume re-engages it without the operator asking the navigator anything. The replay feeds the
// navigator these rows, not the operator's (session_cycle.hpp).
void ControlThread::recordNavigatorCall(double now, const char* action, const std::string& detail) {
  if (!sink_ || !sink_->active()) return;
  // A call made after this cycle's step takes effect at the next one: the replay must apply it
  // after the step of the cycle with the same t_s, not before.
  sink_->userAction(now, stepped_ ? std::string(action) + SessionAction::kAfterStepSuffix : std::string(action), detail);
}

void ControlThread::navStop(double now) {
  nav_.stop();
  recordNavigatorCall(now, SessionAction::kNavigatorStop, "");
}

void ControlThread::navAcknowledge(double now) {
  nav_.acknowledge();
  recordNavigatorCall(now, SessionAction::kNavigatorAcknowledge, "");
}

void ControlThread::navRequest(double now, const NavRequest& r) {
  nav_.request(r);
  recordNavigatorCall(now, SessionAction::kNavigatorRequest, encodeNavRequest(r));
}

// ---- safety -----------------------------------------------------------------------------------

void ControlThread::enterFault(double now, EventCode code, const std::string& reason, bool robot_related) {
  if (fault_) return;  // the first cause is the one to act on; later ones are in the log
  fault_ = true;
  fault_reason_ = reason;
  fault_robot_related_ = robot_related;
  fault_code_ = code;
  interlock_.engage(HaltReason::Fault);
  navStop(now);
  logEvent(EventSeverity::Fault, EventSource::Safety, code, reason);
  logEvent(EventSeverity::Fault, EventSource::Safety, EventCode::FaultRaised,
           "FAULT: " + reason + (robot_related ? " — acknowledge, then home the robot" : " — fix the cause, then acknowledge"));
}

void ControlThread::enterPause(double now, EventCode code, const std::string& reason) {
  paused_ = true;
  interlock_.engage(HaltReason::SafetyPause);
  const control::NavState s = nav_.status().state;
  const bool active = control::navStateAllowsMotion(s) || s == control::NavState::Initializing;
  if (active) {
    navStop(now);
    // Automatic navigation never restarts by itself: the operator decides (issue 5).
    if (nav_.mode() == control::NavMode::Automatic) awaiting_reason_ = reason;
    interrupted_task_ = true;
  }
  logEvent(EventSeverity::Warning, EventSource::Safety, code, "motion paused: " + reason);
}

void ControlThread::leavePauseIfClear(double now) {
  (void)now;
  paused_ = false;
  if (!awaiting_reason_.empty()) {
    logEvent(EventSeverity::Info, EventSource::Safety, EventCode::SensorRecovered,
             "cleared: " + awaiting_reason_ + " — press Resume to continue");
    return;
  }
  interlock_.release(HaltReason::SafetyPause);
  logEvent(EventSeverity::Info, EventSource::Safety, EventCode::SensorRecovered, "cleared: motion resumes");
  if (interrupted_task_) reengage(now);
  interrupted_task_ = false;
}

void ControlThread::enterQualityStop(double now, const std::string& reason) {
  if (!stop_reason_.empty()) return;
  stop_reason_ = reason + " — press Resume when tracking is good again";
  interlock_.engage(HaltReason::QualityStop);
  navStop(now);
  logEvent(EventSeverity::Warning, EventSource::Safety, EventCode::SensorDegraded, reason);
}

std::array<bool, kSensorRoleCount> ControlThread::requiredSensors() const {
  std::array<bool, kSensorRoleCount> req{true, true, false};
  if (last_task_ && last_task_->kind == NavRequest::Kind::AutomaticGoal &&
      last_task_->automatic.source == control::TargetSource::ReferenceSensor) {
    req[static_cast<int>(SensorRole::Reference)] = true;
  }
  return req;
}

void ControlThread::readEncoder(double now) {
  if (!encoder_readings_) return;
  EncoderReading& e = status_.encoder;
  e.present = true;
  const auto latest = encoder_readings_->latest();
  if (!latest || !latest->value.valid || now - latest->value.read_s > options_.encoder_max_age_s) {
    e.valid = false;
    e.error = !latest ? "no encoder reading yet" : (!latest->value.valid ? latest->value.error : "encoder reading too old");
    return;
  }
  const model::HandlePosition raw = latest->value.position;
  const auto rs = robot_state_.latest();
  // The encoders count from wherever they were switched on: zero them against the registers
  // after every homing (and once at start), while the robot stands still.
  if (rs && rs->value.activity == RobotActivity::Idle && rs->value.device == devices::DeviceState::Active &&
      (!encoder_zeroed_ || rs->value.homing_count != seen_homing_count_)) {
    encoder_offset_ = model::HandlePosition::fromVector(raw.asVector() - rs->value.commanded.asVector());
    encoder_zeroed_ = true;
    seen_homing_count_ = rs->value.homing_count;
    following_.reset();
  }
  e.position = model::HandlePosition::fromVector(raw.asVector() - encoder_offset_.asVector());
  e.valid = encoder_zeroed_;
  e.read_s = latest->value.read_s;
  e.error.clear();
}

void ControlThread::checkFollowingError(double now, const RobotState& robot) {
  const EncoderReading& e = status_.encoder;
  if (!e.present || !e.valid || robot.device != devices::DeviceState::Active || robot.activity == RobotActivity::Homing) {
    return;
  }
  model::HandlePosition expected = robot.commanded;
  if (robot.activity != RobotActivity::Idle) {
    // The registers of a running program are not read (the slave's cannot be): any position on
    // the way from the start to the target is consistent; beyond its ends is not.
    for (Axis a : model::kAllAxes) {
      const double lo = std::min(model::handleValue(robot.move_from, a), model::handleValue(robot.target, a));
      const double hi = std::max(model::handleValue(robot.move_from, a), model::handleValue(robot.target, a));
      model::setHandleValue(expected, a, std::clamp(model::handleValue(e.position, a), lo, hi));
    }
  }
  const auto trip = following_.update(now, expected, e.position, {true, true, true});
  if (!trip) return;
  const std::string reason = std::string("following error on ") + model::axisName(trip->axis) + ": registers and encoder differ by " +
                             formatNumber(trip->error_units, "%.2f") + " " + unitOf(trip->axis) + " for " + formatNumber(trip->duration_s * 1000, "%.0f") +
                             " ms (stall or lost steps)";
  vxm_.raiseFault(reason);
  enterFault(now, EventCode::FollowingError, reason, true);
}

void ControlThread::evaluateSafety(double now, bool fresh_frame) {
  const auto ts = tracker_status_.latest();
  const auto rs = robot_state_.latest();
  const RobotState robot = rs ? rs->value : RobotState{};

  // ---- latched faults
  if (ts && ts->value.down) {
    enterFault(now, EventCode::TrackerDown,
               "tracker down after repeated errors (" + ts->value.health.last_error + "): check its cable and power, then reset it",
               false);
  }
  // A robot fault counts once per latch: the acknowledgement reaches VXMThread a moment later,
  // and the state it publishes meanwhile still shows the acknowledged fault.
  if (rs && robot.fault && robot.fault_generation > acked_robot_fault_generation_) {
    enterFault(now, EventCode::FaultRaised, "robot: " + robot.fault_reason, true);
  }
  if (rs && robot.device == devices::DeviceState::Error) {
    enterFault(now, EventCode::RobotDown, "robot down after repeated errors (" + robot.last_error + ")", true);
  }
  if (rs && robot.activity == RobotActivity::Moving) {
    const double expected = robot.move_expected_end_s - robot.move_started_s;
    const double backstop = robot.move_started_s + expected * options_.completion_factor + options_.completion_margin_s +
                            options_.backstop_margin_s;
    if (now > backstop) {
      const std::string reason = "VXM thread silent " + formatNumber((now - robot.move_started_s) * 1000, "%.0f") +
                                 " ms into a move expected to take " + formatNumber(expected * 1000, "%.0f") + " ms";
      vxm_.raiseFault(reason);
      enterFault(now, EventCode::RobotCompletionTimeout, reason, true);
    }
  }
  checkFollowingError(now, robot);

  // ---- pause conditions, recomputed every cycle
  std::string causes;
  auto add = [&](const std::string& c) { causes += (causes.empty() ? "" : "; ") + c; };
  EventCode pause_code = EventCode::TrackerStale;
  if (!last_frame_) {
    if (frame_watchdog_.stale(now)) add("waiting for the first tracker frame");
  } else if (frame_watchdog_.stale(now)) {
    add("no fresh tracker frame for " + formatNumber(frame_watchdog_.sinceFresh_s(now) * 1000, "%.0f") + " ms");
  }
  if (last_frame_ && !frame_watchdog_.stale(now)) {
    if (fresh_frame) {
      const QualityLevel before = status_.quality.level;
      status_.quality = quality_.evaluate(*last_frame_, requiredSensors(), now);
      if (status_.quality.level == QualityLevel::Slow && before != QualityLevel::Slow) {
        logEvent(EventSeverity::Warning, EventSource::Safety, EventCode::SensorDegraded, status_.quality.reason);
      }
    }
    if (status_.quality.level == QualityLevel::NotTracked) {
      add(status_.quality.reason);
      pause_code = EventCode::SensorNotTracked;
    }
    if (status_.quality.level == QualityLevel::Stop) enterQualityStop(now, status_.quality.reason);
    if (fresh_frame && robot.activity == RobotActivity::Idle && status_.quality.level != QualityLevel::NotTracked) {
      if (const auto pair = nav_.tipCrossCheck()) {
        const TipAgreement t = tip_check_.update(now, pair->tracked_mm, pair->predicted_mm);
        status_.tip_disagreement_mm = tip_check_.lastDistance_mm();
        const std::string what = "tracked tip and model tip " + formatNumber(tip_check_.lastDistance_mm(), "%.1f") + " mm apart (bound " +
                                 formatNumber(options_.tip_disagreement_mm, "%.1f") + " mm)";
        if (t == TipAgreement::Hold) {
          add(what);
          pause_code = EventCode::TipDisagreement;
        } else if (t == TipAgreement::Fault) {
          enterFault(now, EventCode::TipDisagreementFault, what + " for longer than " + formatNumber(options_.tip_disagreement_fault_s, "%.3g") + " s",
                     false);
        }
      }
    }
  }
  status_.speed_scale = status_.quality.level == QualityLevel::Slow ? status_.quality.speed_scale : 1.0;
  pause_causes_ = causes;
  // Tracking conditions halt navigation; with no task running nothing depends on them (homing
  // and the robot's own checks go on), so they only pause a task that is running or starts.
  const control::NavState ns = nav_.status().state;
  const bool task_active = control::navStateAllowsMotion(ns) || ns == control::NavState::Initializing;
  if (!causes.empty() && !paused_ && task_active) enterPause(now, pause_code, causes);
  if (causes.empty() && paused_) leavePauseIfClear(now);
}

// ---- navigator ------------------------------------------------------------------------------

control::TrackerFrame ControlThread::toNavFrame(const PoseFrame& f, bool usable) const {
  control::TrackerFrame t;
  t.timestamp_s = f.received_s;
  t.frame_number = f.frame_number;
  for (SensorRole role : kAllSensorRoles) {
    const SensorReading& s = f.sensor(role);
    control::TrackedSensor& o = t.sensors[static_cast<int>(role)];
    // A stale frame is handed over (the navigator's clocks go on) but none of its poses is valid.
    o.valid = usable && s.hasPose();
    o.pose = s.pose;
    o.rms_error = std::isfinite(s.rms_error) ? s.rms_error : 0.0;
  }
  return t;
}

void ControlThread::stepNavigator(double now, const PoseFrame* frame, const RobotState& robot) {
  control::TrackerFrame tf;
  if (frame) tf = toNavFrame(*frame, !frame_watchdog_.stale(now));
  control::RobotState rs = toControlRobotState(robot, status_.encoder);
  // An acknowledged robot fault is over for the navigator too, even while VXMThread has not yet
  // published the cleared latch.
  if (rs.fault && robot.fault_generation <= acked_robot_fault_generation_ && robot.device != devices::DeviceState::Error) {
    rs.fault = false;
    rs.fault_reason.clear();
  }
  // A command has finished when VXMThread reports it ended, or when it never reached the robot
  // (flushed by a halt, replaced in the queue, or not queued at all while motion was halted):
  // to the navigator all of these are "halted".
  const std::uint64_t retired =
      std::max({robot.last_finished_command_id, queue_.highestDroppedId(), dropped_locally_id_});
  rs.completed_command_id = retired;
  rs.busy = robot.activity != RobotActivity::Idle || last_queued_id_ > retired;

  if (sink_ && sink_->active()) {
    // What the navigator was handed this cycle, for the replay (session_cycle.hpp).
    sink_->stagePositions(now, "robot_state", rs.position);
    // The highest move the navigator is told has ended, at the cycle it was told: VXMThread's own
    // reply rows carry the VXM's time, which can precede the snapshot this cycle read.
    if (retired != recorded_retired_id_) {
      sink_->push(session::VxmReplyRecord{now, static_cast<std::int64_t>(retired), "robot_state", "retired"});
      recorded_retired_id_ = retired;
    }
    if (rs.fault != recorded_robot_fault_) {
      sink_->push(session::FaultRecord{now, "robot_state", rs.fault ? "fault" : "fault_cleared", rs.fault_reason});
      recorded_robot_fault_ = rs.fault;
    }
  }
  control::MotionCommand cmd;
  try {
    stepped_ = true;
    cmd = nav_.step(tf, rs, now);
  } catch (const std::exception& e) {
    enterFault(now, EventCode::NavigatorMessage, std::string("navigator failed: ") + e.what(), false);
    return;
  }
  if (sink_ && sink_->active()) {
    if (const session::ControlCycleRecord* rec = nav_.lastCycleRecord()) sink_->push(*rec);
  }
  switch (cmd.kind) {
    case control::MotionCommand::Kind::None: break;
    case control::MotionCommand::Kind::Halt:
      interlock_.haltCurrentMove();
      if (sink_) sink_->push(motionCommandRecord(cmd, now, ""));
      break;
    case control::MotionCommand::Kind::Move: {
      // The navigator numbers its moves; a core that does not gets numbers from here.
      const std::uint64_t id = cmd.id > std::max(last_queued_id_, dropped_locally_id_)
                                   ? cmd.id
                                   : std::max(last_queued_id_, dropped_locally_id_) + 1;
      if (fault_ || interlock_.engaged()) {
        ++status_.commands_dropped;
        dropped_locally_id_ = id;
        // A navigator that plans moves the robot will not make would take them for a stall:
        // halted motion means a stopped navigator.
        navStop(now);
        break;
      }
      if (status_.speed_scale < 1.0) {
        for (double& v : cmd.speed_units_s) v *= status_.speed_scale;
      }
      QueuedMotion q;
      q.id = id;
      q.command = cmd;
      if (frame) {
        q.source_frame_number = frame->frame_number;
        q.source_frame_received_s = frame->received_s;
        q.decided_on_fresh_frame = fresh_frame_this_cycle_;
      }
      const std::size_t replaced = queue_.replacePending(q);
      if (sink_) sink_->push(motionCommandRecord(q.command, now, ""));
      last_queued_id_ = q.id;
      ++status_.commands_queued;
      (void)replaced;
      break;
    }
  }

  if (nav_.status().state == control::NavState::Fault && !fault_) {
    enterFault(now, EventCode::NavigatorMessage, "navigator: " + nav_.status().message, false);
  }
  // The state is recorded after every call of the cycle, the ones after the step included: the
  // replay looks at it at the same point.
  const control::NavStatus ns = nav_.status();
  // The first cycle records the state it starts in, as the cycle path (NavigationCycle) does.
  if (!nav_state_recorded_ || ns.message != last_nav_message_ || ns.state != last_nav_state_) {
    nav_state_recorded_ = true;
    if (ns.message != last_nav_message_ && !ns.message.empty()) {
      logEvent(EventSeverity::Info, EventSource::Control, EventCode::NavigatorMessage, ns.message);
    }
    if (sink_) sink_->navigatorState(now, control::navStateName(ns.state), ns.message);
    last_nav_message_ = ns.message;
    last_nav_state_ = ns.state;
  }
}

void ControlThread::forwardEvents() {
  if (!sink_ || !sink_->active()) return;
  for (const LogEvent& e : log_.since(forwarded_events_)) {
    sink_->event(e);
    forwarded_events_ = e.sequence;
  }
}

void ControlThread::checkTiming(double now, bool fresh_frame) {
  // R13. Only cycles that handle fresh frames count, and a stale period starts the average
  // afresh: a tracker that paused is the frame watchdog's business (R4), not a slow loop.
  if (frame_watchdog_.stale(now)) {
    timing_.reset();
    return;
  }
  if (!fresh_frame || !timing_.onCycle(now)) return;
  enterFault(now, EventCode::ControlTimingFault,
             "control cycles " + formatNumber(timing_.averagePeriod_s() * 1000, "%.0f") + " ms apart on average over the last " +
                 std::to_string(timing_.windowCycles() - 1) + " frames (limit " + formatNumber(timing_.limit_s() * 1000, "%.0f") +
                 " ms): the loop is not keeping up with the tracker (" + std::to_string(status_.frames_missed) +
                 " frames missed so far); check the computer's load and the tracker's frame rate",
             false);
  timing_.reset();
}

// ---- cycle ------------------------------------------------------------------------------------

void ControlThread::cycle(const std::optional<Stamped<PoseFrame>>& fresh) {
  const double now = clock_.now_s();
  stepped_ = false;
  bool fresh_frame = false;
  if (fresh && fresh->sequence > last_frame_seq_) {
    if (last_frame_seq_ != 0 && fresh->sequence > last_frame_seq_ + 1) status_.frames_missed += fresh->sequence - last_frame_seq_ - 1;
    last_frame_seq_ = fresh->sequence;
    // Defence in depth: a frame whose number did not advance is not new, whoever published it.
    fresh_frame = frame_watchdog_.onFrame(fresh->value.frame_number, fresh->value.received_s);
    last_frame_ = fresh->value;
    ++status_.frames_processed;
    status_.last_frame_number = fresh->value.frame_number;
  }
  applyOperator(now);
  readEncoder(now);
  const double t_encoder = clock_.now_s();
  const auto rs = robot_state_.latest();
  const RobotState robot = rs ? rs->value : RobotState{};
  checkTiming(now, fresh_frame);
  evaluateSafety(now, fresh_frame);
  fresh_frame_this_cycle_ = fresh_frame;
  const double t_safety = clock_.now_s();
  stepNavigator(now, last_frame_ ? &*last_frame_ : nullptr, robot);
  const double t_nav = clock_.now_s();
  forwardEvents();

  const double compute = clock_.now_s() - now;
  status_.last_compute_s = compute;
  status_.max_compute_s = std::max(status_.max_compute_s, compute);
  if (compute > options_.frame_period_s) {
    ++status_.overruns;
    if (now - last_overrun_warning_s_ >= options_.overrun_warning_interval_s) {
      last_overrun_warning_s_ = now;
      logEvent(EventSeverity::Warning, EventSource::Control, EventCode::ControlOverrun,
               "control cycle took " + formatNumber(compute * 1000, "%.1f") + " ms (> one frame period): encoder " +
                   formatNumber((t_encoder - now) * 1000, "%.1f") + " ms, checks " + formatNumber((t_safety - t_encoder) * 1000, "%.1f") +
                   " ms, navigator " + formatNumber((t_nav - t_safety) * 1000, "%.1f") + " ms");
    }
  }
  ++status_.cycles;
  publish(now);
}

void ControlThread::publish(double now) {
  const auto rs = robot_state_.latest();
  status_.updated_s = now;
  status_.since_fresh_frame_s = frame_watchdog_.sinceFresh_s(now);
  status_.robot_needs_homing = !(rs && rs->value.homed);
  status_.nav = nav_.status();
  status_.nav_state = control::navStateName(status_.nav.state);
  if (fault_) {
    status_.safety = SafetyState::Fault;
    status_.safety_reason = fault_reason_;
    status_.fault_code = fault_code_;
  } else if (!stop_reason_.empty()) {
    status_.safety = interlock_.has(HaltReason::QualityStop) ? SafetyState::AwaitingResume : SafetyState::Stopped;
    status_.safety_reason = stop_reason_;
  } else if (!awaiting_reason_.empty()) {
    status_.safety = SafetyState::AwaitingResume;
    status_.safety_reason = pause_causes_.empty() ? "cleared: " + awaiting_reason_ + " — press Resume"
                                                  : "paused: " + pause_causes_;
  } else if (paused_) {
    status_.safety = SafetyState::Paused;
    status_.safety_reason = "paused: " + pause_causes_;
  } else if (status_.speed_scale < 1.0) {
    status_.safety = SafetyState::Slowed;
    status_.safety_reason = status_.quality.reason;
  } else {
    status_.safety = SafetyState::Normal;
    status_.safety_reason.clear();
  }
  status_out_.publish(status_);
}

}  // namespace cathnav::app
