#pragma once
// The application's one hand-over to the session recorder: converts the values the threads
// share into session records and queues them with SessionRecorder::tryPush (never waits for
// the disk). A sink without a recorder does nothing, so the threads call it unconditionally.
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "cathnav/app/fault_log.hpp"
#include "cathnav/app/pose_frame.hpp"
#include "cathnav/model/types.hpp"
#include "cathnav/session/recorder.hpp"

namespace cathnav::app {

class SessionSink {
 public:
  /// `recorder` may be null (no recording); it must outlive the sink.
  explicit SessionSink(session::SessionRecorder* recorder = nullptr) : recorder_(recorder) {}

  bool active() const { return recorder_ != nullptr || segment_attached_.load(); }

  /// A second recorder for a part of the session (e.g. the console's scenario runs, each in a
  /// file of its own for the analysis): from attach to detach it gets a copy of every record.
  /// Any thread; the threads' pushes take a mutex only to copy the pointer, never for the disk.
  void attachSegment(std::shared_ptr<session::SessionRecorder> recorder);
  void detachSegment();
  void trackerFrame(const PoseFrame& frame);
  /// Frame numbers the tracker produced but CathNav rejected (cause e.g. "rejected_crc").
  void frameGap(std::int64_t first_frame, std::int64_t last_frame, double t_s, const std::string& cause);
  void motionCommand(double t_s, std::uint64_t id, const model::HandlePosition& target, const std::string& program);
  void vxmReply(double t_s, std::uint64_t id, const std::string& reply);
  void stagePositions(double t_s, const std::string& source, const model::HandlePosition& p);
  void navigatorState(double t_s, const std::string& state, const std::string& message);
  void userAction(double t_s, const std::string& action, const std::string& detail);
  void event(const LogEvent& e);
  void push(session::Record record);

  /// Records the recorder refused (queue full); the recorder also counts and writes them as gaps.
  std::uint64_t refused() const { return refused_.load(); }

 private:
  session::SessionRecorder* recorder_;
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<bool> segment_attached_{false};
  mutable std::mutex segment_mutex_;
  std::shared_ptr<session::SessionRecorder> segment_;
};

/// The session recorder's status name for a sensor status.
session::SensorStatus toSessionStatus(SensorStatus s);

}  // namespace cathnav::app
