#pragma once
// The one record of safety-relevant events (R18): every fault, watchdog trip, device error,
// stop, acknowledgement and recovery, with monotonic time and a sequence number, so the
// recorder can copy everything since the last sequence it saw and prove nothing was lost.
// Any thread may append; readers take copies. Appending costs one short lock.
#include <cstddef>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace cathnav::app {

enum class EventSeverity : int { Info, Warning, Fault };
const char* eventSeverityName(EventSeverity s);

enum class EventSource : int { Tracker, Robot, Control, Safety, Operator, System, Network };
const char* eventSourceName(EventSource s);

/// Stable identifiers for what happened (tests, the recorder and the GUI key on these; the
/// message is for people).
enum class EventCode : int {
  TrackerStarted,
  TrackerReplyRejected,   ///< CRC, garbled, truncated reply: that frame dropped
  TrackerReplyTimeout,
  TrackerLinkError,       ///< the line failed (closed, EIO)
  TrackerReinitialized,
  TrackerDown,            ///< repeated errors: stays down until the operator resets it
  TrackerStale,           ///< no fresh frame within the watchdog period
  TrackerFresh,           ///< fresh frames again after a stale period
  SensorNotTracked,       ///< MISSING, out of volume or unplugged: motion paused
  SensorDegraded,         ///< partially out of volume, disturbed or RMS high: slowed or stopped
  SensorRecovered,
  RobotStarted,
  RobotLinkError,
  RobotCompletionTimeout, ///< VXM silent past the expected completion + margin
  RobotLimitTripped,      ///< a limit switch stopped a normal move
  RobotReinitialized,
  RobotDown,
  RobotKilled,            ///< a kill (K) went out
  MotionRefused,          ///< the framework gate refused a motion write
  FollowingError,         ///< commanded vs encoder disagreement on one axis
  TipDisagreement,        ///< tracker tip vs model prediction: hold
  TipDisagreementFault,
  HomingStarted,
  HomingDone,
  HomingFailed,
  StopRequested,
  ResumeRequested,
  FaultRaised,
  FaultAcknowledged,
  NavigatorMessage,
  ControlOverrun,         ///< the control computation took longer than a frame period
  ControlTimingFault,     ///< R13: control cycles on average too far apart for the tracker's rate
  QueueOverflow,
  NetworkConnection,      ///< OpenIGTLink server listening, client connected or gone
  NetworkMessageIgnored,  ///< a message from the network was malformed, unknown or not allowed
  NetworkTargetAccepted,  ///< a target from the network was handed to the navigator
  ThreadScheduling,       ///< a device or control thread's scheduling (real-time granted or not)
  TrackerStopped,         ///< the operator stopped tracking (TSTOP); started again by the operator
  /// A fresh reply skipped frame numbers with no rejected or timed-out reply in between: the
  /// poll came a frame late. The message has the timing the recording does not keep (the
  /// request times, the frame-clock lock's bounds), to trace what made it late.
  TrackerFrameSkipped,
};
const char* eventCodeName(EventCode c);
/// The last enumerator of each enum: loops over every value end here (keep them last).
inline constexpr EventCode kLastEventCode = EventCode::TrackerFrameSkipped;
inline constexpr EventSource kLastEventSource = EventSource::Network;
/// Back from the stable names (as a session stores them); nullopt for a name no value has.
std::optional<EventCode> eventCodeFromName(const std::string& name);
std::optional<EventSource> eventSourceFromName(const std::string& name);

struct LogEvent {
  std::uint64_t sequence = 0;  ///< 1, 2, 3, … in append order
  double time_s = 0.0;         ///< the appending thread's clock
  EventSeverity severity = EventSeverity::Info;
  EventSource source = EventSource::System;
  EventCode code = EventCode::NavigatorMessage;
  std::string message;
};

class FaultLog {
 public:
  /// Keeps the newest `capacity` events; older ones are dropped and counted (a reader that
  /// falls that far behind sees the gap in the sequence numbers and in droppedCount()).
  explicit FaultLog(std::size_t capacity = 4096);

  std::uint64_t append(double time_s, EventSeverity severity, EventSource source, EventCode code,
                       std::string message);
  /// Every retained event with sequence > after_sequence, oldest first.
  std::vector<LogEvent> since(std::uint64_t after_sequence) const;
  /// The newest `count` events, oldest first.
  std::vector<LogEvent> newest(std::size_t count) const;
  std::uint64_t lastSequence() const;
  std::uint64_t droppedCount() const;

 private:
  const std::size_t capacity_;
  mutable std::mutex mutex_;
  std::deque<LogEvent> events_;
  std::uint64_t next_sequence_ = 1;
  std::uint64_t dropped_ = 0;
};

}  // namespace cathnav::app
