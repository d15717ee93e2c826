#include "cathnav/ui/console.hpp"

#include "cathnav/igtl/igtl_server.hpp"

#include <QDebug>
#include <QTextStream>

#include <algorithm>
#include <cstdio>
#include <exception>

#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/session/records.hpp"

namespace cathnav::ui {

Console::Console(CathLab& lab, QObject* parent) : QObject(parent), lab_(lab) {
  since_start_.start();
  timer_.setTimerType(Qt::PreciseTimer);
  connect(&timer_, &QTimer::timeout, this, &Console::tick);
}

Console::~Console() { timer_.stop(); }

void Console::startTimer(int poll_ms, int display_ms) {
  display_period_s_ = std::max(1, display_ms) * 1e-3;
  timer_.start(std::max(1, poll_ms));
}
void Console::stopTimer() { timer_.stop(); }

bool Console::setPerfLog(const QString& path, double interval_s) {
  perf_file_.setFileName(path);
  if (!perf_file_.open(QIODevice::WriteOnly | QIODevice::Truncate | QIODevice::Text)) {
    emit operatorMessage(QStringLiteral("cannot write the counter log %1: %2").arg(path, perf_file_.errorString()));
    return false;
  }
  perf_log_interval_s_ = interval_s;
  QTextStream(&perf_file_) << QString::fromStdString(perfCsvHeader()) << '\n';
  perf_file_.flush();
  return true;
}

double Console::now_s() const { return static_cast<double>(since_start_.nsecsElapsed()) * 1e-9; }
double Console::elapsed_s() const {
  if (playback_) return playbackPosition_s() - playback_->start_s();
  return now_s();
}

const config::AppConfig& Console::config() const {
  if (playback_ && playback_->config()) return *playback_->config();
  return lab_.config();
}

model::CalibrationVectors Console::calibration() const {
  if (playback_ && playback_->calibration()) return *playback_->calibration();
  return lab_.calibration();
}

ConsolePerf Console::perf() const {
  const double now = now_s();
  ConsolePerf p;
  p.render_rate_hz = render_meter_.rate(now);
  p.plot_rate_hz = plot_meter_.rate(now);
  p.tick_rate_hz = tick_meter_.rate(now);
  p.ticks = ticks_;
  p.busy_ticks = busy_ticks_;
  p.last_tick_ms = last_tick_ms_;
  p.max_tick_ms = max_tick_ms_;
  p.control_frames_missed = latest_.control.frames_missed;
  p.control_frames_processed = latest_.control.frames_processed;
  p.control_overruns = latest_.control.overruns;
  p.frames_not_displayed = frames_not_displayed_;
  p.latency_samples = latest_.latency.count;
  p.latency_p50_ms = latest_.latency.p50_s * 1e3;
  p.latency_p99_ms = latest_.latency.p99_s * 1e3;
  p.latency_max_ms = latest_.latency.max_s * 1e3;
  return p;
}

void Console::notifyViewRendered() { render_meter_.mark(now_s()); }
void Console::notifyPlotsRefreshed() { plot_meter_.mark(now_s()); }

std::optional<Eigen::Vector3d> Console::currentTarget_mm() const {
  if (target_choice_ == TargetChoice::ReferenceSensor) {
    if (!frameFresh()) return std::nullopt;
    const auto pose = latest_.frame.usablePose(app::SensorRole::Reference);
    if (!pose) return std::nullopt;
    return pose->position_mm;
  }
  if (!have_manual_target_) return std::nullopt;
  return manual_target_mm_;
}

bool Console::frameFresh() const {
  if (!has_snapshot_ || !latest_.has_frame) return false;
  // In playback "now" is the session time shown: a recorded gap shows as it did live.
  const double now = playback_ ? playbackPosition_s() : lab_.clock().now_s();
  return now - latest_.frame.received_s <= config().tracker.stale_after_s;
}

std::optional<Eigen::Vector3d> Console::tip_mm() const {
  if (!frameFresh()) return std::nullopt;
  const auto base = latest_.frame.usablePose(app::SensorRole::Base);
  const auto tip = latest_.frame.usablePose(app::SensorRole::Tip);
  if (!base || !tip) return std::nullopt;
  return model::keyPositions(*base, *tip, calibration()).o6_mm;  // Alg 3.3
}

std::optional<double> Console::liveDistance_mm() const {
  const auto tip = tip_mm();
  const auto target = currentTarget_mm();
  if (!tip || !target) return std::nullopt;
  return (*target - *tip).norm();
}

// ---- anatomy mesh and registration ------------------------------------------------------------

void Console::recordMeta(const std::string& key, const std::string& value) {
  lab_.stack().record(session::MetaRecord{key, value});
}

bool Console::loadAnatomyMesh(const QString& path, QString* error) {
  std::unique_ptr<anatomy::MeshIndex> index;
  try {
    // MeshIndex drops degenerate faces and throws if none are left; everything the loader and
    // the index reject leaves the console's current mesh in place.
    index = std::make_unique<anatomy::MeshIndex>(anatomy::loadMesh(path.toStdString()));
  } catch (const std::exception& e) {
    const QString why = QStringLiteral("cannot load the anatomy mesh %1: %2").arg(path, QString::fromStdString(e.what()));
    if (error) *error = why;
    emit operatorMessage(why);
    return false;
  }
  mesh_index_ = std::move(index);
  mesh_path_ = path;
  // The pairs' mesh points and the registration belonged to the previous mesh's frame.
  pairs_.clear();
  const bool had_registration = registration_.has_value();
  registration_.reset();
  registered_index_.reset();
  registration_fits_pairs_ = false;
  recordMeta("anatomy.mesh_file", path.toStdString());
  if (had_registration) {
    // The session's meta keys hold one value each: empty them, so that the new mesh file is
    // never read back together with the previous mesh's registration.
    recordMeta("anatomy.registration_text", "");
    recordMeta("anatomy.fre_mm", "");
  }
  emit operatorMessage(QStringLiteral("anatomy mesh %1 loaded: %2 faces, not registered yet")
                           .arg(QString::fromStdString(mesh_index_->mesh().name))
                           .arg(mesh_index_->mesh().faces.size()));
  emit anatomyChanged();
  return true;
}

bool Console::addRegistrationPair(const Eigen::Vector3d& mesh_point_mm, const Eigen::Vector3d& tracker_point_mm,
                                  QString* error) {
  if (!mesh_point_mm.allFinite() || !tracker_point_mm.allFinite()) {
    if (error) *error = QStringLiteral("registration pair ignored: a coordinate is not a finite number");
    return false;
  }
  pairs_.push_back({mesh_point_mm, tracker_point_mm});
  registration_fits_pairs_ = false;
  emit anatomyChanged();
  return true;
}

bool Console::addRegistrationPairAtTip(const Eigen::Vector3d& mesh_point_mm, QString* error) {
  const auto tip = currentTipForRegistration();
  if (!tip) {
    if (error) {
      *error = playback_ ? QStringLiteral("no tip to pair with during playback: close the playback first")
                         : QStringLiteral("no tracked tip: connect, and keep both shaft coils in the field");
    }
    return false;
  }
  return addRegistrationPair(mesh_point_mm, *tip, error);
}

void Console::removeRegistrationPair(std::size_t index) {
  if (index >= pairs_.size()) return;
  pairs_.erase(pairs_.begin() + static_cast<std::ptrdiff_t>(index));
  registration_fits_pairs_ = false;
  emit anatomyChanged();
}

void Console::clearRegistrationPairs() {
  if (pairs_.empty()) return;
  pairs_.clear();
  registration_fits_pairs_ = false;
  emit anatomyChanged();
}

std::optional<anatomy::RigidRegistration> Console::registerAnatomy(QString* error) {
  auto fail = [&](const QString& why) -> std::optional<anatomy::RigidRegistration> {
    const QString text = QStringLiteral("registration failed: %1").arg(why);
    if (error) *error = text;
    emit operatorMessage(text);
    return std::nullopt;
  };
  if (!mesh_index_) return fail(QStringLiteral("no anatomy mesh is loaded"));
  if (pairs_.size() < 3) {
    return fail(QStringLiteral("%1 landmark pair(s) given, at least 3 not on one line are needed").arg(pairs_.size()));
  }
  std::vector<Eigen::Vector3d> moving, fixed;
  moving.reserve(pairs_.size());
  fixed.reserve(pairs_.size());
  for (const auto& p : pairs_) {
    moving.push_back(p.mesh_mm);
    fixed.push_back(p.tracker_mm);
  }
  anatomy::RigidRegistration reg;
  std::unique_ptr<anatomy::MeshIndex> registered;
  try {
    reg = anatomy::registerPairedPoints(moving, fixed);
    registered = std::make_unique<anatomy::MeshIndex>(anatomy::transformed(mesh_index_->mesh(), reg.T_fixed_moving));
  } catch (const std::exception& e) {
    return fail(QString::fromStdString(e.what()));
  }
  registration_ = reg;
  registered_index_ = std::move(registered);
  registration_fits_pairs_ = true;
  char fre[64];
  std::snprintf(fre, sizeof fre, "%.17g", reg.fre_rms_mm);
  recordMeta("anatomy.mesh_file", mesh_path_.toStdString());
  recordMeta("anatomy.registration_text", anatomy::registrationText(reg));
  recordMeta("anatomy.fre_mm", fre);
  emit operatorMessage(QStringLiteral("anatomy registered from %1 landmarks: FRE %2 mm")
                           .arg(pairs_.size())
                           .arg(reg.fre_rms_mm, 0, 'f', 2));
  emit anatomyChanged();
  return registration_;
}

std::optional<double> Console::anatomyFre_mm() const {
  if (!registration_) return std::nullopt;
  return registration_->fre_rms_mm;
}

std::optional<Eigen::Vector3d> Console::currentTipForRegistration() const {
  if (playback_) return std::nullopt;
  return tip_mm();
}

// ---- operator ---------------------------------------------------------------------------------

bool Console::refusedInPlayback(const char* what) {
  if (!playback_) return false;
  emit operatorMessage(QStringLiteral("%1 refused: a session is open for playback and playback never commands the "
                                      "robot; close the playback to return to the live console")
                           .arg(QString::fromLatin1(what)));
  return true;
}

void Console::connectLab() {
  if (refusedInPlayback("connect")) return;
  if (lab_.started()) return;
  try {
    lab_.start();
  } catch (const std::exception& e) {
    emit operatorMessage(QStringLiteral("connect failed: %1").arg(QString::fromStdString(e.what())));
    return;
  }
  emit labConnected();
}

void Console::stop(const QString& source) {
  // STOP never waits: the interlock latches the robot's stop in this thread (ControlThread::stopNow).
  if (lab_.started()) lab_.stack().stop(source.toStdString());
  emit stopIssued(source);
}

void Console::resume() {
  if (refusedInPlayback("resume")) return;
  if (lab_.started()) lab_.stack().resume();
}
void Console::acknowledge() {
  if (refusedInPlayback("acknowledge")) return;
  if (lab_.started()) lab_.stack().acknowledgeFault();
}
void Console::home() {
  if (refusedInPlayback("home")) return;
  if (lab_.started()) lab_.stack().home();
}
void Console::resetTracker() {
  if (refusedInPlayback("reset tracker")) return;
  if (lab_.started()) lab_.stack().resetTracker();
}
void Console::setTracking(bool on) {
  if (refusedInPlayback(on ? "start tracking" : "stop tracking")) return;
  if (lab_.started()) lab_.stack().setTracking(on);
}
void Console::resetRobot() {
  if (refusedInPlayback("reset robot")) return;
  if (lab_.started()) lab_.stack().resetRobot();
}

void Console::submit(const app::NavRequest& request) {
  if (refusedInPlayback("robot command")) return;
  if (!lab_.started()) {
    emit operatorMessage(QStringLiteral("not connected: press Connect first"));
    return;
  }
  lab_.stack().submit(request);
}

void Console::setMode(control::NavMode mode) { submit(app::NavRequest::setMode(mode)); }

void Console::setTargetChoice(TargetChoice choice) {
  if (choice == target_choice_) return;
  target_choice_ = choice;
  emit targetChanged();
}

void Console::setManualTarget(const Eigen::Vector3d& target_mm, TargetChoice how) {
  if (!target_mm.allFinite()) {
    emit operatorMessage(QStringLiteral("target ignored: not a finite point"));
    return;
  }
  manual_target_mm_ = target_mm;
  have_manual_target_ = true;
  target_choice_ = how == TargetChoice::ReferenceSensor ? TargetChoice::Typed : how;
  emit targetChanged();
}

void Console::navigate(bool on_tissue) {
  control::AutomaticGoal goal;
  goal.on_tissue = on_tissue;
  if (target_choice_ == TargetChoice::ReferenceSensor) {
    goal.source = control::TargetSource::ReferenceSensor;
  } else {
    if (!have_manual_target_) {
      emit operatorMessage(QStringLiteral("no target: type coordinates or click in the 3D view"));
      return;
    }
    goal.source = control::TargetSource::TypedPoint;
    goal.target_tracker_mm = manual_target_mm_;
  }
  if (!has_snapshot_ || latest_.control.nav.mode != control::NavMode::Automatic) setMode(control::NavMode::Automatic);
  submit(app::NavRequest::automaticGoal(goal));
}

void Console::finishTask() {
  app::NavRequest r;
  r.kind = app::NavRequest::Kind::Finish;
  submit(r);
}

void Console::markUndoStart() {
  app::NavRequest r;
  r.kind = app::NavRequest::Kind::MarkUndo;
  submit(r);
}

void Console::startUndo() {
  app::NavRequest r;
  r.kind = app::NavRequest::Kind::StartUndo;
  submit(r);
}

// ---- the tick ---------------------------------------------------------------------------------

void Console::tick() {
  const double t0 = now_s();
  ++ticks_;
  tick_meter_.mark(t0);
  if (playback_) {
    publishPlayback(false);
  } else if (lab_.started()) {
    // Nothing new to show: skip the copy (the frame buffer's sequence is lock-free to read).
    const std::uint64_t seq = lab_.stack().frames().sequence();
    if (seq != last_frame_seq_ || t0 - last_emit_s_ >= display_period_s_) {
      if (auto s = lab_.stack().trySnapshot(30)) {
        last_frame_seq_ = seq;
        last_emit_s_ = t0;
        latest_ = std::move(*s);
        has_snapshot_ = true;
        if (latest_.has_frame) {
          // The panels see the newest frame of each snapshot; count the frames they never saw.
          const std::uint32_t fn = latest_.frame.frame_number;
          if (have_frame_number_ && fn > last_frame_number_ + 1) frames_not_displayed_ += fn - last_frame_number_ - 1;
          last_frame_number_ = fn;
          have_frame_number_ = true;
        }
        emit snapshotUpdated(latest_);
      } else {
        ++busy_ticks_;
      }
    }
  }
  const double t1 = now_s();
  last_tick_ms_ = (t1 - t0) * 1e3;
  max_tick_ms_ = std::max(max_tick_ms_, last_tick_ms_);
  if (t1 - last_perf_emit_s_ >= 0.25) {
    last_perf_emit_s_ = t1;
    emit perfUpdated(perf());
  }
  if (perf_log_interval_s_ > 0.0 && t1 - last_perf_log_s_ >= perf_log_interval_s_) writePerfLog(t1);
}

// ---- playback -------------------------------------------------------------------------------

bool Console::openPlayback(const QString& path, QString* error) {
  std::unique_ptr<SessionPlayback> pb;
  try {
    pb = std::make_unique<SessionPlayback>(SessionPlayback::open(path.toStdString()));
  } catch (const std::exception& e) {
    const QString why = QStringLiteral("cannot play back %1: %2").arg(path, QString::fromStdString(e.what()));
    if (error) *error = why;
    emit operatorMessage(why);
    return false;
  }
  // Nobody could watch a moving robot while the console shows a recording: halt it first.
  if (lab_.started()) stop(QStringLiteral("session opened for playback"));
  // Nor may the network set targets meanwhile; the operator re-enables it after playback.
  if (igtl::IgtlServer* server = lab_.networkServer(); server && server->acceptTargets()) {
    server->setAcceptTargets(false);
    lab_.stack().log().append(lab_.clock().now_s(), app::EventSeverity::Info, app::EventSource::Operator,
                              app::EventCode::NetworkConnection, "targets from network disabled for playback");
  }
  playback_ = std::move(pb);
  transport_ = std::make_unique<PlaybackTransport>(playback_->start_s(), playback_->end_s());
  playback_frame_index_.reset();
  playback_last_position_s_ = playback_->start_s();
  playback_last_emit_s_ = -1.0;
  has_snapshot_ = false;
  emit playbackOpened(path);
  publishPlayback(true);
  return true;
}

void Console::closePlayback() {
  if (!playback_) return;
  playback_.reset();
  transport_.reset();
  has_snapshot_ = false;
  latest_ = app::AppSnapshot{};
  last_emit_s_ = -1.0;  // the next tick publishes the live snapshot at once
  last_frame_seq_ = 0;
  emit playbackClosed();
  emit snapshotUpdated(latest_);
}

double Console::playbackPosition_s() const {
  return transport_ ? transport_->position_s(playback_clock_->now_s()) : 0.0;
}

void Console::playbackPlay() {
  if (!transport_) return;
  transport_->play(playback_clock_->now_s());
  publishPlayback(true);
}

void Console::playbackPause() {
  if (!transport_) return;
  transport_->pause(playback_clock_->now_s());
  publishPlayback(true);
}

void Console::playbackSeek(double t_s) {
  if (!transport_) return;
  transport_->seek(t_s, playback_clock_->now_s());
  publishPlayback(true);
}

void Console::playbackSetSpeed(double speed) {
  if (!transport_) return;
  try {
    transport_->setSpeed(speed, playback_clock_->now_s());
  } catch (const std::invalid_argument& e) {
    emit operatorMessage(QString::fromStdString(e.what()));
    return;
  }
  publishPlayback(true);
}

void Console::playbackStepFrame(int direction) {
  if (!transport_) return;
  const double now = playback_clock_->now_s();
  const double pos = transport_->position_s(now);
  transport_->pause(now);
  transport_->seek(direction >= 0 ? playback_->nextFrameTime_s(pos) : playback_->previousFrameTime_s(pos), now);
  publishPlayback(true);
}

void Console::publishPlayback(bool force) {
  const double now = playback_clock_->now_s();
  const double pos = transport_->update(now);
  const auto fi = playback_->frameIndexAt(pos);
  const bool moved = pos != playback_last_position_s_ || transport_->playing() != playback_last_playing_;
  if (pos < playback_last_position_s_) emit playbackRewound();
  playback_last_position_s_ = pos;
  playback_last_playing_ = transport_->playing();
  if (force || fi != playback_frame_index_ || (transport_->playing() && now - playback_last_emit_s_ >= display_period_s_)) {
    playback_frame_index_ = fi;
    playback_last_emit_s_ = now;
    latest_ = playback_->snapshotAt(pos);
    has_snapshot_ = true;
    emit snapshotUpdated(latest_);
  }
  if (moved || force) emit playbackPositionChanged(pos);
}

void Console::writePerfLog(double now) {
  last_perf_log_s_ = now;
  if (!lab_.started()) return;
  const ConsolePerf p = perf();
  qInfo().noquote() << "cathnav counters:" << QString::fromStdString(perfLogLine(p));
  if (perf_file_.isOpen()) {
    QTextStream(&perf_file_) << QString::fromStdString(perfCsvRow(now, p)) << '\n';
    perf_file_.flush();
  }
}

}  // namespace cathnav::ui
