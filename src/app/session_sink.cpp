#include "cathnav/app/session_sink.hpp"

#include <cmath>

namespace cathnav::app {

session::SensorStatus toSessionStatus(SensorStatus s) {
  switch (s) {
    case SensorStatus::Ok: return session::SensorStatus::Ok;
    // A degraded pose is still a pose the navigator uses: recorded as ok so that the replay,
    // which takes ok poses as valid, sees what the live navigator saw. The degradation itself
    // is in the events (sensor.degraded) of the same session.
    case SensorStatus::Disturbed: return session::SensorStatus::Ok;
    case SensorStatus::PartiallyOutOfVolume: return session::SensorStatus::Ok;
    case SensorStatus::Missing: return session::SensorStatus::Missing;
    case SensorStatus::OutOfVolume: return session::SensorStatus::OutOfVolume;
    case SensorStatus::NotConnected: return session::SensorStatus::OutOfView;
  }
  return session::SensorStatus::Missing;
}

void SessionSink::attachSegment(std::shared_ptr<session::SessionRecorder> recorder) {
  std::lock_guard<std::mutex> lock(segment_mutex_);
  segment_ = std::move(recorder);
  segment_attached_ = segment_ != nullptr;
}

void SessionSink::detachSegment() { attachSegment(nullptr); }

void SessionSink::push(session::Record record) {
  if (segment_attached_.load()) {
    std::shared_ptr<session::SessionRecorder> segment;
    {
      std::lock_guard<std::mutex> lock(segment_mutex_);
      segment = segment_;
    }
    // Its own refusals are counted and written as gaps by that recorder.
    if (segment) segment->tryPush(recorder_ ? record : std::move(record));
  }
  if (!recorder_) return;
  if (!recorder_->tryPush(std::move(record))) ++refused_;
}

void SessionSink::trackerFrame(const PoseFrame& frame) {
  if (!active()) return;
  session::TrackerFrameRecord r;
  r.frame_number = frame.frame_number;
  r.t_s = frame.received_s;
  r.system_status = frame.system_status;
  for (SensorRole role : kAllSensorRoles) {
    const SensorReading& s = frame.sensor(role);
    session::SensorSample out;
    out.port = s.port_handle;
    out.status = toSessionStatus(s.status);
    if (s.hasPose()) {
      out.position_mm = s.pose.position_mm;
      out.orientation = s.pose.orientation;
    }
    out.rms_error = std::isfinite(s.rms_error) ? s.rms_error : 0.0;
    r.sensors.push_back(out);
  }
  push(std::move(r));
}

void SessionSink::frameGap(std::int64_t first_frame, std::int64_t last_frame, double t_s, const std::string& cause) {
  push(session::FrameGapRecord{first_frame, last_frame, t_s, cause});
}

void SessionSink::motionCommand(double t_s, std::uint64_t id, const model::HandlePosition& target,
                                const std::string& program) {
  push(session::MotionCommandRecord{t_s, static_cast<std::int64_t>(id), target.travel_mm, target.twist_deg,
                                    target.knob_deg, program});
}

void SessionSink::vxmReply(double t_s, std::uint64_t id, const std::string& reply) {
  push(session::VxmReplyRecord{t_s, static_cast<std::int64_t>(id), "vxm", reply});
}

void SessionSink::stagePositions(double t_s, const std::string& source, const model::HandlePosition& p) {
  push(session::StagePositionRecord{t_s, source, p.travel_mm, p.twist_deg, p.knob_deg});
}

void SessionSink::navigatorState(double t_s, const std::string& state, const std::string& message) {
  push(session::NavigatorStateRecord{t_s, state, message});
}

void SessionSink::userAction(double t_s, const std::string& action, const std::string& detail) {
  push(session::UserActionRecord{t_s, action, detail});
}

void SessionSink::event(const LogEvent& e) {
  push(session::FaultRecord{e.time_s, eventSourceName(e.source), eventCodeName(e.code),
                            std::string(eventSeverityName(e.severity)) + ": " + e.message});
}

}  // namespace cathnav::app
