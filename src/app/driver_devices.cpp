#include "cathnav/app/driver_devices.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace cathnav::app {

using Outcome = RobotMoveResult::Outcome;

// ---- WriteTimestampChannel --------------------------------------------------------------------

WriteTimestampChannel::WriteTimestampChannel(std::unique_ptr<devices::ByteChannel> inner, const Clock& clock,
                                             std::shared_ptr<WriteStamp> stamp)
    : ByteChannel(clock), inner_(std::move(inner)), stamp_(std::move(stamp)) {
  if (!inner_ || !stamp_) throw std::invalid_argument("WriteTimestampChannel: needs a channel and a stamp");
}

void WriteTimestampChannel::write(std::string_view bytes, double timeout_s) {
  if (stamp_->armed) {
    stamp_->first_write_s = clock().now_s();
    stamp_->armed = false;
  }
  inner_->write(bytes, timeout_s);
}

std::size_t WriteTimestampChannel::readRaw(char* out, std::size_t capacity, double timeout_s) {
  // The inner channel's public read hands over everything it has; keep what does not fit.
  if (spill_.empty()) spill_ = inner_->readSome(timeout_s);
  const std::size_t n = std::min(capacity, spill_.size());
  std::memcpy(out, spill_.data(), n);
  spill_.erase(0, n);
  return n;
}

void WriteTimestampChannel::discardRawInput() {
  spill_.clear();
  inner_->discardInput();
}

// ---- AuroraTracker ---------------------------------------------------------------------------

SensorReading sensorReadingFromRecord(const devices::aurora::HandleRecord& record) {
  using devices::aurora::HandleStatus;
  namespace ps = devices::aurora::port_status;
  SensorReading s;
  s.port_handle = record.handle;
  s.port_status = record.port_status;
  switch (record.status) {
    case HandleStatus::Disabled:
    case HandleStatus::Unoccupied: s.status = SensorStatus::NotConnected; break;
    case HandleStatus::Missing: s.status = SensorStatus::Missing; break;
    case HandleStatus::Ok:
      if (!record.pose || record.stale) s.status = SensorStatus::Missing;  // old data is no pose
      else if (record.outOfVolume()) s.status = SensorStatus::OutOfVolume;
      else if (record.partiallyOutOfVolume()) s.status = SensorStatus::PartiallyOutOfVolume;
      else if ((record.port_status & (ps::kDisturbance | ps::kProcessingException | ps::kSensorBroken)) != 0) {
        s.status = SensorStatus::Disturbed;
      } else {
        s.status = SensorStatus::Ok;
      }
      break;
  }
  if (s.hasPose()) {
    s.pose = *record.pose;
    s.rms_error = record.rms_error;
  }
  return s;
}

AuroraTracker::AuroraTracker(devices::AuroraDriverConfig config, devices::ChannelOpener open_line, const Clock& clock,
                             AuroraTrackerOptions options)
    : clock_(clock), driver_(std::move(config), std::move(open_line), clock), options_(options) {}

void AuroraTracker::configure() {
  driver_.configure();
  handle_of_role_ = {};
  const auto& tools = driver_.tools();
  bool located = !tools.empty();
  for (const auto& t : tools) located = located && t.location.has_value();
  if (located) {
    for (int role = 0; role < 3; ++role) {
      for (const auto& t : tools) {
        if (t.location->port == options_.port_of_role[static_cast<std::size_t>(role)]) {
          handle_of_role_[static_cast<std::size_t>(role)] = t.handle;
        }
      }
    }
  } else {
    std::vector<int> handles;
    for (const auto& t : tools) handles.push_back(t.handle);
    std::sort(handles.begin(), handles.end());
    for (std::size_t i = 0; i < 3 && i < handles.size(); ++i) handle_of_role_[i] = handles[i];
  }
}

TrackerPoll AuroraTracker::poll() {
  TrackerPoll p;
  const double requested = clock_.now_s();
  const devices::PollResult r = driver_.poll();
  p.problem = r.problem;
  switch (r.status) {
    case devices::PollStatus::BadReply: p.status = TrackerPoll::Status::Rejected; return p;
    case devices::PollStatus::Timeout: p.status = TrackerPoll::Status::Timeout; return p;
    case devices::PollStatus::DeviceError: p.status = TrackerPoll::Status::DeviceError; return p;
    case devices::PollStatus::Frame: break;
  }
  p.status = TrackerPoll::Status::Frame;
  PoseFrame& f = p.frame;
  f.requested_s = requested;
  f.received_s = r.frame.host_time_s;
  f.late_reply = r.frame.late;
  f.system_status = r.frame.reply.system_status;
  f.frame_number = r.frame.frame_number ? *r.frame.frame_number : ++synthetic_frame_;
  for (int role = 0; role < 3; ++role) {
    SensorReading& s = f.sensors[static_cast<std::size_t>(role)];
    const int handle = handle_of_role_[static_cast<std::size_t>(role)];
    const devices::aurora::HandleRecord* rec = handle ? r.frame.reply.find(static_cast<std::uint8_t>(handle)) : nullptr;
    if (rec) {
      s = sensorReadingFromRecord(*rec);
    } else {
      s.status = SensorStatus::NotConnected;
      s.port_handle = handle;
    }
  }
  return p;
}

// ---- VxmRobot --------------------------------------------------------------------------------

devices::AuroraDriverConfig auroraDriverConfigFrom(const config::AppConfig& cfg) {
  devices::AuroraDriverConfig c;
  c.fast_baud = static_cast<unsigned>(cfg.tracker.fast_baud);
  c.reply_format = cfg.tracker.reply_format == "BX" ? devices::AuroraReplyFormat::Binary : devices::AuroraReplyFormat::Text;
  c.poll_rate_hz = cfg.tracker.frame_rate_hz;
  return c;
}

devices::VxmDriverConfig vxmDriverConfigFrom(const config::AppConfig& cfg) {
  devices::VxmDriverConfig c;
  c.robot = cfg.robot;
  c.completion_factor = 1.0 + cfg.safety.vxm_completion_margin_fraction;
  c.completion_margin_s = cfg.safety.vxm_completion_margin_s;
  c.kill_timeout_s = cfg.safety.kill_reply_timeout_s;
  c.homing_margin_s = cfg.safety.homing_deadline_margin_s;
  return c;
}

devices::VxmDriverConfig VxmRobot::shifted(devices::VxmDriverConfig config, const std::optional<model::HandlePosition>& offset) {
  if (!offset) return config;
  config.require_homing = false;
  for (model::Axis a : model::kAllAxes) {
    model::AxisParams& p = config.robot.axis(a);
    p.min_units -= model::handleValue(*offset, a);
    p.max_units -= model::handleValue(*offset, a);
  }
  return config;
}

VxmRobot::VxmRobot(devices::VxmDriverConfig config, devices::ChannelOpener open_line, const Clock& clock,
                   std::optional<model::HandlePosition> declared_power_on_handle)
    : clock_(clock),
      declared_(declared_power_on_handle),
      driver_(shifted(std::move(config), declared_power_on_handle),
              [stamp = stamp_, &clock, open = std::move(open_line)](unsigned baud) {
                return std::unique_ptr<devices::ByteChannel>(std::make_unique<WriteTimestampChannel>(open(baud), clock, stamp));
              },
              clock) {}

model::HandlePosition VxmRobot::toAbsolute(const model::HandlePosition& registers) const {
  if (!declared_) return registers;
  return model::HandlePosition::fromVector(registers.asVector() + declared_->asVector());
}

void VxmRobot::configure() {
  driver_.configure();
  declared_homed_ = {};
}

void VxmRobot::reset() {
  driver_.reset();
  declared_homed_ = {};
}

bool VxmRobot::homed(model::Axis axis) const {
  return declared_ ? declared_homed_[static_cast<int>(axis)] : driver_.homed(axis);
}

model::HandlePosition VxmRobot::readPositions() { return toAbsolute(driver_.readPositions()); }

RobotMoveResult VxmRobot::convert(const devices::MoveReport& r) const {
  RobotMoveResult out;
  switch (r.outcome) {
    case devices::MoveOutcome::Completed: out.outcome = Outcome::Completed; break;
    case devices::MoveOutcome::Stopped: out.outcome = Outcome::Stopped; break;
    case devices::MoveOutcome::TimedOut: out.outcome = Outcome::TimedOut; break;
    case devices::MoveOutcome::LimitTripped: out.outcome = Outcome::LimitTripped; break;
  }
  out.position = toAbsolute(r.position);
  out.expected_s = r.expected_s;
  out.program = r.program;
  out.message = r.message;
  return out;
}

RobotMoveResult VxmRobot::moveTo(const model::HandlePosition& target, const std::array<double, 3>& speed_units_s) {
  stamp_->arm();
  RobotMoveResult out;
  try {
    const model::HandlePosition registers =
        declared_ ? model::HandlePosition::fromVector(target.asVector() - declared_->asVector()) : target;
    out = convert(driver_.moveTo(registers, speed_units_s));
  } catch (const devices::VxmCommandRefused& e) {
    out.outcome = Outcome::Refused;
    out.position = toAbsolute(driver_.commandedPosition());
    out.message = e.what();
    return out;
  }
  if (!out.program.empty()) out.first_byte_written_s = stamp_->first_write_s;
  return out;
}

RobotMoveResult VxmRobot::home(model::Axis axis) {
  RobotMoveResult out;
  if (declared_) {
    // Engineering mode: the registers are trusted to count from the declared handle position.
    try {
      driver_.checkTarget(axis, model::handleValue(driver_.commandedPosition(), axis));
    } catch (const devices::VxmCommandRefused& e) {
      out.outcome = Outcome::Refused;
      out.message = std::string("declared reference refused: ") + e.what();
      return out;
    }
    declared_homed_[static_cast<int>(axis)] = true;
    out.position = toAbsolute(driver_.commandedPosition());
    out.message = "reference declared (engineering mode), not homed against the switch";
    return out;
  }
  try {
    out = convert(driver_.home(axis));
  } catch (const devices::VxmCommandRefused& e) {
    out.outcome = Outcome::Refused;
    out.message = e.what();
  }
  return out;
}

std::array<LimitSwitches, 3> VxmRobot::readLimitSwitches() {
  const devices::vxm::LimitSwitches raw = driver_.readLimitSwitches();
  std::array<LimitSwitches, 3> out{};
  for (model::Axis a : model::kAllAxes) {
    const int motor = driver_.config().robot.axis(a).vxm_motor;
    out[static_cast<int>(a)].minus_tripped = raw.tripped(motor, false);
    out[static_cast<int>(a)].plus_tripped = raw.tripped(motor, true);
  }
  return out;
}

// ---- DriverEncoders --------------------------------------------------------------------------

DriverEncoders::DriverEncoders(std::unique_ptr<devices::EncoderInterface> encoder, const model::RobotParams& robot,
                               std::array<int, 3> channel_of_axis)
    : encoder_(std::move(encoder)), robot_(robot), channel_of_axis_(channel_of_axis) {
  if (!encoder_) throw std::invalid_argument("DriverEncoders: no encoder interface given");
}

model::HandlePosition DriverEncoders::read() {
  return devices::encoderPosition(encoder_->read(), robot_, channel_of_axis_);
}

}  // namespace cathnav::app
