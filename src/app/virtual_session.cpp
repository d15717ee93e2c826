#include "cathnav/app/virtual_session.hpp"

#include <cmath>
#include <stdexcept>

namespace cathnav::app {
namespace {

NavRequest plainRequest(NavRequest::Kind kind) {
  NavRequest r;
  r.kind = kind;
  return r;
}

}  // namespace

VirtualSession::VirtualSession(const config::AppConfig& cfg, const sim::PlantParams& plant, VirtualSessionOptions options)
    : cfg_(cfg), options_(std::move(options)) {
  if (!(cfg_.tracker.frame_rate_hz > 0.0)) throw std::invalid_argument("virtual session: tracker frame rate must be > 0");
  if (!options_.record_path.empty() && options_.config_text.empty()) {
    throw std::invalid_argument("virtual session: a recorded session needs the configuration text (replay parses it)");
  }
  dt_s_ = 1.0 / cfg_.tracker.frame_rate_hz;
  lab_ = std::make_unique<VirtualCathLab>(cfg_, plant, options_.seed);
  calibration_ = options_.calibrate_on_plant ? lab_->calibrate(cfg_.calibration) : calibrationFrom(cfg_);
  nav_ = std::make_unique<NavigationCycle>(cfg_, options_.controller, calibration_);
  t0_s_ = t_s_ = lab_->now_s();
  // What the robot reported before the first cycle: nothing is outstanding.
  completed_recorded_ = lab_->robotState().completed_command_id;

  if (!options_.record_path.empty()) {
    session::SessionInfo info;
    info.software_version = kCathNavVersion;
    info.config_text = options_.config_text;
    info.calibration_text = calibrationText(calibration_);
    info.extra = options_.meta;
    info.extra["session.recorded_by"] = "virtual_session";
    info.extra["navigator.controller"] = control::controllerKindName(options_.controller);
    info.extra["sim.plant"] = plant.name;
    info.extra["sim.seed"] = std::to_string(options_.seed);
    info.extra["calibration.source"] = options_.calibrate_on_plant ? "plant" : "config";
    if (!info.extra.count("session.kind")) info.extra["session.kind"] = "navigation";
    recorder_ = std::make_unique<session::SessionRecorder>(options_.record_path, info, options_.recorder);
  }
}

VirtualSession::~VirtualSession() {
  try {
    close();
  } catch (...) {
    // A destructor must not throw; close() reports failures when called explicitly.
  }
}

session::SessionRecorder::Stats VirtualSession::close() {
  if (recorder_) {
    recorder_->close();
    final_stats_ = recorder_->stats();
    recorder_.reset();
  }
  return final_stats_;
}

void VirtualSession::push(session::Record r) {
  if (!recorder_) return;
  if (pushed_since_flush_ >= options_.recorder.queue_capacity / 4) {
    recorder_->flush();
    pushed_since_flush_ = 0;
  }
  if (!recorder_->tryPush(std::move(r))) {
    throw session::SessionError("virtual session: the recorder refused a record (" + recorder_->stats().last_error + ")");
  }
  ++pushed_since_flush_;
}

void VirtualSession::record(session::Record r) { push(std::move(r)); }

void VirtualSession::request(const NavRequest& r) { pending_.push_back({Pending::Kind::Request, r}); }
void VirtualSession::stop() { pending_.push_back({Pending::Kind::Stop, {}}); }
void VirtualSession::acknowledge() { pending_.push_back({Pending::Kind::Acknowledge, {}}); }

void VirtualSession::recordRobot(double t_s) {
  const control::RobotState raw = lab_->robotState();
  session::StagePositionRecord pos{t_s, inputs_.positionSource(), raw.position.travel_mm, raw.position.twist_deg,
                                   raw.position.knob_deg};
  inputs_.addPosition(pos);
  push(pos);
  if (raw.completed_command_id > completed_recorded_) {
    completed_recorded_ = raw.completed_command_id;
    session::VxmReplyRecord reply{t_s, static_cast<std::int64_t>(raw.completed_command_id), "vxm", "^"};
    inputs_.addReply(reply);
    push(reply);
  }
  if (raw.fault != fault_recorded_) {
    fault_recorded_ = raw.fault;
    session::FaultRecord f{t_s, "robot_state", raw.fault ? "fault" : "fault_cleared", raw.fault_reason};
    inputs_.addFault(f);
    push(f);
  }
}

const CycleOutput& VirtualSession::cycle() {
  ++cycles_;
  // Times from the cycle count, not a running sum, so that a long session does not drift.
  t_s_ = t0_s_ + static_cast<double>(cycles_) * dt_s_;
  lab_->advanceTo(t_s_);
  const session::TrackerFrameRecord frame_row = trackerFrameRecord(lab_->frame());
  // The navigator gets the frame exactly as the file holds it.
  const control::TrackerFrame frame = navigatorFrame(frame_row);
  push(frame_row);
  recordRobot(t_s_);
  const control::RobotState robot = inputs_.at(t_s_, nav_->lastIssuedId());

  for (const Pending& p : pending_) {
    switch (p.kind) {
      case Pending::Kind::Request:
        push(session::UserActionRecord{t_s_, SessionAction::kNavRequest, encodeNavRequest(p.request)});
        nav_->request(p.request);
        break;
      case Pending::Kind::Stop:
        push(session::UserActionRecord{t_s_, SessionAction::kStop, "operator"});
        nav_->stop();
        break;
      case Pending::Kind::Acknowledge:
        push(session::UserActionRecord{t_s_, SessionAction::kAcknowledge, ""});
        nav_->acknowledge();
        break;
    }
  }
  pending_.clear();

  last_ = nav_->cycle(frame, robot, t_s_);
  push(last_.cycle);
  if (last_.command.kind != control::MotionCommand::Kind::None) {
    lab_->send(last_.command);
    const session::MotionCommandRecord cmd = motionCommandRecord(last_.command, t_s_, lab_->lastProgram());
    inputs_.addCommand(cmd);
    push(cmd);
  }
  if (last_.state_changed) {
    const control::NavStatus& st = nav_->navigator().status();
    push(session::NavigatorStateRecord{t_s_, control::navStateName(st.state), st.message});
  }
  return last_;
}

void VirtualSession::runFor(double seconds) {
  const double end = t_s_ + seconds;
  while (t_s_ < end - 1e-9) cycle();
}

bool VirtualSession::runUntil(const std::function<bool()>& done, double timeout_s) {
  const double end = t_s_ + timeout_s;
  while (t_s_ < end - 1e-9) {
    cycle();
    if (done()) return true;
  }
  return done();
}

// ---- a §5.3 navigation task ----------------------------------------------------------------------

NavigationTaskResult navigateToLandmark(VirtualSession& s, const std::string& landmark, std::int64_t run_id,
                                        double timeout_s, double hold_s) {
  using control::NavState;
  if (!s.lab().plant().setTargetLandmark(landmark)) {
    throw std::invalid_argument("navigation task: the plant has no landmark '" + landmark + "'");
  }
  s.runFor(60.0 / s.lab().plant().params().heart.rate_bpm);
  s.request(plainRequest(NavRequest::Kind::MarkUndo));
  s.request(NavRequest::setMode(control::NavMode::Automatic));
  s.request(NavRequest::automaticGoal({control::TargetSource::ReferenceSensor, Eigen::Vector3d::Zero(), /*on_tissue=*/true}));
  NavigationTaskResult r;
  r.t_start_s = s.now_s() + s.framePeriod_s();  // the requests take effect at the next cycle
  auto ended = [&] {
    const NavState st = s.navigator().state();
    return st == NavState::Holding || st == NavState::Stalled || st == NavState::Fault || st == NavState::Stopped;
  };
  s.cycle();
  const bool over = ended() || s.runUntil(ended, timeout_s);
  const NavState st = s.navigator().state();
  r.outcome = !over                          ? "timeout"
              : st == NavState::Holding ? "reached"
              : st == NavState::Stalled ? "stalled"
              : st == NavState::Fault   ? "fault"
                                        : "stopped";
  if (st == NavState::Holding) s.runFor(hold_s);
  r.t_end_s = s.now_s();
  s.record(session::NavigationRunRecord{run_id, landmark, "automatic", r.t_start_s, r.t_end_s, r.outcome});

  // Back to the start of the task along the reverse of its manipulations (§3.5.5 Undo).
  s.request(plainRequest(NavRequest::Kind::Finish));
  s.cycle();
  if (s.navigator().state() != NavState::Idle) {
    s.acknowledge();
    s.cycle();
  }
  s.request(plainRequest(NavRequest::Kind::StartUndo));
  s.cycle();
  s.runUntil([&] {
    const NavState u = s.navigator().state();
    return u == NavState::Holding || u == NavState::Idle || u == NavState::Fault || u == NavState::Stalled;
  }, 120.0);
  s.request(plainRequest(NavRequest::Kind::Finish));
  s.cycle();
  if (s.navigator().state() != NavState::Idle) {
    s.acknowledge();
    s.cycle();
  }
  return r;
}

std::vector<NavigationTaskResult> runLandmarkTour(VirtualSession& s, double duration_s, double task_timeout_s) {
  const auto& landmarks = s.lab().plant().landmarks();
  if (landmarks.empty()) throw std::invalid_argument("landmark tour: the plant has no landmarks");
  if (!(duration_s > 0.0)) throw std::invalid_argument("landmark tour: duration must be > 0");
  std::vector<NavigationTaskResult> out;
  s.runFor(1.0);  // tracking before the first task (base frame, heart period)
  for (std::size_t i = 0; s.now_s() - s.startTime_s() < duration_s; ++i) {
    const std::string& name = landmarks[i % landmarks.size()].name;
    out.push_back(navigateToLandmark(s, name, static_cast<std::int64_t>(i + 1), task_timeout_s));
  }
  return out;
}

}  // namespace cathnav::app
