#pragma once
// The navigation benchmark (`cathnav-cli bench navigation`, issue 4) and the in-vivo model
// validation (`cathnav-cli bench model`, §5.2), run in virtual time against the in-process
// plant and the byte-level VXM pair emulator.
//
// One VirtualCathLab composes: CathLabPlant (catheter, heart, anatomy, tracker errors) ←
// VxmPair (programs, one motor per unit, "( )" pairs, trapezoidal moves, 9600 Bd wire time)
// ← a host that turns MotionCommands into VXM programs and waits for '^' ← the Navigator.
// Figures are computed from the plant's truth (tip O6 against the target point; a landmark on
// the wall counts from its touch point) with the tracker's figures beside them.
#include <cstdint>
#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cathnav/config/app_config.hpp"
#include "cathnav/control/navigator.hpp"
#include "cathnav/devices/vxm_protocol.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/sim/plant.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "cathnav/sim/vxm_emulator.hpp"

namespace cathnav::app {

/// The one place the controller configuration becomes navigator parameters (both controllers
/// share the shell's keys; `cathnav` takes [controller.cathnav] for its own).
control::NavigatorParams navigatorParamsFrom(const config::AppConfig& cfg, control::ControllerKind kind);

/// Calibration vectors of the config file.
model::CalibrationVectors calibrationFrom(const config::AppConfig& cfg);

// ---------------------------------------------------------------------------------------------
// The virtual cath lab

class VirtualCathLab {
 public:
  VirtualCathLab(const config::AppConfig& cfg, const sim::PlantParams& plant, std::uint64_t seed);

  double now_s() const { return t_s_; }
  sim::CathLabPlant& plant() { return plant_; }
  const sim::CathLabPlant& plant() const { return plant_; }
  const sim::VxmPair& vxm() const { return vxm_; }

  /// Runs the VXM (bytes both ways) and the plant up to t_s; the plant is stepped every
  /// `fine_step_s` while a stage moves, so contact along the way is seen.
  void advanceTo(double t_s);
  /// One tracker frame taken now (the Aurora's noise, missing frames, flags).
  control::TrackerFrame frame();
  /// Robot state as a driver with encoders reports it.
  control::RobotState robotState() const;
  /// Hands a navigator output to the VXM pair. A Move becomes one program "C,…,R" (speeds, then
  /// the phases, two axes per phase in the "( )" form); Halt sends K or D.
  void send(const control::MotionCommand& cmd);
  bool busy() const { return busy_; }
  /// The bytes the last send() fed to the VXM pair ("" if it sent nothing): the session's
  /// motion_commands.program.
  const std::string& lastProgram() const { return last_program_; }

  /// Calibration vectors measured on the plant the way Alg 3.1–3.2 do it with a third coil:
  /// each sample is a noisy tracker reading of the coil and a noisy reading of the point, until
  /// the Student-t rule (ε_d) of the config is met.
  model::CalibrationVectors calibrate(const config::CalibrationConfig& rule);

  /// Worst wall push (plant's contact proxy) and the number of limit violations since reset.
  double maxWallPush_mm() const { return max_wall_push_mm_; }
  /// Fastest the robot moved the free tip since reset, over any kTipSpeedWindow_s while a stage
  /// moved: |free tip(q(t)) − free tip(q(t − w))| / w from the plant's own shape, both in one
  /// fixed physiological state (the plant's at t = 0), so that heartbeat and breathing drop out.
  /// Slips and the knob's dead-zone exit are shorter than the window and count at their mean
  /// speed over it.
  double maxRobotTipSpeed_mm_s() const { return max_robot_tip_speed_mm_s_; }
  /// Largest acceleration of the same free tip since reset: the second difference over two
  /// kTipSpeedWindow_s windows (idle samples included, so a ramp from rest counts).
  double maxRobotTipAccel_mm_s2() const { return max_robot_tip_accel_mm_s2_; }
  static constexpr double kTipSpeedWindow_s = 0.1;
  int limitViolations() const { return limit_violations_; }
  void resetTrialCounters();
  /// Counts a command the safety layer should never have let through.
  void countViolation() { ++limit_violations_; }

 private:
  void stepPlant(double t_s);
  void onReply(const std::string& bytes);

  config::AppConfig cfg_;
  sim::CathLabPlant plant_;
  sim::VxmPair vxm_;
  model::HandlePosition power_on_handle_;
  double t_s_ = 0.0;
  double fine_step_s_ = 0.005;
  bool busy_ = false;
  bool first_program_ = true;
  std::uint64_t running_id_ = 0;
  std::uint64_t completed_id_ = 0;
  devices::vxm::ReplyScanner scanner_;
  std::uint32_t frame_number_ = 0;
  std::string last_program_;
  double max_wall_push_mm_ = 0.0;
  int limit_violations_ = 0;
  double max_robot_tip_speed_mm_s_ = 0.0;
  double max_robot_tip_accel_mm_s2_ = 0.0;
  std::deque<std::pair<double, Eigen::Vector3d>> accel_tips_;  ///< free tips of the last two windows
  Eigen::Vector3d free_tip_ = Eigen::Vector3d::Zero();         ///< … for free_tip_joints_
  Eigen::Vector3d free_tip_joints_ = Eigen::Vector3d::Zero();
  bool free_tip_valid_ = false;
  std::deque<std::pair<double, Eigen::Vector3d>> recent_tips_;  ///< free tips of the last window while moving
};

// ---------------------------------------------------------------------------------------------
// Navigation benchmark

enum class BenchProtocol { Thesis, Random };

struct NavBenchOptions {
  BenchProtocol protocol = BenchProtocol::Thesis;
  int trials = 0;                     ///< 0: protocol default (thesis 5 per landmark, random 100)
  std::uint64_t seed = 1;
  std::vector<control::ControllerKind> controllers{control::ControllerKind::Baseline, control::ControllerKind::CathNav};
  double trial_timeout_s = 90.0;      ///< a task not arrived by then ends as "timeout"
  double preroll_s = 3.0;             ///< tracking before the first task (period, filters)
  bool calibrate_on_plant = true;     ///< else the config's calibration vectors
  double success_threshold_mm = 2.0;  ///< the tip radius, the thesis's clinical threshold
  /// When set, one line per command and per state change (for `--trace`).
  std::function<void(const std::string&)> trace;
};

struct NavTrial {
  control::ControllerKind controller = control::ControllerKind::CathNav;
  int index = 0;
  std::string target;                 ///< landmark or random-target name
  bool on_wall = false;
  std::string outcome;                ///< arrived | stalled | timeout | fault
  bool success = false;               ///< truth: heart-cycle distance ≤ threshold for a full cycle
  bool success_tracker = false;       ///< the same from the tracker's readings
  double initial_distance_mm = 0.0;   ///< truth, heart-cycle filtered
  double final_distance_mm = 0.0;
  double initial_distance_tracker_mm = 0.0;  ///< tracker: tip to the reference coil
  double final_distance_tracker_mm = 0.0;
  /// The final distance split (truth, last heart period, v(t) = O6(t) − target point(t)):
  /// |mean v|, the static offset a controller can correct, and mean |v − mean v|, the relative
  /// heart and breathing motion of tip and target that remains with the mean exactly on target.
  /// final distance ≤ offset + motion floor.
  double final_offset_mm = 0.0;
  double motion_floor_mm = 0.0;
  /// What removing the motion floor would ask of the robot: the peak speed and acceleration of
  /// the tip motion −(v(t) − mean v) that would keep v at its mean over one heart period from
  /// arrival, with the shaft held at the true joints it arrived with (the physiology alone; the
  /// plant's truth, central differences at the frame rate). NaN when the trial did not arrive.
  double follow_speed_mm_s = kNaN;
  double follow_accel_mm_s2 = kNaN;
  double duration_s = 0.0;            ///< from the command to arrival (or the end of the task)
  double lower_bound_s = 0.0;         ///< slowest axis at full speed to the true joint solution
  double max_wall_push_mm = 0.0;
  /// The wall push over the heart cycle held after arrival, least and most (0 while the tip is
  /// off the wall; NaN when the task did not arrive): how much the beat itself swings the
  /// contact, so max − min is the least max push that keeps the tip on the wall all beat.
  double held_push_min_mm = kNaN;
  double held_push_max_mm = kNaN;
  /// The most wall push from the command until the last move before arrival ended (the whole
  /// trial when it did not arrive): a trial max above it was reached at the final pose, in the
  /// look that judged arrival or while holding.
  double push_until_last_move_mm = kNaN;
  double max_robot_tip_speed_mm_s = 0.0;  ///< VirtualCathLab::maxRobotTipSpeed_mm_s
  double max_robot_tip_accel_mm_s2 = 0.0;  ///< VirtualCathLab::maxRobotTipAccel_mm_s2
  int limit_violations = 0;
  int moves = 0;
  /// The translation map (2.26) the navigator used at the trial's end: the config's until the
  /// travel identifier has enough looks, then its estimate.
  double travel_slope = kNaN;
  double travel_backlash_mm = kNaN;
};

/// Peak speed and acceleration of a vector signal sampled every dt_s (central differences;
/// fewer than three samples give NaN). The bench applies it to v(t) − mean v over a heart period.
struct PeakRates {
  double speed = 0.0;
  double accel = 0.0;
};
PeakRates peakRates(const std::vector<Eigen::Vector3d>& samples, double dt_s);

struct Figures {
  double mean = 0.0;
  double sd = 0.0;
  double median = 0.0;
  double p95 = 0.0;
};
Figures figuresOf(const std::vector<double>& values);

struct LandmarkRow {  ///< one line of Table 5.3
  std::string landmark;
  int trials = 0;
  int successes = 0;
  Figures initial_distance_mm, final_distance_mm, duration_s;
  Figures final_distance_tracker_mm;
};

struct NavControllerSummary {
  control::ControllerKind controller = control::ControllerKind::CathNav;
  int trials = 0;
  int successes = 0;
  int successes_tracker = 0;
  Figures final_distance_mm, duration_s, initial_distance_mm;
  Figures final_distance_tracker_mm, initial_distance_tracker_mm;
  Figures final_offset_mm, motion_floor_mm;  ///< see NavTrial
  /// NavTrial::follow_speed_mm_s / follow_accel_mm_s2 over the trials whose target is not on the
  /// wall (on the wall the tissue carries the tip); interior_trials = 0 leaves them zero.
  int interior_trials = 0;
  Figures follow_speed_mm_s, follow_accel_mm_s2;
  int limit_violations = 0;
  double max_wall_push_mm = 0.0;
  int wall_trials = 0;                 ///< trials whose target lies on the wall
  int wall_trials_over_2mm = 0;        ///< … of which pushed more than 2 mm (the target's limit)
  double wall_push_median_mm = 0.0;    ///< median of those trials' max push
  double max_robot_tip_speed_mm_s = 0.0;
  double max_robot_tip_accel_mm_s2 = 0.0;
  double duration_over_bound_median = 0.0;
  std::vector<LandmarkRow> landmarks;  ///< thesis protocol: per landmark
};

struct NavBenchReport {
  BenchProtocol protocol = BenchProtocol::Thesis;
  std::uint64_t seed = 1;
  std::string plant_name;
  std::vector<NavTrial> trials;
  std::vector<NavControllerSummary> summaries;
  double duration_over_bound_median = 0.0;  ///< of `cathnav` (NaN when it did not run)
  double virtual_time_s = 0.0;
  double max_tip_speed_mm_s = 0.0;          ///< the configured tip-speed limit the navigators enforce
};

/// Runs both controllers on the same seeds (each controller gets its own lab with the same
/// plant seed). `on_trial` is called after every trial (progress lines).
NavBenchReport runNavigationBenchmark(const NavBenchOptions& options, const config::AppConfig& cfg,
                                      const sim::PlantParams& plant,
                                      const std::function<void(const NavTrial&)>& on_trial = {});

// ---------------------------------------------------------------------------------------------
// Model validation (§5.2)

struct ModelErrorTable {  ///< one row of Table 5.1 / 5.2
  std::string experiment;
  int samples = 0;
  Eigen::Vector3d mean_mm = Eigen::Vector3d::Zero();  ///< μ of x, y, z errors (O1 frame)
  Eigen::Vector3d sd_mm = Eigen::Vector3d::Zero();
  double mean_euclidean_mm = 0.0;
  double sd_euclidean_mm = 0.0;
};

struct ModelBenchOptions {
  std::uint64_t seed = 1;
  int cycles = 20;
  bool calibrate_on_plant = true;
};

struct ModelBenchReport {
  std::uint64_t seed = 1;
  std::string plant_name;
  ModelErrorTable deflection;  ///< knob 0→40°→0 in 1° steps
  ModelErrorTable combined;    ///< knob 0→36°→0 in 1° steps with twist 0→360°→0 in 10° steps
  double virtual_time_s = 0.0;
};

ModelBenchReport runModelValidationBenchmark(const ModelBenchOptions& options, const config::AppConfig& cfg,
                                             const sim::PlantParams& plant);

}  // namespace cathnav::app
