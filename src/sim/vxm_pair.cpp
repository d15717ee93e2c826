#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cathnav/sim/vxm_emulator.hpp"

namespace cathnav::sim {
namespace {

constexpr int kProgramBytes = 256;
constexpr std::int64_t kHomingGiveUpSteps = 16777215;  // "gives up after about 16 million steps"
constexpr std::size_t kMaxViolationsKept = 10000;

std::int64_t wrap24(std::int64_t v) {
  v &= 0xFFFFFF;
  if (v & 0x800000) v -= 0x1000000;
  return v;
}

std::string signed7(std::int64_t v) {
  const std::string digits = std::to_string(v < 0 ? -v : v);
  return std::string(1, v < 0 ? '-' : '+') + std::string(digits.size() < 7 ? 7 - digits.size() : 0, '0') + digits;
}

bool isDigit(char c) { return c >= '0' && c <= '9'; }

bool isTerminator(char c) { return c == ',' || c == '.' || c == '\r' || c == '\n'; }

// Upper-case letters that begin a valued command (stored, or a setting).
bool startsUpperToken(char c) { return std::string_view("ISAPOBLJU").find(c) != std::string_view::npos; }
// Lower-case words: lst, res, rsm, set…, get….
bool startsLowerToken(char c) { return c == 'l' || c == 'r' || c == 's' || c == 'g'; }

bool tokenAccepts(const std::string& tok, char c) {
  switch (tok[0]) {
    case 'I': return isDigit(c) || c == 'A' || c == 'M' || c == '-';
    case 'S': return isDigit(c) || c == 'A' || c == 'M';
    case 'A': return isDigit(c) || c == 'M';
    case 'P': return isDigit(c) || c == 'M' || c == '-';
    case 'O': case 'B': return isDigit(c);
    case 'L': case 'J': case 'U': return isDigit(c) || c == 'A' || c == 'M' || c == '-';
    default: return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || isDigit(c) || c == '-';
  }
}

std::array<StageAxis, 3> makeStages(const model::RobotParams& robot, const std::array<StageGeometry, 3>& g) {
  using model::Axis;
  return {StageAxis(Axis::Travel, robot.axis(Axis::Travel), g[0]), StageAxis(Axis::Twist, robot.axis(Axis::Twist), g[1]),
          StageAxis(Axis::Knob, robot.axis(Axis::Knob), g[2])};
}

// Parses "[-]digits" (at most 9 digits); nullopt if malformed.
std::optional<std::int64_t> parseSignedInt(const std::string& s, std::size_t from, bool* negative = nullptr) {
  std::size_t i = from;
  bool neg = false;
  if (i < s.size() && s[i] == '-') {
    neg = true;
    ++i;
  }
  if (i >= s.size() || s.size() - i > 9) return std::nullopt;
  std::int64_t v = 0;
  for (; i < s.size(); ++i) {
    if (!isDigit(s[i])) return std::nullopt;
    v = v * 10 + (s[i] - '0');
  }
  if (negative) *negative = neg;
  return neg ? -v : v;
}

}  // namespace

VxmConfig VxmConfig::forRobot(const model::RobotParams& robot) {
  VxmConfig c;
  c.baud = robot.vxm_baud;
  c.slave_present = false;
  for (model::Axis a : model::kAllAxes) {
    const model::AxisParams& p = robot.axis(a);
    if (p.vxm_motor < 1 || p.vxm_motor > 4) continue;
    VxmMotorSetup& m = c.motors[static_cast<std::size_t>(p.vxm_motor - 1)];
    m.accel = p.acceleration;
    m.limit_mode = a == model::Axis::Travel ? 0 : -2;
    if (p.vxm_motor >= 3) c.slave_present = true;
  }
  return c;
}

std::int64_t VxmUnit::registerAt(int motor_index, double t_s) const {
  if (move && move->motor_index == motor_index) {
    const auto done = static_cast<std::int64_t>(std::floor(move->profile.distanceAt(t_s) + 1e-9));
    return wrap24(move->register_at_start + move->direction * done);
  }
  return motors[static_cast<std::size_t>(motor_index)].register_steps;
}

VxmPair::VxmPair(const VxmConfig& config, const model::RobotParams& robot, const std::array<StageGeometry, 3>& stages,
                 double power_on_s)
    : SerialDeviceBase(config.baud), config_(config), robot_(robot), stages_(makeStages(robot, stages)) {
  if (config.baud != 9600 && config.baud != 19200 && config.baud != 38400) {
    throw std::invalid_argument("VXM: baud must be 9600, 19200 or 38400");
  }
  std::array<bool, 4> used{};
  for (model::Axis a : model::kAllAxes) {
    const int m = robot.axis(a).vxm_motor;
    const std::string name = model::axisName(a);
    if (m < 1 || m > 4) throw std::invalid_argument("VXM: axis " + name + " has no motor 1-4");
    if ((robot.axis(a).vxm_unit == 0) != (m <= 2)) {
      throw std::invalid_argument("VXM: axis " + name + ": motors 1-2 are on the master, 3-4 on the slave");
    }
    if (used[static_cast<std::size_t>(m - 1)]) throw std::invalid_argument("VXM: two axes on motor " + std::to_string(m));
    used[static_cast<std::size_t>(m - 1)] = true;
    // An axis on motor 3/4 with no slave is the "slave unpowered" fault: commands for it get
    // the 0xCB 'B' error and reset the master, as the manual describes.
  }
  saved_setup_ = config.motors;
  saved_baud_ = config.baud;
  units_[1].present = config.slave_present;
  powerCycle(power_on_s);
  for (model::Axis a : model::kAllAxes) {
    motorRef(robot.axis(a).vxm_motor).stage = &stages_[static_cast<std::size_t>(a)];
  }
}

void VxmPair::powerCycle(double t_s) {
  locked_ = false;
  frozen_ = false;
  softReset(t_s, false);
}

void VxmPair::softReset(double t_s, bool keep_baud) {
  stopAllMotion(t_s);
  running_ = false;
  mode_ = Mode::Local;
  token_.clear();
  current_motor_ = 1;
  programs_ = saved_programs_;
  program_index_ = 0;
  overtravel_setting_ = 0;
  decel_start_register_ = 0;
  capture_fifo_ = {};
  pc_ = 0;
  wait_until_s_ = kNever;
  stop_after_moves_ = false;
  mode_register_ = config_.slave_present ? 129 : 1;
  for (int m = 1; m <= 4; ++m) {
    VxmUnit::Motor& motor = motorRef(m);
    const VxmMotorSetup& s = saved_setup_[static_cast<std::size_t>(m - 1)];
    motor.register_steps = 0;
    motor.speed_sps = s.speed_sps;
    motor.full_power = false;
    motor.accel = s.accel;
    motor.limit_mode = s.limit_mode;
    motor.motor_type = s.motor_type;
  }
  if (!keep_baud) setBaud(saved_baud_);
}

void VxmPair::setFaults(const FaultPlan& plan) {
  setLineFaults(plan.vxm, plan.seed ^ 0x5658'4D00ull);
  freeze_at_s_ = plan.vxm_freeze_after_s ? *plan.vxm_freeze_after_s : kNever;
  for (StageAxis& s : stages_) s.setFaults(plan.stages);
}

model::HandlePosition VxmPair::actualHandlePosition(double t_s) const {
  model::HandlePosition h;
  for (model::Axis a : model::kAllAxes) model::setHandleValue(h, a, stage(a).handleUnits(t_s));
  return h;
}

double VxmPair::actualMotorSteps(model::Axis axis, double t_s) const { return stage(axis).actualSteps(t_s); }

std::int64_t VxmPair::positionRegister(int motor, double t_s) const {
  if (motor < 1 || motor > 4) throw std::out_of_range("VXM motor must be 1-4");
  return unitOf(motor).registerAt((motor - 1) % 2, t_s);
}

// ---------------------------------------------------------------------------------------------
// Bytes in

void VxmPair::onByte(char c, double t_s) {
  if (locked_) return;
  if (mode_ == Mode::Echo) transmit(std::string_view(&c, 1), t_s);
  handleChar(c, t_s);
}

void VxmPair::handleChar(char c, double t_s) {
  if (!token_.empty()) {
    if (c == ' ') return;  // spaces are optional anywhere
    if (isTerminator(c)) {
      completeToken(t_s);
      return;
    }
    if (tokenAccepts(token_, c)) {
      token_.push_back(c);
      if (tokenSelfCompletes()) completeToken(t_s);
      return;
    }
    // A character that cannot continue the token ends it and is then read on its own.
    completeToken(t_s);
    if (locked_) return;
  }
  if (c == ' ' || isTerminator(c)) return;
  if (c == '(' || c == ')') {
    if (mode_ == Mode::Local) return violation(t_s, std::string("'") + c + "' in Local mode");
    if (running_) return violation(t_s, std::string("'") + c + "' while a program runs");
    Instruction ins;
    ins.kind = c == '(' ? Instruction::GroupBegin : Instruction::GroupEnd;
    ins.text = std::string(1, c);
    store(ins, t_s);
    return;
  }
  if (startsUpperToken(c) || startsLowerToken(c)) {
    token_.assign(1, c);
    return;
  }
  immediate(c, t_s);
}

bool VxmPair::tokenSelfCompletes() const {
  const std::string& t = token_;
  if (t == "lst" || t == "res" || t == "rsm") return true;
  if (t.size() == 5 && t.compare(0, 4, "getD") == 0) return t[4] == 'M' || isDigit(t[4]);
  if (t.size() == 6 && t.compare(0, 3, "get") == 0 && std::string_view("MLjJ").find(t[3]) != std::string_view::npos) {
    return isDigit(t[4]) && t[5] == 'M';
  }
  return false;
}

void VxmPair::immediate(char c, double t_s) {
  const bool online = mode_ != Mode::Local;
  switch (c) {
    case 'F':
    case 'E':
    case 'G':
      if (running_) return violation(t_s, std::string("mode change '") + c + "' while a program runs");
      mode_ = c == 'F' ? Mode::OnLine : (c == 'E' ? Mode::Echo : Mode::GMode);
      return;
    case 'Q':
      if (running_) return violation(t_s, "'Q' while a program runs");
      mode_ = Mode::Local;
      return;
    case 'V':
      if (!online) return reply("J", t_s);
      return reply(running_ ? "B" : (mode_ == Mode::GMode ? "R\r" : "R"), t_s);
    case 'N':
      if (running_) return violation(t_s, "'N' while a program runs");
      for (int m = 1; m <= 4; ++m) motorRef(m).register_steps = 0;
      return;
    case 'D':
      if (!online) {
        // Local mode: "digitize", one line per motor with its axis letter.
        std::string lines = "X" + signed7(positionRegister(1, t_s)) + "\rY" + signed7(positionRegister(2, t_s)) + "\r";
        if (config_.slave_present) {
          lines += "Z" + signed7(positionRegister(3, t_s)) + "\rT" + signed7(positionRegister(4, t_s)) + "\r";
        }
        return reply(lines, t_s);
      }
      if (running_) decelerate(t_s);
      return;
    default:
      break;
  }
  if (!online) return violation(t_s, std::string("'") + c + "' in Local mode (send F, E or G first)");
  switch (c) {
    case 'K': return kill(t_s);
    case 'X': return reply(positionLine(1, t_s), t_s);
    case 'Y': return reply(positionLine(2, t_s), t_s);
    case 'Z':
    case 'T':
      if (!checkMotor(3, t_s)) return;
      if (anyMoving()) return violation(t_s, std::string("'") + c + "' while indexing (motors 3/4 are read only when stationary)");
      return reply(positionLine(c == 'Z' ? 3 : 4, t_s), t_s);
    case '!':
      for (int m = 0; m < 2; ++m) {
        auto& fifo = capture_fifo_[static_cast<std::size_t>(m)];
        if (fifo.size() < 4) fifo.push_back(positionRegister(m + 1, t_s));
      }
      return;
    default:
      break;
  }
  if (running_) {
    return violation(t_s, std::string("'") + c + "' while a program runs (only V X Y D K ! are real-time)");
  }
  switch (c) {
    case 'C':
      programs_[static_cast<std::size_t>(program_index_)] = Program{};
      return;
    case 'R': return run(t_s);
    case '?': return reply(std::string(1, static_cast<char>(limitByte(t_s))), t_s);
    case '~': return reply(std::string(1, static_cast<char>(0xFF)), t_s);
    case '$': return reply(std::string(1, '\0'), t_s);
    case '#': return reply(std::to_string(current_motor_) + "\r", t_s);
    case '*': return reply(signed7(decel_start_register_) + "\r", t_s);
    case 'x':
    case 'y': {
      const auto& fifo = capture_fifo_[c == 'x' ? 0 : 1];
      std::string lines;
      for (std::size_t i = 0; i < 4; ++i) lines += signed7(i < fifo.size() ? fifo[i] : 0) + "\r";
      return reply(lines, t_s);
    }
    case 'M': {
      const int used = programs_[static_cast<std::size_t>(program_index_)].bytes_used;
      return reply(std::to_string(kProgramBytes - used) + "\r", t_s);
    }
    case 'H': return violation(t_s, "Hold mode ('H') is not emulated");
    default: {
      const auto u = static_cast<unsigned char>(c);
      const std::string shown = (u >= 0x20 && u < 0x7F) ? std::string(1, c) : "0x" + std::to_string(u);
      return violation(t_s, "unknown command '" + shown + "'");
    }
  }
}

void VxmPair::completeToken(double t_s) {
  const std::string tok = token_;
  token_.clear();
  if (tok == "res") {
    if (running_) return violation(t_s, "'res' while a program runs");
    return softReset(t_s, false);
  }
  if (mode_ == Mode::Local) return violation(t_s, "'" + tok + "' in Local mode (send F, E or G first)");
  if (running_) return violation(t_s, "'" + tok + "' while a program runs (only V X Y D K ! are real-time)");

  if (tok == "lst") {
    const Program& p = programs_[static_cast<std::size_t>(program_index_)];
    std::string text = "PM" + std::to_string(program_index_) + " M" + std::to_string(kProgramBytes - p.bytes_used) + "\r";
    for (const Instruction& ins : p.code) text += ins.text + "\r";
    return reply(text, t_s);
  }
  if (tok == "rsm") {
    saved_programs_ = programs_;
    for (int m = 1; m <= 4; ++m) {
      const VxmUnit::Motor& motor = motorRef(m);
      saved_setup_[static_cast<std::size_t>(m - 1)] = {motor.speed_sps, motor.accel, motor.limit_mode, motor.motor_type};
    }
    saved_baud_ = baud();
    return replyReady(t_s);
  }
  if (tok[0] >= 'a' && tok[0] <= 'z') {
    if (!parseSetGet(tok, t_s)) violation(t_s, "unknown command '" + tok + "'");
    return;
  }
  switch (tok[0]) {
    case 'P': {
      if (tok == "PM") return reply(std::to_string(program_index_) + "\r", t_s);
      if (tok.size() >= 3 && tok[1] == 'M') {
        bool neg = false;
        const auto n = parseSignedInt(tok, 2, &neg);
        if (!n || std::abs(*n) > 4) return violation(t_s, "bad program number in '" + tok + "'");
        program_index_ = static_cast<int>(std::abs(*n));
        if (neg) programs_[static_cast<std::size_t>(program_index_)] = Program{};
        return;
      }
      const auto x = parseSignedInt(tok, 1);
      if (!x) return violation(t_s, "bad pause '" + tok + "'");
      Instruction ins;
      ins.kind = Instruction::Pause;
      ins.value = *x;
      ins.text = tok;
      return store(ins, t_s);
    }
    case 'O': {
      if (tok == "O") return reply(std::to_string(overtravel_setting_) + "\r", t_s);
      const auto x = parseSignedInt(tok, 1);
      if (!x || *x < 0 || *x > 3) return violation(t_s, "bad over-travel setting '" + tok + "'");
      overtravel_setting_ = static_cast<int>(*x);
      return;
    }
    case 'B': {
      const auto x = parseSignedInt(tok, 1);
      if (!x || *x < 0 || *x > 255) return violation(t_s, "bad backlash setting '" + tok + "'");
      return;  // backlash compensation is accepted but not emulated (CathNav keeps it off)
    }
    case 'L':
    case 'J':
    case 'U': return violation(t_s, "loops, jumps and I/O waits are not emulated ('" + tok + "')");
    default:
      if (!parseMotion(tok, t_s) && !locked_) violation(t_s, "malformed command '" + tok + "'");
      return;
  }
}

bool VxmPair::checkMotor(int motor, double t_s) {
  if (motor >= 3 && !config_.slave_present) {
    // No slave on the VXM bus: error byte and a reset of the master.
    errorByte('B', t_s);
    softReset(t_s, true);
    return false;
  }
  return true;
}

bool VxmPair::parseMotion(const std::string& tok, double t_s) {
  const char kind = tok[0];
  std::size_t i = 1;
  bool flag_a = false;  // IA (absolute) or SA (full power)
  if ((kind == 'I' || kind == 'S') && i < tok.size() && tok[i] == 'A') {
    flag_a = true;
    ++i;
  }
  int motor = current_motor_;
  if (i + 1 < tok.size() && isDigit(tok[i]) && tok[i + 1] == 'M') {
    motor = tok[i] - '0';
    if (motor < 1 || motor > 4) return false;
    i += 2;
  }
  bool neg = false;
  const auto x = parseSignedInt(tok, i, &neg);
  if (!x) return false;
  if (!checkMotor(motor, t_s)) return true;  // handled: error byte and reset
  current_motor_ = motor;

  Instruction ins;
  ins.motor = motor;
  ins.text = tok;
  const std::int64_t v = *x;
  if (kind == 'I' && !flag_a) {
    if (v == 0) {
      ins.kind = neg ? Instruction::HomeMinus : Instruction::HomePlus;
    } else {
      if (std::abs(v) > 16777215) return false;
      ins.value = v;
    }
  } else if (kind == 'I') {
    if (v == 0 && neg) {
      ins.kind = Instruction::ZeroHere;
    } else {
      if (v < -8388608 || v > 8388607) return false;
      ins.kind = Instruction::Absolute;
      ins.value = v;
    }
  } else if (kind == 'S') {
    if (v < 1 || v > 6000) return false;
    ins.kind = Instruction::Speed;
    ins.value = v;
    ins.full_power = flag_a;
  } else if (kind == 'A') {
    if (v < 1 || v > 127) return false;
    ins.kind = Instruction::Accel;
    ins.value = v;
  } else {
    return false;
  }
  store(ins, t_s);
  return true;
}

bool VxmPair::parseSetGet(const std::string& tok, double t_s) {
  auto motorField = [&](std::size_t at) -> int {  // "<m>M" at position `at`
    if (at + 1 >= tok.size() || !isDigit(tok[at]) || tok[at + 1] != 'M') return 0;
    const int m = tok[at] - '0';
    return (m >= 1 && m <= 4) ? m : 0;
  };
  if (tok.compare(0, 3, "get") == 0) {
    if (tok == "getD0") return reply(config_.firmware_version + "\r", t_s), true;
    if (tok == "getD1") return reply(config_.firmware_date + "\r", t_s), true;
    if (tok == "getD2") return reply(std::string(config_.slave_present ? "4" : "2") + "\r", t_s), true;
    if (tok == "getDM") return reply(std::to_string(mode_register_) + "\r", t_s), true;
    if (tok.size() == 6) {
      const int m = motorField(4);
      if (m == 0) return false;
      if (!checkMotor(m, t_s)) return true;
      if (tok[3] == 'M') return reply(std::to_string(motorRef(m).motor_type) + "\r", t_s), true;
      if (tok[3] == 'L') return reply(std::to_string(motorRef(m).limit_mode) + "\r", t_s), true;
      return reply("2000\r", t_s), true;  // jog ranges: not emulated, default value
    }
    return false;
  }
  if (tok.compare(0, 3, "set") != 0) return false;
  if (tok == "setD0") {
    // Factory defaults: programs and setup erased; the unit reports it with error N.
    saved_programs_ = {};
    programs_ = {};
    saved_setup_ = {};
    for (int m = 1; m <= 4; ++m) {
      VxmUnit::Motor& motor = motorRef(m);
      motor.speed_sps = 2000;
      motor.accel = 2;
      motor.limit_mode = 0;
      motor.motor_type = 0;
    }
    errorByte('N', t_s);
    return true;
  }
  if (tok.compare(0, 4, "setB") == 0) {
    const auto x = parseSignedInt(tok, 4);
    const int baud = !x ? 0 : (*x == 9 ? 9600 : (*x == 19 ? 19200 : (*x == 38 ? 38400 : 0)));
    if (baud == 0) return false;
    setBaud(baud);  // the host must follow; the VXM has no acknowledgement for this
    return true;
  }
  if (tok.compare(0, 5, "setDM") == 0) {
    const auto x = parseSignedInt(tok, 5);
    if (!x || *x < 0 || *x > 255) return false;
    mode_register_ = static_cast<int>(*x);
    return true;
  }
  std::size_t at = 4;
  char what = tok.size() > 3 ? tok[3] : '\0';
  if (what == 'M' && tok.size() > 4 && tok[4] == 'A') at = 5;  // setMAmMx: jog power
  if (what != 'M' && what != 'L' && what != 'j' && what != 'J') return false;
  const int m = motorField(at);
  if (m == 0) return false;
  const auto x = parseSignedInt(tok, at + 2);
  if (!x) return false;
  if (!checkMotor(m, t_s)) return true;
  if (what == 'M') {
    if (*x < 0 || *x > 6) return false;
    motorRef(m).motor_type = static_cast<int>(*x);
  } else if (what == 'L') {
    if (*x < -2 || *x > 2) return false;
    motorRef(m).limit_mode = static_cast<int>(*x);
  }
  return true;  // jog ranges accepted, not emulated
}

void VxmPair::store(Instruction ins, double t_s) {
  Program& p = programs_[static_cast<std::size_t>(program_index_)];
  const int cost = static_cast<int>(ins.text.size()) + 1;
  if (p.bytes_used + cost > kProgramBytes) return errorByte('M', t_s);
  p.code.push_back(std::move(ins));
  p.bytes_used += cost;
}

void VxmPair::violation(double t_s, const std::string& what) {
  if (violations_.size() < kMaxViolationsKept) violations_.push_back({t_s, what});
  if (config_.policy == ViolationPolicy::LockUp) {
    locked_ = true;
    token_.clear();
  }
}

void VxmPair::reply(const std::string& text, double t_s) {
  if (locked_) return;
  transmitReply(text, t_s + config_.reply_latency_s);
}

void VxmPair::replyReady(double t_s) { reply(mode_ == Mode::GMode ? "^\r" : "^", t_s); }

void VxmPair::errorByte(char letter, double t_s) { reply(std::string(1, static_cast<char>(0xCB)) + letter, t_s); }

std::string VxmPair::positionLine(int motor, double t_s) const { return signed7(positionRegister(motor, t_s)) + "\r"; }

unsigned char VxmPair::limitByte(double t_s) const {
  unsigned bits = 0xFF;
  for (int m = 1; m <= 4; ++m) {
    const StageAxis* s = motorRef(m).stage;
    if (s == nullptr || !unitOf(m).present) continue;
    if (s->minusInputTripped(t_s)) bits &= ~(1u << (2 * (m - 1)));
    if (s->plusInputTripped(t_s)) bits &= ~(1u << (2 * (m - 1) + 1));
  }
  return static_cast<unsigned char>(bits);
}

// ---------------------------------------------------------------------------------------------
// Running programs

double VxmPair::nextInternalEvent_s() const {
  double t = wait_until_s_;
  for (const VxmUnit& u : units_) {
    if (u.move) t = std::min(t, u.move->profile.endTime_s());
  }
  return t;
}

void VxmPair::onInternalEvent(double t_s) {
  for (VxmUnit& u : units_) {
    if (u.move && u.move->profile.endTime_s() <= t_s) finishMove(u, t_s);
  }
  if (wait_until_s_ <= t_s) wait_until_s_ = kNever;
  if (running_ && !frozen_) step(t_s);
}

void VxmPair::run(double t_s) {
  capture_fifo_ = {};
  if (programs_[static_cast<std::size_t>(program_index_)].code.empty()) return replyReady(t_s);
  running_ = true;
  pc_ = 0;
  stop_after_moves_ = false;
  wait_until_s_ = kNever;
  step(t_s);
}

void VxmPair::step(double t_s) {
  const Program& p = programs_[static_cast<std::size_t>(program_index_)];
  while (running_ && !anyMoving() && wait_until_s_ == kNever) {
    if (stop_after_moves_ || pc_ >= p.code.size()) return endRun(t_s);
    const Instruction ins = p.code[pc_++];
    switch (ins.kind) {
      case Instruction::Speed:
        motorRef(ins.motor).speed_sps = static_cast<int>(ins.value);
        motorRef(ins.motor).full_power = ins.full_power;
        break;
      case Instruction::Accel: motorRef(ins.motor).accel = static_cast<int>(ins.value); break;
      case Instruction::ZeroHere: motorRef(ins.motor).register_steps = 0; break;
      case Instruction::Pause:
        if (ins.value > 0) wait_until_s_ = t_s + 0.1 * static_cast<double>(ins.value);
        if (ins.value < 0) wait_until_s_ = t_s + 1e-4 * static_cast<double>(-ins.value);
        break;
      case Instruction::GroupEnd: break;
      case Instruction::GroupBegin: {
        // Simultaneous only in the manual's form: a slave index first, then a master index.
        std::size_t end = pc_;
        while (end < p.code.size() && p.code[end].kind != Instruction::GroupEnd) ++end;
        std::vector<std::size_t> moves;
        for (std::size_t k = pc_; k < end; ++k) {
          const auto kd = p.code[k].kind;
          if (kd == Instruction::Index || kd == Instruction::Absolute || kd == Instruction::HomePlus ||
              kd == Instruction::HomeMinus) {
            moves.push_back(k);
          }
        }
        const bool together = end < p.code.size() && moves.size() == 2 && p.code[moves[0]].motor >= 3 &&
                              p.code[moves[1]].motor <= 2;
        if (!together) break;  // run the enclosed commands one after another
        for (std::size_t k = pc_; k < end; ++k) {
          const Instruction& in = p.code[k];
          if (in.kind == Instruction::Speed) {
            motorRef(in.motor).speed_sps = static_cast<int>(in.value);
            motorRef(in.motor).full_power = in.full_power;
          } else if (in.kind == Instruction::Accel) {
            motorRef(in.motor).accel = static_cast<int>(in.value);
          } else if (in.kind == Instruction::ZeroHere) {
            motorRef(in.motor).register_steps = 0;
          }
        }
        startMove(p.code[moves[0]], t_s);
        startMove(p.code[moves[1]], t_s);
        pc_ = end + 1;
        break;
      }
      case Instruction::Index:
      case Instruction::Absolute:
      case Instruction::HomePlus:
      case Instruction::HomeMinus: startMove(ins, t_s); break;
    }
  }
}

void VxmPair::startMove(const Instruction& ins, double t_s) {
  VxmUnit& unit = unitOf(ins.motor);
  const int mi = (ins.motor - 1) % 2;
  VxmUnit::Motor& m = unit.motors[static_cast<std::size_t>(mi)];
  int direction = 1;
  std::int64_t distance = 0;
  bool homing = false;
  switch (ins.kind) {
    case Instruction::Index:
      direction = ins.value < 0 ? -1 : 1;
      distance = std::abs(ins.value);
      break;
    case Instruction::Absolute: {
      const std::int64_t delta = ins.value - m.register_steps;
      direction = delta < 0 ? -1 : 1;
      distance = std::abs(delta);
      break;
    }
    case Instruction::HomePlus:
    case Instruction::HomeMinus:
      direction = ins.kind == Instruction::HomePlus ? 1 : -1;
      distance = kHomingGiveUpSteps;
      homing = true;
      break;
    default: return;
  }
  if (distance == 0) return;
  VxmUnit::Move mv{mi, MotionProfile::trapezoid(t_s, static_cast<double>(distance), m.speed_sps, m.accel), direction,
                   m.register_steps, homing, false};
  if (m.stage != nullptr) {
    m.stage->setMotion(t_s, mv.profile, direction);
    // Homing re-enables a limit input that setup disabled (MAN p.17).
    const bool input_enabled = homing || m.limit_mode == 0 || m.limit_mode == 1 || m.limit_mode == -1;
    if (input_enabled) {
      const double t_trip = m.stage->tripTime(t_s);
      if (t_trip < kNever) {
        mv.profile = mv.profile.stoppedAtDistance(mv.profile.distanceAt(t_trip));
        mv.hit_limit = true;
        m.stage->setMotion(t_s, mv.profile, direction);
      }
    }
  }
  unit.move = std::move(mv);
}

void VxmPair::finishMove(VxmUnit& unit, double t_s) {
  const VxmUnit::Move mv = *unit.move;
  unit.move.reset();
  VxmUnit::Motor& m = unit.motors[static_cast<std::size_t>(mv.motor_index)];
  const auto total = static_cast<std::int64_t>(std::llround(mv.profile.totalDistance()));
  m.register_steps = wrap24(mv.register_at_start + mv.direction * total);
  if (m.stage != nullptr) m.stage->clearMotion(t_s);
  if (!mv.hit_limit && mv.profile.decelerationStartDistance() < mv.profile.totalDistance()) {
    decel_start_register_ = wrap24(mv.register_at_start +
                                   mv.direction * static_cast<std::int64_t>(std::floor(mv.profile.decelerationStartDistance())));
  }
  if (mv.hit_limit) {
    if (overtravel_setting_ & 1) reply(mode_ == Mode::GMode ? "O\r" : "O", t_s);
    if ((overtravel_setting_ & 2) && !mv.homing) stop_after_moves_ = true;
  }
}

void VxmPair::endRun(double t_s) {
  if (t_s >= freeze_at_s_) {
    frozen_ = true;  // fault: the run never reports completion, the unit stays busy
    return;
  }
  running_ = false;
  stop_after_moves_ = false;
  wait_until_s_ = kNever;
  replyReady(t_s);
}

void VxmPair::stopAllMotion(double t_s) {
  for (VxmUnit& u : units_) {
    if (!u.move) continue;
    VxmUnit::Move& mv = *u.move;
    const double speed = mv.profile.speedAt(t_s);
    mv.profile = mv.profile.stoppedBefore(t_s);
    VxmUnit::Motor& m = u.motors[static_cast<std::size_t>(mv.motor_index)];
    if (m.stage != nullptr) {
      m.stage->setMotion(std::min(t_s, mv.profile.endTime_s()), mv.profile, mv.direction);
      m.stage->clearMotion(t_s);
      if (speed > 1000.0) {
        m.stage->slip(t_s, mv.direction * config_.kill_overshoot_steps_per_ksps * (speed - 1000.0) / 1000.0);
      }
    }
    mv.hit_limit = false;
    finishMove(u, t_s);
  }
}

void VxmPair::pressStopInput(double t_s) {
  if (locked_ || frozen_) return;
  errorByte('S', t_s);
  if (!running_) return;
  decelerate(t_s);
  stop_after_moves_ = true;
}

void VxmPair::kill(double t_s) {
  stopAllMotion(t_s);
  wait_until_s_ = kNever;
  stop_after_moves_ = false;
  if (frozen_) return;
  running_ = false;
  replyReady(t_s);
}

void VxmPair::decelerate(double t_s) {
  for (VxmUnit& u : units_) {
    if (!u.move) continue;
    VxmUnit::Move& mv = *u.move;
    const MotionProfile slowed = mv.profile.decelerated(t_s);
    if (slowed.totalDistance() >= mv.profile.totalDistance()) continue;  // already ramping down
    decel_start_register_ = u.registerAt(mv.motor_index, t_s);
    mv.profile = slowed;
    mv.hit_limit = false;
    VxmUnit::Motor& m = u.motors[static_cast<std::size_t>(mv.motor_index)];
    if (m.stage != nullptr) {
      m.stage->setMotion(t_s, mv.profile, mv.direction);
      const bool input_enabled = mv.homing || m.limit_mode == 0 || m.limit_mode == 1 || m.limit_mode == -1;
      const double t_trip = input_enabled ? m.stage->tripTime(t_s) : kNever;
      if (t_trip < kNever) {
        mv.profile = mv.profile.stoppedAtDistance(mv.profile.distanceAt(t_trip));
        mv.hit_limit = true;
        m.stage->setMotion(t_s, mv.profile, mv.direction);
      }
    }
  }
}

}  // namespace cathnav::sim
