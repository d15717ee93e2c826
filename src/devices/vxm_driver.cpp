#include "cathnav/devices/vxm_driver.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace cathnav::devices {

using model::Axis;

namespace {

const char* unitName(Axis a) { return a == Axis::Travel ? "mm" : "deg"; }

std::string fmt(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// Positions in messages: enough digits that "540.001 is outside 540" reads right.
std::string fmtValue(double v) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

/// Floating-point dust (45 − 0.05 + 0.05 = 45.000000000000007) is not a limit violation.
constexpr double kLimitTolerance_units = 1e-9;

std::string controllerErrorText(char letter) {
  switch (letter) {
    case 'B': return "no slave VXM on the bus for a motor 3/4 command";
    case 'M': return "program memory full";
    case 'L': return "more than 10 nested loops";
    case 'J': return "more than 4 nested jumps";
    case 'C': return "continuous-index error";
    case 'N': return "factory reset (setD0) happened";
    // Sent when the Stop input goes active (setI bit 1, MAN appendix C): the VXM has already
    // halted its motors itself. The driver fails like on any controller error, so the robot
    // faults and needs acknowledging and re-homing (R17).
    case 'S': return "its Stop input was activated (front-panel Stop or an e-stop on input 4): the VXM halted the motors";
    default: return std::string("error '") + letter + "'";
  }
}

void positive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) throw std::invalid_argument(std::string("VXM config: ") + name + " must be > 0");
}

}  // namespace

const char* moveOutcomeName(MoveOutcome o) {
  switch (o) {
    case MoveOutcome::Completed: return "completed";
    case MoveOutcome::Stopped: return "stopped";
    case MoveOutcome::TimedOut: return "timed out";
    case MoveOutcome::LimitTripped: return "limit tripped";
  }
  return "?";
}

void VxmDriverConfig::validate() const {
  if (robot.vxm_baud != 9600 && robot.vxm_baud != 19200 && robot.vxm_baud != 38400) {
    throw std::invalid_argument("VXM config: baud " + std::to_string(robot.vxm_baud) + " is not 9600, 19200 or 38400");
  }
  std::array<bool, 5> motor_used{};
  for (Axis a : model::kAllAxes) {
    const model::AxisParams& p = robot.axis(a);
    const std::string axis = std::string("VXM config, ") + model::axisName(a) + ": ";
    if (p.vxm_unit != 0 && p.vxm_unit != 1) throw std::invalid_argument(axis + "vxm_unit must be 0 (master) or 1 (slave)");
    const bool motor_ok = p.vxm_unit == 0 ? vxm::isMasterMotor(p.vxm_motor) : vxm::isSlaveMotor(p.vxm_motor);
    if (!motor_ok) throw std::invalid_argument(axis + "motor " + std::to_string(p.vxm_motor) + " is not on VXM unit " + std::to_string(p.vxm_unit) + " (1-2 master, 3-4 slave)");
    if (motor_used[static_cast<std::size_t>(p.vxm_motor)]) throw std::invalid_argument(axis + "motor " + std::to_string(p.vxm_motor) + " is used by two axes");
    motor_used[static_cast<std::size_t>(p.vxm_motor)] = true;
    if (!(std::isfinite(p.steps_per_rev) && p.steps_per_rev > 0)) throw std::invalid_argument(axis + "steps_per_rev must be > 0");
    if (!(std::isfinite(p.units_per_rev) && p.units_per_rev > 0)) throw std::invalid_argument(axis + "units_per_rev must be > 0");
    if (!(std::isfinite(p.min_units) && std::isfinite(p.max_units) && p.min_units < p.max_units)) {
      throw std::invalid_argument(axis + "limits must be finite with min < max");
    }
    if (a == Axis::Twist && (p.min_units < -kTwistHardLimit_deg || p.max_units > kTwistHardLimit_deg)) {
      throw std::invalid_argument(axis + "limits [" + fmt(p.min_units) + ", " + fmt(p.max_units) + "] deg exceed the hard limit of ±540 deg");
    }
    if (a == Axis::Knob && (p.min_units < -kKnobHardLimit_deg || p.max_units > kKnobHardLimit_deg)) {
      throw std::invalid_argument(axis + "limits [" + fmt(p.min_units) + ", " + fmt(p.max_units) + "] deg exceed the hard limit of ±45 deg");
    }
    const double max_steps = std::max(std::abs(p.min_units), std::abs(p.max_units)) / p.unitsPerStep();
    if (max_steps > static_cast<double>(vxm::kMaxRegister) - 1.0) throw std::invalid_argument(axis + "limits exceed the VXM's 24-bit position register");
    if (!(std::isfinite(p.max_speed_units_s) && p.max_speed_units_s > 0)) throw std::invalid_argument(axis + "max_speed_units_s must be > 0");
    const double sps = p.max_speed_units_s / p.unitsPerStep();
    if (sps < vxm::kMinSpeedSps || sps > vxm::kMaxSpeedSps + 1e-9) {
      throw std::invalid_argument(axis + "max speed is " + fmt(sps) + " steps/s; the VXM allows 1..6000");
    }
    if (p.acceleration < vxm::kMinAcceleration || p.acceleration > vxm::kMaxAcceleration) {
      throw std::invalid_argument(axis + "acceleration must be 1..127");
    }
    const VxmAxisHoming& h = homing[static_cast<std::size_t>(a)];
    if (h.speed_sps < 1 || h.speed_sps > 1000) throw std::invalid_argument(axis + "homing speed must be 1..1000 steps/s");
    if (h.backoff_steps < 1 || h.backoff_steps > vxm::kMaxIndexSteps) throw std::invalid_argument(axis + "homing back-off must be 1..16777215 steps");
    if (h.clear_steps < 1 || h.clear_steps > vxm::kMaxIndexSteps) throw std::invalid_argument(axis + "homing clear distance must be 1..16777215 steps");
    if (!(std::isfinite(h.search_range_units) && h.search_range_units >= 0)) throw std::invalid_argument(axis + "homing search range must be >= 0");
  }
  positive(query_timeout_s, "query_timeout_s");
  positive(completion_factor, "completion_factor");
  if (completion_factor < 1.0) throw std::invalid_argument("VXM config: completion_factor must be >= 1");
  positive(completion_margin_s, "completion_margin_s");
  positive(kill_timeout_s, "kill_timeout_s");
  positive(homing_margin_s, "homing_margin_s");
  positive(stop_check_interval_s, "stop_check_interval_s");
  if (query_retries < 0 || query_retries > 10) throw std::invalid_argument("VXM config: query_retries must be 0..10");
  if (homing_tolerance_steps < 0) throw std::invalid_argument("VXM config: homing_tolerance_steps must be >= 0");
}

VxmDriver::VxmDriver(VxmDriverConfig config, ChannelOpener open_line, const Clock& clock)
    : config_(std::move(config)), open_line_(std::move(open_line)), clock_(clock) {
  config_.validate();
  if (!open_line_) throw std::invalid_argument("VxmDriver needs a line opener");
}

VxmDriver::~VxmDriver() { shutdown(); }

// ---------------------------------------------------------------------------------------
// Limits: the defence below the controller
// ---------------------------------------------------------------------------------------

std::int64_t VxmDriver::targetSteps(Axis axis, double target_units) const {
  const model::AxisParams& p = config_.robot.axis(axis);
  const std::string name = model::axisName(axis);
  if (!std::isfinite(target_units)) throw VxmCommandRefused("VXM refused: " + name + " target is not a finite number");
  if (target_units > p.max_units && target_units <= p.max_units + kLimitTolerance_units) target_units = p.max_units;
  if (target_units < p.min_units && target_units >= p.min_units - kLimitTolerance_units) target_units = p.min_units;
  if (!p.withinLimits(target_units)) {
    throw VxmCommandRefused("VXM refused: " + name + " target " + fmtValue(target_units) + " " + unitName(axis) +
                            " is outside [" + fmtValue(p.min_units) + ", " + fmtValue(p.max_units) + "] " + unitName(axis));
  }
  // Rounding to whole steps must not step over a limit either.
  std::int64_t steps = p.toSteps(target_units);
  if (!p.withinLimits(p.fromSteps(steps))) {
    if (p.withinLimits(p.fromSteps(steps - 1))) {
      --steps;
    } else if (p.withinLimits(p.fromSteps(steps + 1))) {
      ++steps;
    } else {
      throw VxmCommandRefused("VXM refused: " + name + " range is narrower than one step");
    }
  }
  return steps;
}

void VxmDriver::checkTarget(Axis axis, double target_units) const { (void)targetSteps(axis, target_units); }

model::HandlePosition VxmDriver::commandedPosition() const {
  model::HandlePosition h;
  for (Axis a : model::kAllAxes) model::setHandleValue(h, a, config_.robot.axis(a).fromSteps(register_steps_[static_cast<int>(a)]));
  return h;
}

// ---------------------------------------------------------------------------------------
// Lifecycle
// ---------------------------------------------------------------------------------------

void VxmDriver::configure() {
  lifecycle_.require(DeviceState::Unconfigured, "configure");
  try {
    line_ = open_line_(static_cast<unsigned>(config_.robot.vxm_baud));
    scanner_.reset();
    running_ = false;
    homed_ = {};
    line_->write("F", 0.2 + wireTime_s(1));
    char status = queryStatus();
    if (status == 'B') {
      // A program from an earlier session is still running: stop it before anything else.
      running_ = true;
      kill();
      status = queryStatus();
    }
    if (status != 'R') {
      throw VxmDeviceError(std::string("VXM answered V with '") + status + "' after F; expected R (on-line and ready)");
    }
    line_->write("C", 0.2 + wireTime_s(1));
    readRegisters();
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("VXM start-up failed: ") + e.what());
    closeLine();
    throw;
  }
  lifecycle_.toInactiveFromUnconfigured();
}

void VxmDriver::activate() {
  lifecycle_.require(DeviceState::Inactive, "activate");
  lifecycle_.toActive();
}

void VxmDriver::deactivate() {
  lifecycle_.require(DeviceState::Active, "deactivate");
  lifecycle_.toInactiveFromActive();
}

void VxmDriver::cleanup() {
  lifecycle_.require(DeviceState::Inactive, "clean up");
  closeLine();
  lifecycle_.toUnconfiguredFromInactive();
}

void VxmDriver::closeLine() noexcept {
  if (line_) {
    try {
      line_->close();
    } catch (...) {
    }
    line_.reset();
  }
  running_ = false;
  scanner_.reset();
}

void VxmDriver::shutdown() noexcept {
  if (running_ && line_) {
    try {
      kill();
    } catch (...) {
    }
  }
  closeLine();
  homed_ = {};
  try {
    switch (lifecycle_.state()) {
      case DeviceState::Active:
        lifecycle_.toInactiveFromActive();
        lifecycle_.toUnconfiguredFromInactive();
        break;
      case DeviceState::Inactive: lifecycle_.toUnconfiguredFromInactive(); break;
      case DeviceState::Error: lifecycle_.resetFromError(); break;
      case DeviceState::Unconfigured: break;
    }
  } catch (...) {
  }
}

void VxmDriver::reset() {
  lifecycle_.require(DeviceState::Error, "reset");
  closeLine();
  homed_ = {};
  lifecycle_.resetFromError();
}

// ---------------------------------------------------------------------------------------
// Queries (stationary)
// ---------------------------------------------------------------------------------------

double VxmDriver::wireTime_s(std::size_t bytes) const {
  return static_cast<double>(bytes) * 10.0 / static_cast<double>(config_.robot.vxm_baud);
}

char VxmDriver::queryStatus() {
  for (int attempt = 0; attempt <= config_.query_retries; ++attempt) {
    line_->discardInput();
    scanner_.reset();
    line_->write("V", 0.2 + wireTime_s(1));
    const double deadline_s = clock_.now_s() + config_.query_timeout_s;
    while (clock_.now_s() < deadline_s) {
      std::string bytes;
      try {
        bytes = line_->readSome(deadline_s - clock_.now_s());
      } catch (const SerialTimeout&) {
        break;
      }
      for (const vxm::Event& e : scanner_.feed(bytes)) {
        switch (e.kind) {
          case vxm::EventKind::Ready: return 'R';
          case vxm::EventKind::Busy: return 'B';
          case vxm::EventKind::JogIdle: return 'J';
          case vxm::EventKind::JogMoving: return 'b';
          case vxm::EventKind::ControllerError: throw VxmDeviceError("VXM reported " + controllerErrorText(e.detail));
          case vxm::EventKind::Unexpected: ++unexpected_bytes_; break;
          default: break;
        }
      }
    }
  }
  throw VxmDeviceError("VXM did not answer V within " + fmt(config_.query_timeout_s) + " s (" +
                       std::to_string(config_.query_retries + 1) + " attempts)");
}

std::int32_t VxmDriver::queryPosition(int motor) {
  const char letter = vxm::positionQuery(motor);
  for (int attempt = 0; attempt <= config_.query_retries; ++attempt) {
    line_->discardInput();
    scanner_.reset();
    line_->write(std::string(1, letter), 0.2 + wireTime_s(1));
    const double deadline_s = clock_.now_s() + config_.query_timeout_s + wireTime_s(9);
    while (clock_.now_s() < deadline_s) {
      std::string bytes;
      try {
        bytes = line_->readSome(deadline_s - clock_.now_s());
      } catch (const SerialTimeout&) {
        break;
      }
      for (const vxm::Event& e : scanner_.feed(bytes)) {
        if (e.kind == vxm::EventKind::Position) return e.position;
        if (e.kind == vxm::EventKind::ControllerError) throw VxmDeviceError("VXM reported " + controllerErrorText(e.detail));
        if (e.kind == vxm::EventKind::Unexpected) ++unexpected_bytes_;
      }
    }
  }
  throw VxmDeviceError(std::string("VXM did not answer the position query ") + letter + " within " +
                       fmt(config_.query_timeout_s) + " s (" + std::to_string(config_.query_retries + 1) + " attempts)");
}

model::HandlePosition VxmDriver::readPositions() {
  const DeviceState s = lifecycle_.state();
  if (s != DeviceState::Active && s != DeviceState::Inactive) lifecycle_.require(DeviceState::Inactive, "read positions");
  try {
    readRegisters();
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("VXM position read failed: ") + e.what());
    throw;
  }
  return commandedPosition();
}

void VxmDriver::readRegisters() {
  for (Axis a : model::kAllAxes) {
    const std::int32_t steps = queryPosition(config_.robot.axis(a).vxm_motor);
    register_steps_[static_cast<int>(a)] = steps;
  }
}

vxm::LimitSwitches VxmDriver::readLimitSwitches() {
  const DeviceState s = lifecycle_.state();
  if (s != DeviceState::Active && s != DeviceState::Inactive) lifecycle_.require(DeviceState::Inactive, "read limit switches");
  for (int attempt = 0; attempt <= config_.query_retries; ++attempt) {
    line_->discardInput();
    scanner_.reset();
    line_->write("?", 0.2 + wireTime_s(1));
    try {
      const std::string byte = line_->readExactly(1, config_.query_timeout_s);
      return vxm::LimitSwitches{static_cast<std::uint8_t>(byte[0])};
    } catch (const SerialTimeout&) {
    }
  }
  throw VxmDeviceError("VXM did not answer the limit-switch query ? within " + fmt(config_.query_timeout_s) + " s");
}

// ---------------------------------------------------------------------------------------
// Running programs
// ---------------------------------------------------------------------------------------

VxmDriver::WaitResult VxmDriver::waitForRunEnd(double deadline_s, bool honour_stop) {
  bool limit_seen = false;
  for (;;) {
    if (honour_stop && stop_requested_.load()) return WaitResult::StopRequested;
    const double now_s = clock_.now_s();
    if (now_s >= deadline_s - 1e-6) return WaitResult::DeadlinePassed;  // see ByteChannel::fill
    std::string bytes;
    try {
      bytes = line_->readSome(std::min(config_.stop_check_interval_s, deadline_s - now_s));
    } catch (const SerialTimeout&) {
      continue;
    }
    for (const vxm::Event& e : scanner_.feed(bytes)) {
      switch (e.kind) {
        case vxm::EventKind::RunFinished:
          running_ = false;
          return limit_seen ? WaitResult::LimitTripped : WaitResult::Finished;
        case vxm::EventKind::LimitTripped: limit_seen = true; break;
        case vxm::EventKind::ControllerError: {
          const std::string what = "VXM reported " + controllerErrorText(e.detail);
          // The error may have come while the program was still on the wire (the Stop input
          // pressed as it went out): its R then reaches the controller after the error and the
          // program runs. Kill it, and wait for the kill's '^', before reporting the error —
          // not when the device is next re-initialised.
          if (running_) {
            running_ = false;  // the kill's own wait must not come back here
            try {
              line_->write("K", 0.2 + wireTime_s(1));
              waitForRunEnd(clock_.now_s() + config_.kill_timeout_s, false);
            } catch (const std::exception&) {
              // The line or the controller is failing too; the error below says what it reported.
            }
          }
          throw VxmDeviceError(what);
        }
        case vxm::EventKind::Unexpected: ++unexpected_bytes_; break;
        default: break;
      }
    }
  }
}

void VxmDriver::kill() {
  line_->write("K", 0.2 + wireTime_s(1));
  const WaitResult r = waitForRunEnd(clock_.now_s() + config_.kill_timeout_s, false);
  if (r == WaitResult::DeadlinePassed) {
    throw VxmDeviceError("VXM did not acknowledge K with ^ within " + fmt(config_.kill_timeout_s) + " s");
  }
  running_ = false;
}

int VxmDriver::speedSps(Axis axis) const {
  const model::AxisParams& p = config_.robot.axis(axis);
  const double wanted = speed_override_units_s_[static_cast<std::size_t>(axis)];
  const double units_s = std::isfinite(wanted) && wanted > 0.0 ? std::min(wanted, p.max_speed_units_s) : p.max_speed_units_s;
  const double sps = std::floor(units_s / p.unitsPerStep() + 1e-9);
  return static_cast<int>(std::clamp(sps, 1.0, static_cast<double>(vxm::kMaxSpeedSps)));
}

MoveReport VxmDriver::withPositionsReadBack(MoveReport report, double started_s) {
  readRegisters();
  report.position = commandedPosition();
  report.elapsed_s = clock_.now_s() - started_s;
  return report;
}

MoveReport VxmDriver::moveTo(const model::HandlePosition& target) {
  return execute({target.travel_mm, target.twist_deg, target.knob_deg});
}

MoveReport VxmDriver::moveTo(const model::HandlePosition& target, const std::array<double, 3>& speed_units_s) {
  struct Restore {
    std::array<double, 3>& s;
    ~Restore() { s = {}; }
  } restore{speed_override_units_s_};
  speed_override_units_s_ = speed_units_s;
  return execute({target.travel_mm, target.twist_deg, target.knob_deg});
}

MoveReport VxmDriver::moveAxisTo(Axis axis, double target_units) {
  std::array<std::optional<double>, 3> targets{};
  targets[static_cast<std::size_t>(axis)] = target_units;
  return execute(targets);
}

MoveReport VxmDriver::moveBy(const model::HandlePosition& delta) {
  // Relative requests become absolute targets from the registers' positions, so a chain of
  // small steps meets the same limit check as one big move.
  const model::HandlePosition now = commandedPosition();
  std::array<std::optional<double>, 3> targets{};
  for (Axis a : model::kAllAxes) {
    const double d = model::handleValue(delta, a);
    if (!std::isfinite(d)) throw VxmCommandRefused(std::string("VXM refused: ") + model::axisName(a) + " step is not a finite number");
    if (d != 0.0) targets[static_cast<std::size_t>(a)] = model::handleValue(now, a) + d;
  }
  return execute(targets);
}

MoveReport VxmDriver::execute(const std::array<std::optional<double>, 3>& targets) {
  lifecycle_.require(DeviceState::Active, "move");
  // Every axis is checked before anything is sent: a refused axis refuses the whole move.
  std::vector<AxisTarget> moving;
  for (Axis a : model::kAllAxes) {
    const auto& t = targets[static_cast<std::size_t>(a)];
    if (!t) continue;
    const std::int64_t steps = targetSteps(a, *t);
    if (steps == register_steps_[static_cast<int>(a)]) continue;
    if (config_.require_homing && !homed_[static_cast<int>(a)]) {
      throw VxmCommandRefused(std::string("VXM refused: ") + model::axisName(a) + " has not been homed");
    }
    const model::AxisParams& p = config_.robot.axis(a);
    moving.push_back({a, steps, vxm::trapezoidMoveTime_s(steps - register_steps_[static_cast<int>(a)], speedSps(a), p.acceleration)});
  }

  MoveReport report;
  report.position = commandedPosition();
  if (stop_requested_.load()) {
    report.outcome = MoveOutcome::Stopped;
    report.message = "stop is latched: move not started";
    return report;
  }
  if (moving.empty()) {
    report.message = "already at the target";
    return report;
  }

  // One VXM runs one motor at a time: pair each slave-motor move with the longest remaining
  // master-motor move in "( )", run the rest one after the other.
  vxm::VxmProgram program;
  std::vector<AxisTarget> slaves, masters;
  for (const auto& m : moving) {
    const model::AxisParams& p = config_.robot.axis(m.axis);
    program.speed(p.vxm_motor, speedSps(m.axis)).acceleration(p.vxm_motor, p.acceleration);
    (vxm::isSlaveMotor(p.vxm_motor) ? slaves : masters).push_back(m);
  }
  const auto longest_first = [](const AxisTarget& x, const AxisTarget& y) { return x.time_s > y.time_s; };
  std::sort(slaves.begin(), slaves.end(), longest_first);
  std::sort(masters.begin(), masters.end(), longest_first);
  const auto motion = [&](const AxisTarget& m) { return vxm::Motion{config_.robot.axis(m.axis).vxm_motor, m.target_steps, true}; };
  std::size_t i = 0;
  for (; i < slaves.size() && i < masters.size(); ++i) {
    program.together(motion(slaves[i]), motion(masters[i]));
    report.expected_s += std::max(slaves[i].time_s, masters[i].time_s);
  }
  for (std::size_t j = i; j < slaves.size(); ++j) {
    program.motion(motion(slaves[j]));
    report.expected_s += slaves[j].time_s;
  }
  for (std::size_t j = i; j < masters.size(); ++j) {
    program.motion(motion(masters[j]));
    report.expected_s += masters[j].time_s;
  }
  report.program = program.text();
  report.deadline_s = report.expected_s * config_.completion_factor + config_.completion_margin_s + wireTime_s(report.program.size());

  const double started_s = clock_.now_s();
  try {
    line_->discardInput();
    scanner_.reset();
    running_ = true;
    line_->write(report.program, 0.2 + 2.0 * wireTime_s(report.program.size()));
    switch (waitForRunEnd(started_s + report.deadline_s, true)) {
      case WaitResult::Finished:
        for (const auto& m : moving) register_steps_[static_cast<int>(m.axis)] = m.target_steps;
        report.outcome = MoveOutcome::Completed;
        report.position = commandedPosition();
        report.elapsed_s = clock_.now_s() - started_s;
        return report;
      case WaitResult::StopRequested:
        kill();
        report.outcome = MoveOutcome::Stopped;
        report.message = "stopped on request (K)";
        return withPositionsReadBack(std::move(report), started_s);
      case WaitResult::LimitTripped:
        report.outcome = MoveOutcome::LimitTripped;
        report.message = "a limit switch tripped during a normal move";
        report = withPositionsReadBack(std::move(report), started_s);
        lifecycle_.fail(report.message);
        return report;
      case WaitResult::DeadlinePassed: break;
    }
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("VXM move failed: ") + e.what());
    throw;
  }
  // Silent past the expected completion: kill, then Error whatever the kill did.
  report.outcome = MoveOutcome::TimedOut;
  report.message = "VXM did not report the end of the move within " + fmt(report.deadline_s) + " s (expected " +
                   fmt(report.expected_s) + " s): killed";
  try {
    kill();
    report = withPositionsReadBack(std::move(report), started_s);
  } catch (const std::exception& e) {
    report.message += std::string("; ") + e.what();
    report.elapsed_s = clock_.now_s() - started_s;
  }
  lifecycle_.fail(report.message);
  return report;
}

// ---------------------------------------------------------------------------------------
// Homing
// ---------------------------------------------------------------------------------------

bool VxmDriver::runHomingStep(const std::string& program, double deadline_s, MoveReport& report) {
  line_->discardInput();
  scanner_.reset();
  running_ = true;
  line_->write(program, 0.2 + 2.0 * wireTime_s(program.size()));
  report.program += (report.program.empty() ? "" : " | ") + program;
  switch (waitForRunEnd(deadline_s, true)) {
    case WaitResult::Finished:
    case WaitResult::LimitTripped: return true;  // 'O' is expected while seeking a switch
    case WaitResult::StopRequested:
      kill();
      report.outcome = MoveOutcome::Stopped;
      report.message = "homing stopped on request (K)";
      return false;
    case WaitResult::DeadlinePassed:
      report.outcome = MoveOutcome::TimedOut;
      report.message = "homing did not finish within " + fmt(report.deadline_s) + " s: killed";
      try {
        kill();
      } catch (const std::exception& e) {
        report.message += std::string("; ") + e.what();
      }
      lifecycle_.fail(report.message);
      return false;
  }
  return false;
}

MoveReport VxmDriver::home(Axis axis) {
  lifecycle_.require(DeviceState::Active, "home");
  const auto ai = static_cast<std::size_t>(axis);
  const model::AxisParams& p = config_.robot.axis(axis);
  const VxmAxisHoming& h = config_.homing[ai];
  const int motor = p.vxm_motor;
  const bool plus = h.direction == HomingDirection::TowardPlus;
  const std::int64_t away = plus ? -1 : 1;  // leaving the switch
  MoveReport report;
  report.position = commandedPosition();
  if (stop_requested_.load()) {
    report.outcome = MoveOutcome::Stopped;
    report.message = "stop is latched: homing not started";
    return report;
  }
  homed_[ai] = false;
  const double range_units = h.search_range_units > 0 ? h.search_range_units : p.max_units - p.min_units;
  const auto search_steps = static_cast<std::int64_t>(std::ceil(range_units / p.unitsPerStep())) + h.backoff_steps;
  const double clear_s = vxm::trapezoidMoveTime_s(h.clear_steps, h.speed_sps, p.acceleration);
  const double search_s = vxm::trapezoidMoveTime_s(search_steps, h.speed_sps, p.acceleration);
  const double backoff_s = vxm::trapezoidMoveTime_s(h.backoff_steps, h.speed_sps, p.acceleration);
  report.expected_s = search_s + backoff_s;
  report.deadline_s = report.expected_s * config_.completion_factor + 2.0 * config_.homing_margin_s;
  const double started_s = clock_.now_s();
  const std::string name = model::axisName(axis);
  const std::string which = std::string(plus ? "+" : "-") + " switch of motor " + std::to_string(motor);
  const auto step = [&](const vxm::VxmProgram& program, double duration_s) {
    return runHomingStep(program.text(), clock_.now_s() + duration_s * config_.completion_factor + config_.homing_margin_s,
                         report);
  };
  const auto abandoned = [&]() {
    if (report.outcome == MoveOutcome::Stopped) return withPositionsReadBack(std::move(report), started_s);
    report.elapsed_s = clock_.now_s() - started_s;
    return report;
  };
  try {
    // 0. Starting on the switch (a rotary's zone, a slide parked on its limit): leave it
    //    first, so that the seek ends on the switch's edge, always from the same side.
    if (readLimitSwitches().tripped(motor, plus)) {
      vxm::VxmProgram clear;
      clear.speed(motor, h.speed_sps).acceleration(motor, p.acceleration).index(motor, away * h.clear_steps);
      if (!step(clear, clear_s)) return abandoned();
      if (readLimitSwitches().tripped(motor, plus)) {
        throw VxmDeviceError("homing " + name + ": the " + which + " is still tripped after moving " +
                             std::to_string(h.clear_steps) + " steps away from it");
      }
    }
    // 1. Seek the switch; the run must end with it tripped.
    vxm::VxmProgram seek;
    seek.speed(motor, h.speed_sps).acceleration(motor, p.acceleration).seekSwitch(motor, plus);
    if (!step(seek, search_s)) return abandoned();
    if (!readLimitSwitches().tripped(motor, plus)) {
      throw VxmDeviceError("homing " + name + ": the seek ended but the " + which + " reads released (switch fault or wiring)");
    }
    // 2. The switch edge is handle 0: zero the register there, then back off the switch.
    vxm::VxmProgram back;
    back.speed(motor, h.speed_sps).acceleration(motor, p.acceleration).zeroHere(motor).index(motor, away * h.backoff_steps);
    if (!step(back, backoff_s)) return abandoned();
    // 3. Verify: switch released, register at the back-off distance.
    if (readLimitSwitches().tripped(motor, plus)) {
      throw VxmDeviceError("homing " + name + ": the " + which + " is still tripped after backing off " +
                           std::to_string(h.backoff_steps) + " steps");
    }
    const std::int32_t pos = queryPosition(motor);
    register_steps_[ai] = pos;
    if (std::llabs(pos - away * h.backoff_steps) > config_.homing_tolerance_steps) {
      throw VxmDeviceError("homing " + name + ": register reads " + std::to_string(pos) + " steps after zeroing, expected " +
                           std::to_string(away * h.backoff_steps));
    }
  } catch (const std::exception& e) {
    lifecycle_.fail(std::string("homing failed: ") + e.what());
    throw;
  }
  homed_[ai] = true;
  report.outcome = MoveOutcome::Completed;
  report.position = commandedPosition();
  report.elapsed_s = clock_.now_s() - started_s;
  return report;
}

}  // namespace cathnav::devices
