#pragma once
// Velmex VXM master/slave pair emulator (vxm-encoder-input.md §1 is the specification).
//
// One RS-232 line reaches the master; motors 1 and 2 are the master's, motors 3 and 4 the
// slave's, reached over the VXM bus. The emulator reproduces:
//  * modes: power-up Local/Jog; F (on-line, no echo), E (echo), G (CR after ^ O and V's R), Q, res;
//  * the program model: valued commands are STORED in the selected program (5 × 256 bytes), R
//    runs it, C clears it, PMx / PM-x select (and clear), current-motor shorthand, lst, M, PM;
//  * motion: ImMx, ImM-x, IAmMx, IAmM-0 (zero here), ImM0 / ImM-0 (run to the + / − switch),
//    SmMx / SAmMx, AmMx, Px, and `(slave index, master index,)` to run one motor of each unit
//    together; trapezoidal profiles per AN106 (MotionProfile);
//  * queries: V (R/B; J in Local), X Y (live while moving), Z T (only stationary), ?, ~, $, #, *,
//    x y (capture FIFO filled by !), getD0/1/2/M, getMmM, getLmM;
//  * outputs: `^` at the end of a run (after K and rsm too), `O` on a limit with O1/O3, error
//    bytes 0xCB + letter (B = no slave, M = program memory full, N = factory reset);
//  * K (stop at once, `^`), D (ramp down, then the program goes on), limit switches that stop an
//    index (O2/O3 also stop the program), homing moves that re-enable disabled limit inputs.
// Programs run one at a time and one motor per unit at a time. While a program runs only V, X,
// Y, D, K and ! are defined; anything else is a protocol violation: recorded, ignored, and with
// ViolationPolicy::LockUp it freezes the unit like the manual's RS-232 overrun (power cycle).
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "cathnav/model/robot.hpp"
#include "cathnav/sim/serial_device.hpp"
#include "cathnav/sim/stage_axis.hpp"
#include "cathnav/sim/stage_motion_source.hpp"
#include "cathnav/sim/vxm_motion.hpp"

namespace cathnav::sim {

/// Setup values of one motor as stored in the VXM's non-volatile memory.
struct VxmMotorSetup {
  int speed_sps = 2000;   ///< S default
  int accel = 2;          ///< A default
  int limit_mode = 0;     ///< setLmM: 0 auto N/C, 1 N/C, 2 disabled N/C, −1 N/O, −2 disabled N/O
  int motor_type = 0;     ///< setMmM, 0…6 (stored and reported, no effect on motion)
};

enum class ViolationPolicy {
  Record,  ///< ignore the offending command and remember it
  LockUp,  ///< additionally stop answering until powerCycle(), like the overrun lock-up
};

struct VxmViolation {
  double t_s = 0.0;
  std::string what;
};

struct VxmConfig {
  bool slave_present = true;
  int baud = 9600;                        ///< 9600, 19200 or 38400 (setB9/19/38)
  std::array<VxmMotorSetup, 4> motors{};  ///< motors 1…4
  double reply_latency_s = 0.0;           ///< from the query's last byte to the first answer byte
  /// Kill above 1000 sps overshoots (MAN p.23): extra carriage steps per 1000 sps over 1000.
  double kill_overshoot_steps_per_ksps = 2.0;
  ViolationPolicy policy = ViolationPolicy::Record;
  std::string firmware_version = "1.26";
  std::string firmware_date = "12-29-04";

  /// The thesis robot: rotary stages' zero-reference switches are on limit inputs configured
  /// as disabled N/O (−2) so ordinary indexes ignore them; the linear stage's limits are on.
  static VxmConfig forRobot(const model::RobotParams& robot);
};

/// One VXM box: two motors, their position registers and setup, and the one motion it can run.
class VxmUnit {
 public:
  struct Motor {
    std::int64_t register_steps = 0;  ///< signed 24-bit position register
    int speed_sps = 2000;
    bool full_power = false;  ///< SA rather than S
    int accel = 2;
    int limit_mode = 0;
    int motor_type = 0;
    StageAxis* stage = nullptr;  ///< the stage on this motor, if any
  };
  struct Move {
    int motor_index = 0;  ///< 0 or 1 within the unit
    MotionProfile profile;
    int direction = 1;
    std::int64_t register_at_start = 0;
    bool homing = false;
    bool hit_limit = false;
  };

  bool present = true;
  std::array<Motor, 2> motors{};
  std::optional<Move> move;  ///< a VXM moves one of its motors at a time

  bool moving() const { return move.has_value(); }
  /// Register value at t_s (live during a move: whole steps issued so far).
  std::int64_t registerAt(int motor_index, double t_s) const;
};

class VxmPair final : public SerialDeviceBase, public StageMotionSource {
 public:
  /// `robot` maps axes to motors (AxisParams::vxm_motor); `stages` are the physical stages,
  /// indexed by model::Axis. The pair is powered at power_on_s in Local mode.
  VxmPair(const VxmConfig& config, const model::RobotParams& robot, const std::array<StageGeometry, 3>& stages,
          double power_on_s = 0.0);
  VxmPair(const VxmPair&) = delete;  // motors point at the pair's own stages
  VxmPair& operator=(const VxmPair&) = delete;

  /// Switch-off/on: Local mode, registers 0, programs and setup as last saved by rsm.
  void powerCycle(double t_s);
  /// Applies the VXM line faults, the freeze time and the stage faults of a plan.
  void setFaults(const FaultPlan& plan);
  /// The Stop input (the front-panel Stop button, or I/O input 4 wired to an e-stop) goes
  /// active, with the factory setI7 (Stop input enabled, decelerate to stop): the unit sends
  /// 0xCB 'S' to the host (MAN appendix C, firmware ≥ 1.21), every moving motor ramps down, and a
  /// running program ends after the ramp ('^', this emulator's reading: the manual does not say).
  void pressStopInput(double t_s);

  // StageMotionSource
  model::HandlePosition actualHandlePosition(double t_s) const override;
  double actualMotorSteps(model::Axis axis, double t_s) const override;

  const StageAxis& stage(model::Axis axis) const { return stages_[static_cast<std::size_t>(axis)]; }
  StageAxis& stage(model::Axis axis) { return stages_[static_cast<std::size_t>(axis)]; }
  /// Position register of motor 1…4 at t_s.
  std::int64_t positionRegister(int motor, double t_s) const;
  bool running() const { return running_; }
  bool onLine() const { return mode_ != Mode::Local; }
  bool lockedUp() const { return locked_; }
  int selectedProgram() const { return program_index_; }
  const std::vector<VxmViolation>& violations() const { return violations_; }

 protected:
  void onByte(char c, double t_s) override;
  double nextInternalEvent_s() const override;
  void onInternalEvent(double t_s) override;

 private:
  enum class Mode { Local, OnLine, Echo, GMode };
  struct Instruction {
    enum Kind { Index, Absolute, HomePlus, HomeMinus, ZeroHere, Speed, Accel, Pause, GroupBegin, GroupEnd };
    Kind kind = Index;
    int motor = 1;  // 1…4
    std::int64_t value = 0;
    bool full_power = false;
    std::string text;  // as listed by lst
  };
  struct Program {
    std::vector<Instruction> code;
    int bytes_used = 0;
  };

  // Byte handling.
  void handleChar(char c, double t_s);
  void immediate(char c, double t_s);
  void completeToken(double t_s);
  bool tokenSelfCompletes() const;
  void violation(double t_s, const std::string& what);
  void reply(const std::string& text, double t_s);  // one reply (line or single byte)
  void replyReady(double t_s);                      // `^` (+CR in G mode)
  void errorByte(char letter, double t_s);
  bool checkMotor(int motor, double t_s);  // false (and error B + reset) if motor 3/4 without slave

  // Program storage and token parsing.
  void store(Instruction ins, double t_s);
  bool parseMotion(const std::string& tok, double t_s);
  bool parseSetGet(const std::string& tok, double t_s);

  // Execution.
  void run(double t_s);
  void step(double t_s);
  void startMove(const Instruction& ins, double t_s);
  void finishMove(VxmUnit& unit, double t_s);
  void endRun(double t_s);
  void kill(double t_s);
  void decelerate(double t_s);
  void stopAllMotion(double t_s);
  void softReset(double t_s, bool keep_baud);

  VxmUnit& unitOf(int motor) { return units_[motor <= 2 ? 0 : 1]; }
  const VxmUnit& unitOf(int motor) const { return units_[motor <= 2 ? 0 : 1]; }
  VxmUnit::Motor& motorRef(int motor) { return unitOf(motor).motors[static_cast<std::size_t>((motor - 1) % 2)]; }
  const VxmUnit::Motor& motorRef(int motor) const {
    return unitOf(motor).motors[static_cast<std::size_t>((motor - 1) % 2)];
  }
  std::string positionLine(int motor, double t_s) const;
  bool anyMoving() const { return units_[0].moving() || units_[1].moving(); }
  unsigned char limitByte(double t_s) const;

  VxmConfig config_;
  model::RobotParams robot_;
  std::array<StageAxis, 3> stages_;
  std::array<VxmUnit, 2> units_{};

  Mode mode_ = Mode::Local;
  std::string token_;
  int current_motor_ = 1;
  std::array<Program, 5> programs_{};
  std::array<Program, 5> saved_programs_{};
  std::array<VxmMotorSetup, 4> saved_setup_{};
  int saved_baud_ = 9600;
  int mode_register_ = 1;  // setDM / getDM
  int program_index_ = 0;
  int overtravel_setting_ = 0;  // O0…O3
  std::int64_t decel_start_register_ = 0;
  std::array<std::vector<std::int64_t>, 2> capture_fifo_{};  // motors 1, 2

  bool running_ = false;
  std::size_t pc_ = 0;
  double wait_until_s_ = kNever;  // a P pause in progress
  bool stop_after_moves_ = false; // O2/O3 limit: end the run once the motion is done
  double freeze_at_s_ = kNever;
  bool frozen_ = false;
  bool locked_ = false;
  std::vector<VxmViolation> violations_;
};

}  // namespace cathnav::sim
