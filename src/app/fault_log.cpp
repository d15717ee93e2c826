#include "cathnav/app/fault_log.hpp"

#include <algorithm>
#include <stdexcept>

namespace cathnav::app {

const char* eventSeverityName(EventSeverity s) {
  switch (s) {
    case EventSeverity::Info: return "info";
    case EventSeverity::Warning: return "warning";
    case EventSeverity::Fault: return "fault";
  }
  return "?";
}

const char* eventSourceName(EventSource s) {
  switch (s) {
    case EventSource::Tracker: return "tracker";
    case EventSource::Robot: return "robot";
    case EventSource::Control: return "control";
    case EventSource::Safety: return "safety";
    case EventSource::Operator: return "operator";
    case EventSource::System: return "system";
    case EventSource::Network: return "network";
  }
  return "?";
}

const char* eventCodeName(EventCode c) {
  switch (c) {
    case EventCode::TrackerStarted: return "tracker.started";
    case EventCode::TrackerReplyRejected: return "tracker.reply_rejected";
    case EventCode::TrackerReplyTimeout: return "tracker.reply_timeout";
    case EventCode::TrackerLinkError: return "tracker.link_error";
    case EventCode::TrackerReinitialized: return "tracker.reinitialized";
    case EventCode::TrackerDown: return "tracker.down";
    case EventCode::TrackerStale: return "tracker.stale";
    case EventCode::TrackerFresh: return "tracker.fresh";
    case EventCode::SensorNotTracked: return "sensor.not_tracked";
    case EventCode::SensorDegraded: return "sensor.degraded";
    case EventCode::SensorRecovered: return "sensor.recovered";
    case EventCode::RobotStarted: return "robot.started";
    case EventCode::RobotLinkError: return "robot.link_error";
    case EventCode::RobotCompletionTimeout: return "robot.completion_timeout";
    case EventCode::RobotLimitTripped: return "robot.limit_tripped";
    case EventCode::RobotReinitialized: return "robot.reinitialized";
    case EventCode::RobotDown: return "robot.down";
    case EventCode::RobotKilled: return "robot.killed";
    case EventCode::MotionRefused: return "robot.motion_refused";
    case EventCode::FollowingError: return "robot.following_error";
    case EventCode::TipDisagreement: return "crosscheck.tip_hold";
    case EventCode::TipDisagreementFault: return "crosscheck.tip_fault";
    case EventCode::HomingStarted: return "robot.homing_started";
    case EventCode::HomingDone: return "robot.homing_done";
    case EventCode::HomingFailed: return "robot.homing_failed";
    case EventCode::StopRequested: return "operator.stop";
    case EventCode::ResumeRequested: return "operator.resume";
    case EventCode::FaultRaised: return "safety.fault";
    case EventCode::FaultAcknowledged: return "operator.fault_ack";
    case EventCode::NavigatorMessage: return "navigator.message";
    case EventCode::ControlOverrun: return "control.overrun";
    case EventCode::ControlTimingFault: return "control.timing_fault";
    case EventCode::QueueOverflow: return "control.queue_overflow";
    case EventCode::NetworkConnection: return "network.connection";
    case EventCode::NetworkMessageIgnored: return "network.message_ignored";
    case EventCode::NetworkTargetAccepted: return "network.target_accepted";
    case EventCode::ThreadScheduling: return "thread.scheduling";
    case EventCode::TrackerStopped: return "tracker.stopped_by_operator";
    case EventCode::TrackerFrameSkipped: return "tracker.frame_skipped";
  }
  return "?";
}

FaultLog::FaultLog(std::size_t capacity) : capacity_(capacity) {
  if (capacity_ == 0) throw std::invalid_argument("FaultLog: capacity must be at least 1");
}

std::uint64_t FaultLog::append(double time_s, EventSeverity severity, EventSource source, EventCode code,
                               std::string message) {
  LogEvent e{0, time_s, severity, source, code, std::move(message)};
  std::lock_guard<std::mutex> lock(mutex_);
  e.sequence = next_sequence_++;
  if (events_.size() >= capacity_) {
    events_.pop_front();
    ++dropped_;
  }
  events_.push_back(std::move(e));
  return events_.back().sequence;
}

std::vector<LogEvent> FaultLog::since(std::uint64_t after_sequence) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto first = std::find_if(events_.begin(), events_.end(), [&](const LogEvent& e) { return e.sequence > after_sequence; });
  return {first, events_.end()};
}

std::vector<LogEvent> FaultLog::newest(std::size_t count) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const std::size_t n = std::min(count, events_.size());
  return {events_.end() - static_cast<long>(n), events_.end()};
}

std::uint64_t FaultLog::lastSequence() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return next_sequence_ - 1;
}

std::uint64_t FaultLog::droppedCount() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return dropped_;
}

std::optional<EventCode> eventCodeFromName(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(kLastEventCode); ++i) {
    const auto c = static_cast<EventCode>(i);
    if (name == eventCodeName(c)) return c;
  }
  return std::nullopt;
}

std::optional<EventSource> eventSourceFromName(const std::string& name) {
  for (int i = 0; i <= static_cast<int>(kLastEventSource); ++i) {
    const auto s = static_cast<EventSource>(i);
    if (name == eventSourceName(s)) return s;
  }
  return std::nullopt;
}

}  // namespace cathnav::app
