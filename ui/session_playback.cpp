#include "cathnav/ui/session_playback.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "cathnav/app/session_cycle.hpp"
#include "cathnav/control/nav_state_machine.hpp"

namespace cathnav::ui {

namespace {

template <class R>
void sortByTime(std::vector<R>& v) {
  // Streams are written by several threads: insertion order is only nearly time order.
  std::stable_sort(v.begin(), v.end(), [](const R& a, const R& b) { return a.t_s < b.t_s; });
}

/// Index of the last element with t_s ≤ t, or nullopt.
template <class R>
std::optional<std::size_t> latestAtOrBefore(const std::vector<R>& v, double t_s) {
  const auto it = std::upper_bound(v.begin(), v.end(), t_s, [](double t, const R& r) { return t < r.t_s; });
  if (it == v.begin()) return std::nullopt;
  return static_cast<std::size_t>(it - v.begin()) - 1;
}

template <class R>
const R* latestPtr(const std::vector<R>& v, double t_s) {
  const auto i = latestAtOrBefore(v, t_s);
  return i ? &v[*i] : nullptr;
}

app::SensorStatus toAppStatus(session::SensorStatus s) {
  switch (s) {
    case session::SensorStatus::Ok: return app::SensorStatus::Ok;
    case session::SensorStatus::Missing: return app::SensorStatus::Missing;
    case session::SensorStatus::OutOfView: return app::SensorStatus::NotConnected;
    case session::SensorStatus::OutOfVolume: return app::SensorStatus::OutOfVolume;
    case session::SensorStatus::PartiallyInVolume: return app::SensorStatus::PartiallyOutOfVolume;
  }
  return app::SensorStatus::Missing;
}

std::optional<control::NavState> navStateFromName(const std::string& name) {
  for (std::size_t i = 0; i < control::kNavStateCount; ++i) {
    const auto s = static_cast<control::NavState>(i);
    if (name == control::navStateName(s)) return s;
  }
  return std::nullopt;
}

/// A recorded fault row back as a LogEvent (source and code by their names; the recorder wrote
/// the message as "<severity>: <text>").
app::LogEvent toLogEvent(const session::FaultRecord& f, std::uint64_t sequence) {
  app::LogEvent e;
  e.sequence = sequence;
  e.time_s = f.t_s;
  if (const auto source = app::eventSourceFromName(f.source)) e.source = *source;
  if (const auto code = app::eventCodeFromName(f.code)) e.code = *code;
  e.message = f.message;
  for (int i = 0; i <= static_cast<int>(app::EventSeverity::Fault); ++i) {
    const std::string prefix = std::string(app::eventSeverityName(static_cast<app::EventSeverity>(i))) + ": ";
    if (f.message.compare(0, prefix.size(), prefix) == 0) {
      e.severity = static_cast<app::EventSeverity>(i);
      e.message = f.message.substr(prefix.size());
    }
  }
  return e;
}

model::HandlePosition handleOf(const session::StagePositionRecord& r) { return {r.travel_mm, r.twist_deg, r.knob_deg}; }

constexpr std::size_t kRecentEvents = 20;

}  // namespace

SessionPlayback SessionPlayback::open(const std::string& path) { return SessionPlayback(session::SessionReader(path)); }

SessionPlayback::SessionPlayback(const session::SessionReader& reader) : path_(reader.path()) {
  frames_ = reader.trackerFrames();
  cycles_ = reader.controlCycles();
  nav_states_ = reader.navigatorStates();
  for (auto& r : reader.stagePositions()) stages_[r.source].push_back(std::move(r));
  faults_ = reader.faults();
  for (const auto& m : reader.motionCommands())
    if (m.command_id != 0) move_times_s_.push_back(m.t_s);
  sortByTime(frames_);
  sortByTime(cycles_);
  sortByTime(nav_states_);
  for (auto& entry : stages_) sortByTime(entry.second);
  sortByTime(faults_);
  std::sort(move_times_s_.begin(), move_times_s_.end());
  for (const auto& [k, v] : reader.meta()) meta_.emplace_back(k, v);

  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  auto span = [&](const auto& v) {
    if (v.empty()) return;
    lo = std::min(lo, v.front().t_s);
    hi = std::max(hi, v.back().t_s);
  };
  span(frames_);
  span(cycles_);
  span(nav_states_);
  for (const auto& entry : stages_) span(entry.second);
  if (!(lo <= hi)) {
    throw session::SessionError("session file '" + path_ +
                                "' holds nothing to play back (no tracker frames, control cycles, navigator states "
                                "or stage positions)");
  }
  start_s_ = lo;
  end_s_ = hi;

  const std::string cal = metaValue("calibration_text");
  if (!cal.empty()) {
    try {
      calibration_ = app::parseCalibrationText(cal, path_ + " (meta.calibration_text)");
    } catch (const std::exception&) {
      calibration_.reset();  // drawn with the console's own calibration; the header says so
    }
  }
  // The catheter, robot and tracker figures the session ran with (the workspace envelope, the
  // axis ranges, the stale-frame window), through the one validating loader.
  const std::string cfg = metaValue("config_text");
  if (cfg.empty()) {
    config_error_ = "the session holds no configuration";
  } else {
    try {
      config::TomlReader reader = config::TomlReader::fromString(cfg, path_ + " (meta.config_text)");
      config_ = config::appConfigFromToml(reader);
    } catch (const std::exception& e) {
      config_error_ = e.what();
    }
  }
}

std::string SessionPlayback::metaValue(const std::string& key) const {
  for (const auto& [k, v] : meta_)
    if (k == key) return v;
  return {};
}

const session::TrackerFrameRecord* SessionPlayback::frameAt(double t_s) const { return latestPtr(frames_, t_s); }
const session::ControlCycleRecord* SessionPlayback::cycleAt(double t_s) const { return latestPtr(cycles_, t_s); }
const session::NavigatorStateRecord* SessionPlayback::navigatorStateAt(double t_s) const {
  return latestPtr(nav_states_, t_s);
}

const session::StagePositionRecord* SessionPlayback::stagePositionAt(double t_s, const std::string& source) const {
  const auto it = stages_.find(source);
  return it == stages_.end() ? nullptr : latestPtr(it->second, t_s);
}

std::optional<std::size_t> SessionPlayback::frameIndexAt(double t_s) const { return latestAtOrBefore(frames_, t_s); }

double SessionPlayback::nextFrameTime_s(double t_s) const {
  const auto it = std::upper_bound(frames_.begin(), frames_.end(), t_s,
                                   [](double t, const session::TrackerFrameRecord& r) { return t < r.t_s; });
  return it == frames_.end() ? t_s : it->t_s;
}

double SessionPlayback::previousFrameTime_s(double t_s) const {
  const auto i = frameIndexAt(t_s);
  if (!i) return frames_.empty() ? t_s : frames_.front().t_s;
  // The frame before the shown one: the last with a time strictly before the shown frame's.
  const double shown = frames_[*i].t_s;
  const auto j = latestAtOrBefore(frames_, std::nextafter(shown, -std::numeric_limits<double>::infinity()));
  return j ? frames_[*j].t_s : shown;
}

app::AppSnapshot SessionPlayback::snapshotAt(double t_s) const {
  app::AppSnapshot s;
  s.tracker.name = "recorded";
  s.tracker.updated_s = t_s;
  if (const auto fi = frameIndexAt(t_s)) {
    const auto& f = frames_[*fi];
    s.has_frame = true;
    s.frame.received_s = f.t_s;
    s.frame.requested_s = f.t_s;
    s.frame.frame_number = static_cast<std::uint32_t>(f.frame_number);
    s.frame.system_status = static_cast<std::uint16_t>(f.system_status);
    for (std::size_t i = 0; i < f.sensors.size() && i < static_cast<std::size_t>(app::kSensorRoleCount); ++i) {
      const auto& in = f.sensors[i];
      auto& out = s.frame.sensors[i];
      out.status = toAppStatus(in.status);
      out.port_handle = in.port;
      out.rms_error = in.rms_error;
      if (in.status == session::SensorStatus::Ok) {
        out.pose.position_mm = in.position_mm;
        out.pose.orientation = in.orientation;
      }
    }
    s.tracker.health.frames_published = *fi + 1;
    s.tracker.device = devices::DeviceState::Active;  // it delivered this frame
    s.control.last_frame_number = s.frame.frame_number;
    s.control.since_fresh_frame_s = t_s - f.t_s;
  }

  auto& nav = s.control.nav;
  if (const auto* ns = navigatorStateAt(t_s)) {
    s.control.nav_state = ns->state;
    nav.state = navStateFromName(ns->state).value_or(control::NavState::Idle);
    nav.message = ns->message;
  }
  if (const auto ci = latestAtOrBefore(cycles_, t_s)) {
    const auto& c = cycles_[*ci];
    s.control.cycles = *ci + 1;
    s.control.frames_processed = *ci + 1;
    nav.estimate_valid = c.q_a.allFinite();
    nav.q_a = model::ShaftJoints::fromVector(c.q_a);
    nav.estimate_residual_mm = c.residual_mm;
    nav.delta_q_d = c.delta_q_d.allFinite() ? c.delta_q_d : Eigen::Vector3d::Zero();
    nav.tip_F = c.tip_measured_o1_mm;
    if (std::isfinite(c.target_distance_mm)) {
      // A cycle with a target was an automatic task (the only one that has one), in automatic mode.
      nav.task = control::NavTask::Automatic;
      nav.mode = control::NavMode::Automatic;
      nav.distance_mm = c.target_distance_mm;
      if (c.target_o1_mm.allFinite()) nav.goal_F = c.target_o1_mm;
    }
  }
  nav.moves_issued = static_cast<std::uint64_t>(std::upper_bound(move_times_s_.begin(), move_times_s_.end(), t_s) -
                                                move_times_s_.begin());

  s.robot.updated_s = t_s;
  s.robot.last_error = "playback: recorded positions only (no device state is recorded)";
  const auto* vxm = stagePositionAt(t_s, "vxm");
  if (!vxm) vxm = stagePositionAt(t_s, "robot_state");
  if (vxm) {
    s.robot.commanded = handleOf(*vxm);
    s.robot.target = s.robot.commanded;
  }
  if (const auto* enc = stagePositionAt(t_s, "encoder")) {
    s.control.encoder.present = true;
    s.control.encoder.valid = true;
    s.control.encoder.position = handleOf(*enc);
    s.control.encoder.read_s = enc->t_s;
  }

  if (const auto fi = latestAtOrBefore(faults_, t_s)) {
    const std::size_t n = *fi + 1;
    for (std::size_t k = n > kRecentEvents ? n - kRecentEvents : 0; k < n; ++k)
      s.recent_events.push_back(toLogEvent(faults_[k], k + 1));
  }
  return s;
}

// ---- transport --------------------------------------------------------------------------------

PlaybackTransport::PlaybackTransport(double start_s, double end_s)
    : start_s_(start_s), end_s_(end_s), anchor_position_s_(start_s) {
  if (!(std::isfinite(start_s) && std::isfinite(end_s) && start_s <= end_s))
    throw std::invalid_argument("playback span must be finite with start ≤ end");
}

double PlaybackTransport::position_s(double now_s) const {
  if (!playing_) return anchor_position_s_;
  return std::clamp(anchor_position_s_ + speed_ * (now_s - anchor_now_s_), start_s_, end_s_);
}

void PlaybackTransport::play(double now_s) {
  if (playing_) return;
  if (anchor_position_s_ >= end_s_) anchor_position_s_ = start_s_;
  anchor_now_s_ = now_s;
  playing_ = true;
}

void PlaybackTransport::pause(double now_s) {
  anchor_position_s_ = position_s(now_s);
  anchor_now_s_ = now_s;
  playing_ = false;
}

void PlaybackTransport::seek(double t_s, double now_s) {
  anchor_position_s_ = std::clamp(std::isfinite(t_s) ? t_s : start_s_, start_s_, end_s_);
  anchor_now_s_ = now_s;
}

void PlaybackTransport::setSpeed(double speed, double now_s) {
  if (!(speed >= kMinSpeed && speed <= kMaxSpeed)) throw std::invalid_argument("playback speed must be in [0.1, 100]");
  anchor_position_s_ = position_s(now_s);
  anchor_now_s_ = now_s;
  speed_ = speed;
}

double PlaybackTransport::update(double now_s) {
  const double p = position_s(now_s);
  if (playing_ && p >= end_s_) pause(now_s);
  return p;
}

std::string playbackTimeText(double position_s, double start_s, double end_s) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f s / %.2f s", position_s - start_s, end_s - start_s);
  return buf;
}

}  // namespace cathnav::ui
