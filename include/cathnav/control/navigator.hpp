#pragma once
// The navigator: one object per catheter that turns tracker frames, robot states and operator
// inputs into MotionCommands, once per control cycle (architecture: ControlThread's core).
//
//   Navigator nav(params, catheter, robot, calibration);
//   nav.setMode(NavMode::Automatic);
//   nav.setAutomaticGoal({TargetSource::ReferenceSensor, {}, /*on_tissue=*/true});
//   every frame:  MotionCommand c = nav.step(frame, robot_state, t);   // c goes to the VXM pair
//
// Everything the navigator does is decided inside step(): operator calls only record a request.
// STOP is honoured at the next step() in every state (Halt/Kill). A mode change during a move
// decelerates the move and starts the new mode from the state the robot actually reached.
// Every Move passes the safety clamp (nav_safety.hpp) last.
//
// Two controllers share this shell (the state machine, modes, STOP, Undo, safety, stall
// handling); they differ in how automatic navigation chooses its moves:
//   Baseline — the thesis (Alg 3.4): straight line in step_mm steps, one (2.18) step with K_T per
//     outer iteration, joint-space P loop with K_J on (3.3)/(3.4)/(3.6) until ε_q, constant
//     K_handle gains, the axes one after another, the moving average of §5.1.
//   CathNav — look-and-move on heart-cycle means: estimate q_a (warm-started (3.9)), solve the
//     model IK to the next set point of the path, actuate through the identified maps with
//     backlash compensation, two axes at once on different VXM units, the mirror/turn
//     configuration that needs the least time, a contact-aware final approach for targets on
//     tissue, bounded stall recovery.
#include <array>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "cathnav/common/numbers.hpp"
#include "cathnav/control/actuation.hpp"
#include "cathnav/control/cascaded_controller.hpp"
#include "cathnav/control/dls.hpp"
#include "cathnav/control/estimation.hpp"
#include "cathnav/control/filters.hpp"
#include "cathnav/control/identification.hpp"
#include "cathnav/control/nav_modes.hpp"
#include "cathnav/control/nav_observer.hpp"
#include "cathnav/control/nav_safety.hpp"
#include "cathnav/control/nav_stall.hpp"
#include "cathnav/control/nav_state_machine.hpp"
#include "cathnav/control/nav_types.hpp"
#include "cathnav/control/nav_undo.hpp"
#include "cathnav/control/planner.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/model/robot.hpp"

namespace cathnav::control {

enum class ControllerKind { Baseline, CathNav };
const char* controllerKindName(ControllerKind k);

/// Everything the navigator needs, filled from config::ControllerConfig by the application
/// (app/nav_bench.hpp: navigatorParamsFrom). No numeric defaults that matter live here.
struct NavigatorParams {
  ControllerKind kind = ControllerKind::CathNav;

  CascadedGains gains;                 ///< K_T, K_J, K_I, DLS (2.19)
  double epsilon_p_mm = kUnset;        ///< ε_p of Alg 3.4
  double epsilon_q = kUnset;           ///< ε_q of Alg 3.4 (rad for θ2, θ3; mm for d1)
  int max_inner_iterations = kUnsetInt;///< Alg 3.4's joint loop is capped (noise never meets ε_q)
  double step_mm = kUnset;             ///< thesis planner step
  double max_tip_speed_mm_s = kUnset;
  double workspace_radius_mm = kUnset;

  double frame_rate_hz = kUnset;       ///< tracker rate
  int filter_window = kUnsetInt;       ///< moving average of §5.1 (baseline)
  double heart_rate_bpm = kUnset;      ///< prior for the heart period until it is measured

  GridSearchParams grid;               ///< (3.8)
  LocalRefineParams refine;            ///< (3.9)
  IkOptions ik;                        ///< model IK (cathnav's task-space solve)

  ActuationParams actuation;           ///< nominal handle maps (initial guess for identification)
  bool identify_online = false;        ///< feed the RLS identifiers and use their estimates
  /// Identify the knob's k3 for the play model while navigating (KnobPlayIdentifier); needs
  /// actuation.knob.hysteresis = Play.
  bool identify_knob_play = false;
  /// With identify_knob_play: the knob dead zone θ0 is searched too, within ± this of the
  /// nominal one in 1° steps (0: θ0 is taken as known). Catheters of one model differ by a few
  /// degrees, and a map whose θ0 is 5° off misplaces every small bend by 15° of deflection.
  double knob_dead_zone_search_deg = 0.0;
  /// Identify the bending section's length L from the chord |O1O4| while navigating
  /// (BendingLengthIdentifier; cathnav).
  bool identify_bending_length = false;
  /// Identify the translation map's slope k1 and reversal backlash B1 of (2.26) while
  /// navigating (LinearPlayHypotheses on d1 seen against the reference coil; cathnav).
  bool identify_travel = false;
  IdentificationParams identification;

  StallParams stall;
  double stall_backoff_mm = kUnset;    ///< recovery: tip pulled back toward O1 by this much

  // CathNav approach.
  double arrival_tolerance_mm = kUnset;   ///< heart-cycle mean distance that counts as arrived
  double hold_tolerance_mm = kUnset;      ///< holding: drift beyond this re-engages navigation
  double reference_standoff_mm = kUnset;  ///< on-tissue targets: stop this far short of the coil
  double precontact_mm = kUnset;          ///< on-tissue targets: first line up this far in front
  double stage_tolerance_mm = kUnset;     ///< … to within this, before the final approach
  double contact_tolerance_mm = kUnset;   ///< on tissue: a tip that stops this close has arrived
  /// On tissue, touching by the beat (`touch_by_band`): the tip is kept precontact_mm clear of
  /// the wall over the whole beat while it lines up, then moved in until the lowest point of its
  /// beat reaches the touch level plus touch_margin_mm; a band of its motion against the coil
  /// narrower than touch_band_mm at the touch level means it stays on the wall all beat.
  bool touch_by_band = false;
  double touch_band_mm = 0.7;
  double touch_margin_mm = 0.3;
  double touch_push_cap_mm = 1.7;         ///< … but the highest point of the beat no farther past it than this
  double touch_lift_mm = 0.5;
  double touch_side_tolerance_mm = 1.6;   ///< touching this close sideways has arrived (contact_tolerance_mm after max_fine_moves)             ///< sliding on the wall: lifted off it this much
  double coarse_zone_mm = kUnset;         ///< beyond this distance a short settle window is enough
  double coarse_settle_s = kUnset;        ///< that short window
  double fine_task_gain = kUnset;         ///< K_T of the corrections inside the coarse zone, (0, 1]
  int max_fine_moves = kUnsetInt;         ///< after this many fine corrections the contact tolerance applies
  double max_move_mm = kUnset;            ///< longest tip displacement one move may plan
  /// Below this estimated deflection the tip position cannot tell the bending plane (θ2): the
  /// estimate then carries θ2 forward by the twist map's change instead of fitting it to noise.
  double straight_shaft_deg = kUnset;

  // Tracker health.
  double stale_after_s = kUnset;          ///< no usable frame for this long: motion halts
  double tracker_fault_after_s = kUnset;  ///< … and after this long: Fault
  double max_rms_error = kUnset;          ///< frames above this RMS are not used
  double move_timeout_s = kUnset;         ///< a Move not completed this long after it should have: Fault

  AssistedParams assisted;
  double jog_chunk_s = kUnset;            ///< one jog program moves this long at the jog speed
};
/// Throws std::invalid_argument naming the first field that is unset or out of range.
void validate(const NavigatorParams& params);

enum class NavTask { None, SetPoint, Jog, Assisted, Automatic, Undo };
const char* navTaskName(NavTask t);

/// A snapshot for the UI, the recorder and the benchmark.
/// A wall target's contact as the last full look's band shows it (NavStatus::contact_band_*).
enum class WallContact {
  Unknown,   ///< no band measured (no wall target, or no full look yet)
  Clear,     ///< the tip stays in front of the wall over the whole beat
  TopOfBeat, ///< on the wall for the top part of the beat only
  AllBeat,   ///< on the wall the whole beat, or lifting off it by less than touch_band_mm
};
const char* wallContactName(WallContact c);

struct NavStatus {
  NavState state = NavState::Idle;
  NavMode mode = NavMode::Motorized;
  NavTask task = NavTask::None;
  bool estimate_valid = false;
  model::ShaftJoints q_a;                       ///< last estimate (F frame)
  double estimate_residual_mm = 0.0;
  Eigen::Vector3d tip_F = Eigen::Vector3d::Zero();     ///< last settled tip mean
  Eigen::Vector3d goal_F = Eigen::Vector3d::Zero();    ///< current goal (after standoff)
  double distance_mm = 0.0;                     ///< last settled |goal − tip|
  double heart_period_s = 0.0;
  std::uint64_t moves_issued = 0;
  std::uint64_t moves_clamped = 0;              ///< Moves the safety clamp had to change
  int stall_recoveries = 0;
  double reached_at_s = -1.0;                   ///< when the current goal was reached (−1: not)
  TipSensitivity sensitivity{0, 0, 0};          ///< used for the last Move's tip-speed bound
  /// δq_d of the last Move of a model-based task (automatic, assisted): the desired joint
  /// displacement [d1 mm, θ2 rad, θ3 rad] it was planned for (fig 3.9's right-hand graphs); zero
  /// for handle-space tasks (set point, jog, undo).
  Eigen::Vector3d delta_q_d = Eigen::Vector3d::Zero();
  /// On a wall target, the last full look's band of the tip's motion against the reference coil
  /// along the approach normal (ShaftObserver::relativeBand), and where on that axis the tip
  /// touches (the goal): a band that reaches the touch level only at its top means the tip
  /// touched for part of the beat; NaN when not measured.
  double contact_band_low_mm = kNaN;
  double contact_band_high_mm = kNaN;
  double contact_level_mm = kNaN;
  WallContact wall_contact = WallContact::Unknown;
  double wall_clearance_mm = kNaN;  ///< Clear: how far the beat's top stays short of the touch level
  /// What the handle maps and the model use now: the configured values until the identifiers
  /// (KnobPlayIdentifier, BendingLengthIdentifier, LinearPlayHypotheses for the travel) have
  /// enough looks, then theirs.
  double knob_dead_zone_deg = kNaN;
  double knob_k3 = kNaN;
  double knob_gap_deg = kNaN;                   ///< the play band at zero bend (min_backlash_deg)
  double bending_length_mm = kNaN;
  int knob_look_pairs = 0;                      ///< look pairs the knob identifier has charged
  std::size_t length_looks = 0;                 ///< looks the bending-length identifier holds
  double travel_slope = kNaN;                   ///< k1 of (2.26) in use
  double travel_backlash_mm = kNaN;             ///< B1 of (2.26) in use, handle mm
  int travel_look_pairs = 0;                    ///< look pairs the travel identifier has charged
  std::string message;                          ///< last notable event, for the operator
};

class Navigator {
 public:
  Navigator(const NavigatorParams& params, const model::CatheterParams& catheter, const model::RobotParams& robot,
            const model::CalibrationVectors& calibration);

  // ---- operator requests (take effect at the next step) -------------------------------------
  void setMode(NavMode mode);
  NavMode mode() const { return mode_; }
  /// Automatic mode only (ignored otherwise, with a message).
  void setAutomaticGoal(const AutomaticGoal& goal);
  /// Motorized mode only: an absolute set point.
  void setMotorizedGoal(const MotorizedGoal& goal);
  /// Motorized mode only: velocity 0 ends the jog.
  void setJog(const JogInput& jog);
  /// Assisted mode: the latest 3D-input reading (a zero direction holds the tip).
  void setAssistedInput(const AssistedInput& input);
  /// STOP: the next step halts the robot (Kill) and the state becomes Stopped.
  void stop();
  /// Acknowledges Fault, Stalled or Stopped (→ Idle).
  void acknowledge();
  /// Ends the current task (Holding or Navigating → Idle) without a halt.
  void finish();
  /// Marks the robot's current position as the start pose of Undo (§3.5.5).
  void markUndoStart();
  /// Starts returning along the reverse of every manipulation since the mark (any mode).
  void startUndo();
  bool undoAvailable() const { return journal_.marked() && journal_.size() > 0; }

  /// One control cycle at now_s.
  MotionCommand step(const TrackerFrame& frame, const RobotState& robot, double now_s);

  const NavStatus& status() const { return status_; }
  NavState state() const { return sm_.state(); }
  const NavigatorParams& params() const { return params_; }
  const SafetyLimits& limits() const { return limits_; }
  const ShaftObserver& observer() const { return observer_; }
  const UndoJournal& journal() const { return journal_; }
  const HandleActuation& actuationMaps() const { return maps_; }
  /// The catheter model in use (its L identified while navigating when identify_bending_length).
  const model::CatheterParams& catheterModel() const { return catheter_; }

 private:
  // Shell.
  MotionCommand finalize(MotionCommand cmd, double now_s);
  void onRobot(const RobotState& robot, double now_s);
  void engage(NavTask task, double now_s);
  void enterFault(const std::string& why);
  bool taskNeedsEstimate() const { return task_ == NavTask::Automatic || task_ == NavTask::Assisted; }
  bool outstanding() const { return last_issued_id_ > last_completed_id_; }
  /// scheduleAxes with a dead band of one motor step per axis.
  std::array<int, 3> axisPhases(const model::HandlePosition& from, const model::HandlePosition& to,
                                AxisScheduling scheduling, const std::array<model::Axis, 3>& order) const;
  /// The move from `from` to `to` in `phase`, or the same move with the knob in the other phase
  /// of a two-phase move if that ends sooner under the tip-speed bound status_.sensitivity.
  /// The handle maps (and the knob-play candidates) advanced to a position the robot reached.
  void advanceMaps(const model::HandlePosition& reached);
  MotionCommand quickestMove(const model::HandlePosition& from, const model::HandlePosition& to,
                             const std::array<int, 3>& phase) const;
  MotionCommand handleSpaceMove(const model::HandlePosition& target, const std::array<int, 3>& phase,
                                const std::array<double, 3>& speed) const;
  std::array<double, 3> syncedSpeeds(const model::HandlePosition& from, const model::HandlePosition& to,
                                     const std::array<int, 3>& phase) const;
  /// `handle_path`: the handle positions the move starts and ends at (or empty); the
  /// configurations the maps give there are sampled beside `qs`.
  TipSensitivity sensitivityAt(const std::vector<model::ShaftJoints>& qs,
                               const std::vector<model::HandlePosition>& handle_path) const;
  /// Start of the frames that describe the current situation (see the definition).
  double observationStart(double now_s, double heart_period_s) const;
  TipSensitivity conservativeSensitivity() const;
  /// Travel, twist and knob slopes for the tip-speed bound (see the definition).
  std::array<double, 3> boundingSlopes() const;

  // Tasks.
  bool initialize(double now_s);
  MotionCommand stepSetPoint(double now_s);
  MotionCommand stepJog(double now_s);
  MotionCommand stepUndo(double now_s);
  MotionCommand stepAssisted(double now_s);
  MotionCommand stepBaseline(double now_s);
  MotionCommand stepCathNav(double now_s);
  void holdAutomatic(double now_s);

  // Helpers of the automatic controllers.
  /// The median of the heart periods measured over the last seconds (measureHeartPeriod), or
  /// the configured rate's when none was.
  double heartPeriod(double now_s) const;
  /// One search of the tracker history for the heart period; a found one joins the recent ones.
  void measureHeartPeriod(double now_s);
  bool targetMean(const WindowMean& m, Eigen::Vector3d& target_F) const;
  /// The time `cmd` needs from `from` at its programmed speeds (phases in sequence).
  double expectedDuration(const MotionCommand& cmd, const model::HandlePosition& from) const;
  Eigen::Vector3d goalFrom(const Eigen::Vector3d& tip_F, const Eigen::Vector3d& target_F) const;
  /// (3.8)/(3.9) on the tip position; `tip_axis_F` (the tip coil's axis, O4→O6 in F; zero when
  /// not known) decides small bends.
  std::optional<model::ShaftJoints> estimateJoints(const Eigen::Vector3d& tip_F, bool force_global,
                                                   const Eigen::Vector3d& tip_axis_F = Eigen::Vector3d::Zero());
  model::ShaftJoints onMapBranch(model::ShaftJoints q) const;
  void identify(const model::ShaftJoints& q_measured);
  void identifyTravel(const WindowMean& look);
  void reportIdentified();  ///< the maps' and model's current parameters into status_
  MotionCommand cathnavMove(const model::ShaftJoints& q_a, const Eigen::Vector3d& tip_F, const Eigen::Vector3d& p_d_F,
                            double now_s);
  MotionCommand recoveryMove(double now_s);
  MotionCommand probeMove();

  NavigatorParams params_;
  model::CatheterParams catheter_;
  model::RobotParams robot_;
  SafetyLimits limits_;
  CascadedController controller_;
  ShaftObserver observer_;
  NavStateMachine sm_;
  StallDetector stall_;
  UndoJournal journal_;
  HandleActuation maps_;
  std::optional<LinearPlayIdentifier> twist_id_;
  std::optional<KnobIdentifier> knob_id_;
  std::optional<KnobPlayIdentifier> knob_play_id_;
  std::optional<BendingLengthIdentifier> length_id_;
  std::optional<LinearPlayHypotheses> travel_id_;
  bool maps_started_ = false;
  std::deque<std::pair<double, double>> measured_periods_;  ///< (time, period) the searches found
  double period_checked_at_s_ = -1e300;

  NavMode mode_ = NavMode::Motorized;
  NavTask task_ = NavTask::None;
  NavTask requested_task_ = NavTask::None;
  bool stop_pending_ = false;
  bool halt_pending_ = false;
  bool ack_pending_ = false;
  bool finish_pending_ = false;
  bool undo_pending_ = false;

  // Inputs.
  AutomaticGoal auto_goal_;
  MotorizedGoal set_point_;
  JogInput jog_;
  AssistedInput assisted_;

  // Robot bookkeeping.
  RobotState robot_state_;
  bool have_robot_ = false;
  std::uint64_t next_id_ = 1;
  std::uint64_t last_issued_id_ = 0;
  std::uint64_t last_completed_id_ = 0;
  double issued_at_s_ = 0.0;
  double issued_expected_s_ = 0.0;  ///< how long the outstanding move should take at its speeds
  model::HandlePosition move_from_;
  std::array<int, 3> move_phase_{-1, -1, -1};
  bool move_is_undo_ = false;
  bool move_forward_ = false;          ///< a move toward the goal (judged by the stall detector)
  double move_expected_progress_mm_ = 0.0;
  double move_done_s_ = -1e300;        ///< when the last move completed
  Eigen::Vector3d move_delta_q_ = Eigen::Vector3d::Zero();
  bool last_cmd_valid_ = false;        ///< cathnav: the last move's joint command is known
  Eigen::Vector3d last_cmd_dq_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d last_cmd_tip_F_ = Eigen::Vector3d::Zero();

  // Estimation.
  bool estimate_valid_ = false;
  double last_map_theta2_rad_ = 0.0;  ///< the twist map's θ2 at the latest estimate
  bool plane_known_ = false;         ///< cathnav: plane_offset_rad_ has been measured
  double plane_offset_rad_ = 0.0;    ///< θ2 (F) − the twist map's θ2 at the latest clear bend
  int probes_ = 0;                   ///< probe moves in the current task
  model::ShaftJoints q_est_;
  double frozen_target_time_s_ = 0.0;
  double task_started_s_ = -1e300;

  // Automatic navigation state.
  Eigen::Vector3d approach_dir_F_ = Eigen::Vector3d::Zero();
  int approach_stage_ = 0;  ///< on-tissue targets: 0 lining up in free space, 1 final approach
  double free_band_mm_ = kNaN;  ///< touching by the beat: the beat's width last seen clear of the wall
  int fine_moves_ = 0;       ///< fine corrections in this task
  double last_fine_expected_mm_ = 0.0;  ///< planned progress of the last fine correction (0: none)
  double last_distance_mm_ = -1.0;
  StraightLineStepPlanner step_planner_;
  bool plan_started_ = false;
  // Baseline joint loop (Alg 3.4 lines 8–13).
  bool inner_active_ = false;
  int inner_iterations_ = 0;
  Eigen::Vector3d inner_delta_q_d_ = Eigen::Vector3d::Zero();
  ShaftObservation inner_start_obs_;
  MovingAverageFilter baseline_tip_filter_;
  MovingAverageFilter baseline_ref_filter_;
  MovingAverageFilter baseline_o1_filter_;
  MovingAverageFilter baseline_o4_filter_;
  Eigen::Matrix3d baseline_R_ = Eigen::Matrix3d::Identity();
  Eigen::Vector3d baseline_tip_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d baseline_ref_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d baseline_o1_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d baseline_o4_ = Eigen::Vector3d::Zero();
  bool baseline_has_ref_ = false;
  double baseline_last_sample_s_ = -1e300;
  // Recovery.
  bool recovering_ = false;
  std::vector<model::HandlePosition> progress_poses_;  ///< handle poses after good moves

  // Undo.
  std::vector<UndoStep> undo_plan_;
  std::size_t undo_index_ = 0;

  NavStatus status_;
  double last_now_s_ = 0.0;
};

}  // namespace cathnav::control
