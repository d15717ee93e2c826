#pragma once
// One tracker frame as the application threads share it: what AuroraThread publishes, what
// ControlThread, the GUI and the recorder read copies of. A pose is only ever reachable through
// usablePose(), which refuses a sensor that is not tracked; stale frames are recognised by
// their tracker frame number, never by host time alone.
#include <array>
#include <cstdint>
#include <limits>
#include <optional>
#include <string>

#include "cathnav/model/types.hpp"

namespace cathnav::app {

/// The coils CathNav tracks: S1 on the shaft base, S2 on the tip, S3 the reference sensor at
/// the target landmark (thesis §3.3, §5.1). Same order as the simulated SCU's port handles.
enum class SensorRole : int { Base = 0, Tip = 1, Reference = 2 };
inline constexpr int kSensorRoleCount = 3;
inline constexpr std::array<SensorRole, 3> kAllSensorRoles{SensorRole::Base, SensorRole::Tip, SensorRole::Reference};
const char* sensorRoleName(SensorRole role);

/// Per-sensor tracking status as the Aurora reports it (port-status bits, MISSING records).
enum class SensorStatus : int {
  Ok,                    ///< occupied, initialized, enabled, inside the volume
  Missing,               ///< no solution this frame (MISSING record)
  OutOfVolume,           ///< 0x0040: outside the characterised volume; pose not trusted
  PartiallyOutOfVolume,  ///< 0x0080: pose reported, accuracy degraded
  Disturbed,             ///< 0x0200 and similar: field distortion flagged by the SCU
  NotConnected,          ///< port unoccupied or disabled: no coil
};
const char* sensorStatusName(SensorStatus status);

struct SensorReading {
  SensorStatus status = SensorStatus::NotConnected;
  model::SensorPose pose;  ///< meaningful only when hasPose(); never identity-by-default in use
  /// The SCU's unitless error estimate; NaN when the reply carried none.
  double rms_error = std::numeric_limits<double>::quiet_NaN();
  std::uint32_t port_status = 0;  ///< raw port-status bits, kept for the recorder
  int port_handle = 0;            ///< the tracker's port handle for this coil (0 = none)

  /// A pose exists and may be used for control, possibly with degraded quality (partially
  /// out of volume, disturbed): quality checks decide how much to trust it.
  bool hasPose() const {
    return status == SensorStatus::Ok || status == SensorStatus::PartiallyOutOfVolume ||
           status == SensorStatus::Disturbed;
  }
};

struct PoseFrame {
  /// Host time (the thread's Clock) at which the reply's last byte was read.
  double received_s = 0.0;
  /// Time the driver's request was written: received_s − request_s is the round trip.
  double requested_s = 0.0;
  /// The reply was owed to an earlier, timed-out request and read without a new one, so
  /// requested_s says nothing about when its frame was current (AuroraThread's frame clock
  /// starts afresh from it).
  bool late_reply = false;
  /// The tracker's own frame counter (TX/BX). Equal to the previous frame's: no new data.
  std::uint32_t frame_number = 0;
  std::uint16_t system_status = 0;  ///< raw system-status bits of the reply
  std::array<SensorReading, kSensorRoleCount> sensors{};

  const SensorReading& sensor(SensorRole r) const { return sensors[static_cast<int>(r)]; }
  SensorReading& sensor(SensorRole r) { return sensors[static_cast<int>(r)]; }
  /// The pose of `r` if the sensor is tracked; nullopt otherwise (never a default pose).
  std::optional<model::SensorPose> usablePose(SensorRole r) const {
    const auto& s = sensor(r);
    if (!s.hasPose()) return std::nullopt;
    return s.pose;
  }
};

/// What AuroraThread tells the rest about the link itself (separately from frames, so that
/// rejected replies are counted even though no frame is published for them).
struct TrackerHealth {
  std::uint64_t frames_published = 0;
  std::uint64_t frames_repeated = 0;   ///< replies whose frame number did not advance
  std::uint64_t replies_rejected = 0;  ///< CRC errors, garbled or truncated replies
  std::uint64_t reply_timeouts = 0;
  std::uint64_t frame_number_gaps = 0; ///< frames the tracker produced but we never saw
  std::uint64_t reinitializations = 0;
  std::string last_error;              ///< empty when nothing went wrong yet
  double last_error_s = 0.0;
};

}  // namespace cathnav::app
