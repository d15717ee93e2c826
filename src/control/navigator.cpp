#include "cathnav/control/navigator.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "cathnav/common/numbers.hpp"
#include "cathnav/model/kinematics.hpp"

namespace cathnav::control {
namespace {

// The largest fit residual cathnavMove treats as model error (nominal L and d7 against the
// catheter's, flow and pressure bending: about 1–2 mm); beyond it the fit, not the model, is off.
constexpr double kMaxCorrectedResidualMm = 3.0;
// Bends below this are estimated from the tip coil's axis rather than from the tip position.
constexpr double kSmallBendRad = 8.0 * kDegToRad;
// A bend at least this large shows the bending plane well enough (the axis reads ≈ 1° of bias,
// so the plane to ≈ 10°) to register it against the twist map.
constexpr double kPlaneRegistrationRad = 6.0 * kDegToRad;
// The bend a probe move asks for when a task starts on a straight shaft whose plane is unknown.
constexpr double kProbeBendRad = 10.0 * kDegToRad;
// Probe moves per task: if two leave the shaft straight, the maps are too far off for a third.
constexpr int kMaxProbes = 2;
// Added to the reach time of a joint solution that bends the shaft to the other side of the
// knob's current one: longer than any move, so it only decides when nothing else is in range.
constexpr double kOtherBendSidePenalty_s = 10.0;
// … for bends smaller than this (the dead zone's neighbourhood, where the maps are least sure).
constexpr double kOtherBendSideMaxDeflectionRad = 10.0 * kDegToRad;
// The farthest a resting tip or reference coil strays from its heart-cycle mean (heartbeat,
// shaft flex, coil sway and tracker noise together; see observationStart).
// In the plant at rest: tip ≤ 3 mm, reference coil ≤ 6 mm (random and thesis protocols, seeds 1–4).
constexpr double kRestingSpreadMm = 8.0;
// Factor on the model's tip sensitivities (length, slopes of the real catheter above the model's).
constexpr double kSensitivityMargin = 1.3;
// Added to the model's |cos| between two axes' tip-velocity directions in the tip-speed bound
// (sensitivityAt): ≈ 11° of direction error. Checked on the plant's own shape, not the model's
// (NavBench.NeitherControllerDrivesTheTipFasterThanTheTipSpeedLimit; random seeds 1–24: at most
// 19.3 mm/s against 20).
constexpr double kCouplingMargin = 0.2;
// The tip's distance from the shaft axis (|∂p/∂θ2|) can exceed the model's by the model's
// position error, which a relative margin misses on a nearly straight shaft: flow and pressure
// bending and the uneven bend put the plant's tip 1.5–3 mm off the model's (a 150°/s twist of
// a 4° bend drove the tip at 20.9 mm/s against a 20 mm/s limit, random seed 22, trial 6).
constexpr double kOffAxisMarginMm = 3.0;
// A fine correction on tissue that got less than kHeldProgressRatio of its planned progress was
// held back by the wall's friction; the next asks for kStictionBoost times its part along the
// wall (never more into it). Thesis protocol, seeds 1–8, mean of the median durations: 5.67 s
// without, 5.39 / 5.28 / 5.47 s with 1.4 / 1.6 / 1.8 (2.2: random p95 over 15 s on 12 seeds).
constexpr double kStictionBoost = 1.6;
constexpr double kHeldProgressRatio = 0.5;
// Fine corrections planned shorter than this are noise and play, not a test of the wall.
constexpr double kMinJudgedFineMm = 0.3;
// The heart period: searched for every kPeriodCheckInterval_s (10 frames; one search is ≈ 40k
// multiply-adds over the 5-s span), and the median of the last kPeriodSamples searches that
// found one, none older than kPeriodMemory_s, is the period in force: a wrong peak now and then
// does not pass, a changed rate does after ≈ 1 s (sinus arrhythmia moves it a few per cent
// over a breath).
constexpr double kPeriodCheckInterval_s = 0.25;
constexpr std::size_t kPeriodSamples = 9;
constexpr double kPeriodMemory_s = 20.0;
// A step between consecutive frames (25 ms) that heart motion cannot make: the coil was moved.
constexpr double kReferenceJumpMm = 4.0;

void need(bool ok, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(std::string("NavigatorParams.") + field + ": " + what);
}
bool pos(double v) { return std::isfinite(v) && v > 0.0; }

// Renumbers phases 0, 1, … in order, dropping empty ones.
std::array<int, 3> compactPhases(std::array<int, 3> phase) {
  std::array<int, 3> out{-1, -1, -1};
  int next = 0;
  for (int p = 0; p <= 2; ++p) {
    bool used = false;
    for (int i = 0; i < 3; ++i) {
      if (phase[i] == p) {
        out[i] = next;
        used = true;
      }
    }
    if (used) ++next;
  }
  return out;
}


}  // namespace

const char* controllerKindName(ControllerKind k) {
  switch (k) {
    case ControllerKind::Baseline: return "baseline";
    case ControllerKind::CathNav: return "cathnav";
  }
  return "?";
}

const char* navTaskName(NavTask t) {
  switch (t) {
    case NavTask::None: return "none";
    case NavTask::SetPoint: return "set point";
    case NavTask::Jog: return "jog";
    case NavTask::Assisted: return "assisted";
    case NavTask::Automatic: return "automatic";
    case NavTask::Undo: return "undo";
  }
  return "?";
}

const char* wallContactName(WallContact c) {
  switch (c) {
    case WallContact::Unknown: return "unknown";
    case WallContact::Clear: return "clear of the wall";
    case WallContact::TopOfBeat: return "on the wall at the top of the beat";
    case WallContact::AllBeat: return "on the wall all beat";
  }
  return "?";
}

void validate(const NavigatorParams& p) {
  validate(p.gains);
  need(pos(p.epsilon_p_mm), "epsilon_p_mm", "must be > 0");
  need(pos(p.epsilon_q), "epsilon_q", "must be > 0");
  need(p.max_inner_iterations >= 1, "max_inner_iterations", "must be ≥ 1");
  need(pos(p.step_mm), "step_mm", "must be > 0");
  need(pos(p.max_tip_speed_mm_s), "max_tip_speed_mm_s", "must be > 0");
  need(pos(p.workspace_radius_mm), "workspace_radius_mm", "must be > 0");
  need(pos(p.frame_rate_hz), "frame_rate_hz", "must be > 0");
  need(p.filter_window >= 1, "filter_window", "must be ≥ 1");
  need(pos(p.heart_rate_bpm), "heart_rate_bpm", "must be > 0");
  validate(p.grid);
  validate(p.refine);
  validate(p.ik);
  validate(p.actuation);
  if (p.identify_online) validate(p.identification, 3);
  // The online knob identification fits the reversal lines of (2.21); its estimates would
  // silently replace a play model with them.
  need(!(p.identify_online && p.actuation.knob.hysteresis == KnobHysteresis::Play), "identify_online",
       "cannot run with the play knob model (the identification fits the reversal-line model)");
  need(!(p.identify_knob_play && p.actuation.knob.hysteresis != KnobHysteresis::Play), "identify_knob_play",
       "needs the play knob model");
  need(std::isfinite(p.knob_dead_zone_search_deg) && p.knob_dead_zone_search_deg >= 0.0 &&
           p.knob_dead_zone_search_deg <= 20.0,
       "knob_dead_zone_search_deg", "must be in [0, 20] degrees");
  need(!(p.knob_dead_zone_search_deg > 0.0 && !p.identify_knob_play), "knob_dead_zone_search_deg",
       "needs identify_knob_play");
  need(std::isfinite(p.stall_backoff_mm) && p.stall_backoff_mm >= 0.0, "stall_backoff_mm", "must be ≥ 0");
  need(pos(p.arrival_tolerance_mm), "arrival_tolerance_mm", "must be > 0");
  need(pos(p.hold_tolerance_mm) && p.hold_tolerance_mm >= p.arrival_tolerance_mm, "hold_tolerance_mm",
       "must be ≥ arrival_tolerance_mm");
  need(std::isfinite(p.reference_standoff_mm) && p.reference_standoff_mm >= 0.0, "reference_standoff_mm", "must be ≥ 0");
  need(pos(p.coarse_zone_mm), "coarse_zone_mm", "must be > 0");
  need(std::isfinite(p.precontact_mm) && p.precontact_mm >= 0.0, "precontact_mm", "must be ≥ 0");
  need(pos(p.stage_tolerance_mm), "stage_tolerance_mm", "must be > 0");
  need(pos(p.contact_tolerance_mm) && p.contact_tolerance_mm >= p.arrival_tolerance_mm, "contact_tolerance_mm",
       "must be ≥ arrival_tolerance_mm");
  need(pos(p.touch_band_mm), "touch_band_mm", "must be > 0");
  need(std::isfinite(p.touch_margin_mm) && p.touch_margin_mm >= 0.0, "touch_margin_mm", "must be ≥ 0");
  need(pos(p.touch_push_cap_mm), "touch_push_cap_mm", "must be > 0");
  need(std::isfinite(p.touch_lift_mm) && p.touch_lift_mm >= 0.0, "touch_lift_mm", "must be ≥ 0");
  need(pos(p.touch_side_tolerance_mm), "touch_side_tolerance_mm", "must be > 0");
  need(pos(p.coarse_settle_s), "coarse_settle_s", "must be > 0");
  need(pos(p.fine_task_gain) && p.fine_task_gain <= 1.0, "fine_task_gain", "must be in (0, 1]");
  need(p.max_fine_moves >= 1, "max_fine_moves", "must be ≥ 1");
  need(std::isfinite(p.straight_shaft_deg) && p.straight_shaft_deg >= 0.0 && p.straight_shaft_deg < 45.0,
       "straight_shaft_deg", "must be in [0, 45)");
  need(pos(p.max_move_mm), "max_move_mm", "must be > 0");
  need(pos(p.stale_after_s), "stale_after_s", "must be > 0");
  need(pos(p.tracker_fault_after_s) && p.tracker_fault_after_s >= p.stale_after_s, "tracker_fault_after_s",
       "must be ≥ stale_after_s");
  need(pos(p.max_rms_error), "max_rms_error", "must be > 0");
  need(pos(p.move_timeout_s), "move_timeout_s", "must be > 0");
  need(pos(p.jog_chunk_s), "jog_chunk_s", "must be > 0");
  need(pos(p.assisted.sensitivity_mm), "assisted.sensitivity_mm", "must be > 0");
}

Navigator::Navigator(const NavigatorParams& params, const model::CatheterParams& catheter,
                     const model::RobotParams& robot, const model::CalibrationVectors& calibration)
    : params_(params),
      catheter_(catheter),
      robot_(robot),
      limits_(SafetyLimits::fromRobot(robot, params.max_tip_speed_mm_s, params.workspace_radius_mm)),
      controller_(catheter, params.gains),
      observer_(calibration, [&] {
        ObserverParams o;
        o.max_rms_error = params.max_rms_error;
        return o;
      }()),
      stall_(params.stall),
      maps_(params.actuation, model::HandlePosition{}, MotionDirection::Positive),
      step_planner_(params.step_mm),
      baseline_tip_filter_(params.filter_window),
      baseline_ref_filter_(params.filter_window),
      baseline_o1_filter_(params.filter_window),
      baseline_o4_filter_(params.filter_window) {
  validate(params_);
  model::validateCatheterParams(catheter_);
  status_.heart_period_s = 60.0 / params_.heart_rate_bpm;
  reportIdentified();
}

void Navigator::reportIdentified() {
  const KnobParams& k = maps_.knob().params();
  status_.knob_dead_zone_deg = k.dead_zone_deg;
  status_.knob_k3 = k.backlash_factor_k3;
  status_.knob_gap_deg = k.min_backlash_deg;
  status_.bending_length_mm = catheter_.bending_length_mm;
  status_.knob_look_pairs = knob_play_id_ ? knob_play_id_->informativePairs() : 0;
  status_.length_looks = length_id_ ? length_id_->samples() : 0;
  status_.travel_slope = maps_.translation().params().slope;
  status_.travel_backlash_mm = maps_.translation().params().backlashHandleUnits();
  status_.travel_look_pairs = travel_id_ ? travel_id_->informativePairs() : 0;
}

// ---- operator requests ----------------------------------------------------------------------

void Navigator::setMode(NavMode mode) {
  if (mode == mode_) return;
  mode_ = mode;
  status_.mode = mode;
  // A move in progress is decelerated; the new mode starts from where the robot stopped.
  if (outstanding()) halt_pending_ = true;
  requested_task_ = NavTask::None;
  if (task_ != NavTask::None && task_ != NavTask::Undo) finish_pending_ = true;
  status_.message = std::string("mode: ") + navModeName(mode);
}

void Navigator::setAutomaticGoal(const AutomaticGoal& goal) {
  if (mode_ != NavMode::Automatic) {
    status_.message = "automatic goal ignored: not in automatic mode";
    return;
  }
  if (goal.source == TargetSource::TypedPoint && !goal.target_tracker_mm.allFinite()) {
    status_.message = "automatic goal ignored: target is not a finite point";
    return;
  }
  auto_goal_ = goal;
  requested_task_ = NavTask::Automatic;
}

void Navigator::setMotorizedGoal(const MotorizedGoal& goal) {
  if (mode_ != NavMode::Motorized) {
    status_.message = "set point ignored: not in motorized mode";
    return;
  }
  set_point_ = goal;
  requested_task_ = NavTask::SetPoint;
}

void Navigator::setJog(const JogInput& jog) {
  if (mode_ != NavMode::Motorized) {
    status_.message = "jog ignored: not in motorized mode";
    return;
  }
  jog_ = jog;
  if (!std::isfinite(jog_.velocity_units_s)) jog_.velocity_units_s = 0.0;
  if (task_ != NavTask::Jog || !navStateAllowsMotion(sm_.state())) requested_task_ = NavTask::Jog;
}

void Navigator::setAssistedInput(const AssistedInput& input) {
  if (mode_ != NavMode::Assisted) {
    status_.message = "3D input ignored: not in assisted mode";
    return;
  }
  assisted_ = input;
  if (task_ != NavTask::Assisted || !(navStateAllowsMotion(sm_.state()) || sm_.state() == NavState::Initializing)) {
    requested_task_ = NavTask::Assisted;
  }
}

void Navigator::stop() { stop_pending_ = true; }
void Navigator::acknowledge() { ack_pending_ = true; }
void Navigator::finish() { finish_pending_ = true; }

void Navigator::markUndoStart() {
  journal_.mark(have_robot_ ? robot_state_.position : model::HandlePosition{});
}

void Navigator::startUndo() { undo_pending_ = true; }

// ---- the cycle --------------------------------------------------------------------------------

MotionCommand Navigator::step(const TrackerFrame& frame, const RobotState& robot, double now_s) {
  last_now_s_ = now_s;
  if (observer_.ingest(frame)) {
    // The moving average of §5.1 runs on every frame (the thesis controller reads its output).
    const auto s = *observer_.latest();
    baseline_tip_ = baseline_tip_filter_.update(s.tip_F);
    baseline_o1_ = baseline_o1_filter_.update(s.observation.o1_tracker_mm);
    baseline_o4_ = baseline_o4_filter_.update(s.observation.o4_tracker_mm);
    baseline_R_ = s.observation.R_tracker_base;
    if (s.has_reference) {
      baseline_ref_ = baseline_ref_filter_.update(s.reference_F);
      baseline_has_ref_ = true;
    }
    baseline_last_sample_s_ = s.t_s;
  }
  // The heart period is measured in every state (idle, undo, holding too), so that a task's
  // first decisions, taken while the reference coil's placement is still in the search span,
  // have it.
  if (now_s - period_checked_at_s_ >= kPeriodCheckInterval_s) {
    period_checked_at_s_ = now_s;
    measureHeartPeriod(now_s);
  }
  onRobot(robot, now_s);

  if (stop_pending_) {
    stop_pending_ = false;
    requested_task_ = NavTask::None;
    halt_pending_ = finish_pending_ = undo_pending_ = false;
    sm_.handle(NavEvent::Stop);
    task_ = NavTask::None;
    status_.message = "STOP";
    return finalize(MotionCommand::makeHalt(HaltKind::Kill), now_s);
  }
  if (ack_pending_) {
    ack_pending_ = false;
    if (sm_.handle(NavEvent::Acknowledge) && sm_.state() == NavState::Idle) task_ = NavTask::None;
  }
  if (robot.fault && sm_.state() != NavState::Fault) {
    enterFault("robot fault: " + robot.fault_reason);
    return finalize(MotionCommand::makeHalt(HaltKind::Kill), now_s);
  }
  if (sm_.state() == NavState::Fault) {
    // Requests made while in Fault are dropped: nothing starts by itself after the acknowledgement.
    requested_task_ = NavTask::None;
    undo_pending_ = false;
    return finalize(MotionCommand::none(), now_s);
  }
  // The deadline counts from when the move should have ended: a 500° turn at 18°/s takes half a
  // minute and is not late, a 2 s move a minute on is.
  if (outstanding() && now_s - issued_at_s_ > issued_expected_s_ + params_.move_timeout_s) {
    enterFault("the robot did not complete a move in time");
    return finalize(MotionCommand::makeHalt(HaltKind::Kill), now_s);
  }
  if (finish_pending_) {
    finish_pending_ = false;
    if (sm_.handle(NavEvent::Finish)) task_ = NavTask::None;
  }
  if (halt_pending_) {
    halt_pending_ = false;
    if (outstanding()) return finalize(MotionCommand::makeHalt(HaltKind::Decelerate), now_s);
  }
  if (undo_pending_) {
    undo_pending_ = false;
    if (undoAvailable()) {
      undo_plan_ = journal_.reversePlan();
      undo_index_ = 0;
      engage(NavTask::Undo, now_s);
    } else {
      status_.message = "nothing to undo";
    }
  }
  if (requested_task_ != NavTask::None) {
    const NavTask t = requested_task_;
    requested_task_ = NavTask::None;
    engage(t, now_s);
  }

  // Tracking is needed by the tasks that use the model.
  const NavState st = sm_.state();
  if (taskNeedsEstimate() && (navStateAllowsMotion(st) || st == NavState::Initializing)) {
    const double since = now_s - std::max(observer_.lastUsableTime(), task_started_s_);
    if (since > params_.tracker_fault_after_s) {
      enterFault("tracker: no usable frame for " + std::to_string(since) + " s");
      return finalize(MotionCommand::makeHalt(HaltKind::Kill), now_s);
    }
    if (since > params_.stale_after_s) {
      status_.message = "tracker frames stale: motion halted";
      if (outstanding()) return finalize(MotionCommand::makeHalt(HaltKind::Kill), now_s);
      return finalize(MotionCommand::none(), now_s);
    }
  }

  if (sm_.state() == NavState::Initializing) {
    if (!taskNeedsEstimate()) {
      sm_.handle(NavEvent::EstimateReady);
    } else if (!initialize(now_s)) {
      return finalize(MotionCommand::none(), now_s);
    }
  }
  if (!navStateAllowsMotion(sm_.state()) || outstanding()) return finalize(MotionCommand::none(), now_s);

  MotionCommand cmd;
  switch (task_) {
    case NavTask::SetPoint: cmd = stepSetPoint(now_s); break;
    case NavTask::Jog: cmd = stepJog(now_s); break;
    case NavTask::Undo: cmd = stepUndo(now_s); break;
    case NavTask::Assisted: cmd = stepAssisted(now_s); break;
    case NavTask::Automatic:
      if (sm_.state() == NavState::Holding) {
        holdAutomatic(now_s);
        if (sm_.state() != NavState::Navigating) break;
      }
      cmd = params_.kind == ControllerKind::Baseline ? stepBaseline(now_s) : stepCathNav(now_s);
      break;
    case NavTask::None: break;
  }
  return finalize(cmd, now_s);
}

void Navigator::onRobot(const RobotState& robot, double now_s) {
  if (!have_robot_ || !maps_started_) {
    const MotionDirection dir = robot.position.knob_deg < 0.0 ? MotionDirection::Negative : MotionDirection::Positive;
    maps_ = HandleActuation(params_.actuation, robot.position, dir);
    if (params_.identify_online) {
      twist_id_.emplace(params_.identification, params_.actuation.twist, robot.position.twist_deg, dir);
      knob_id_.emplace(params_.identification, params_.actuation.knob, robot.position.knob_deg, dir);
    }
    if (params_.identify_knob_play) {
      KnobPlayIdentifier::Params kp;
      const double theta0 = params_.actuation.knob.dead_zone_deg;
      const int steps = static_cast<int>(std::floor(params_.knob_dead_zone_search_deg + 1e-9));
      kp.dead_zone_offsets_deg.clear();
      for (int i = -steps; i <= steps; ++i) {
        if (theta0 + i >= 0.0) kp.dead_zone_offsets_deg.push_back(static_cast<double>(i));
      }
      knob_play_id_.emplace(params_.actuation.knob, robot.position.knob_deg, dir, kp);
    }
    if (params_.identify_bending_length && params_.kind == ControllerKind::CathNav) length_id_.emplace(catheter_.bending_length_mm);
    if (params_.identify_travel && params_.kind == ControllerKind::CathNav) {
      travel_id_.emplace(params_.actuation.translation, robot.position.travel_mm, dir, LinearPlayHypotheses::Params{});
    }
    maps_started_ = true;
  }
  have_robot_ = true;
  robot_state_ = robot;
  if (outstanding() && robot.completed_command_id >= last_issued_id_ && !robot.busy) {
    last_completed_id_ = last_issued_id_;
    move_done_s_ = now_s;
    advanceMaps(robot.position);
    if (!move_is_undo_ && journal_.marked()) journal_.record(move_from_, robot.position, move_phase_);
  } else if (!outstanding() && !robot.busy) {
    advanceMaps(robot.position);  // moves made outside the navigator (a hand on the jog buttons)
  }
}

void Navigator::advanceMaps(const model::HandlePosition& reached) {
  maps_.update(reached);
  if (knob_play_id_) knob_play_id_->knobReached(reached.knob_deg);  // its replicas follow the same knob
  if (travel_id_) travel_id_->handleReached(reached.travel_mm);
}

void Navigator::engage(NavTask task, double now_s) {
  // The reference coil may have been put on another landmark for this task: the travel
  // identifier's next look starts a new pair.
  if (travel_id_) travel_id_->breakChain();
  if (!sm_.handle(NavEvent::Engage)) {
    status_.message = std::string("cannot start ") + navTaskName(task) + " in state " + navStateName(sm_.state());
    return;
  }
  task_ = task;
  status_.task = task;
  status_.reached_at_s = -1.0;
  stall_.reset();
  controller_.resetIntegral();
  last_cmd_valid_ = false;
  plan_started_ = false;
  inner_active_ = false;
  inner_iterations_ = 0;
  recovering_ = false;
  progress_poses_.clear();
  approach_dir_F_.setZero();
  approach_stage_ = 0;
  free_band_mm_ = kNaN;
  fine_moves_ = 0;
  last_fine_expected_mm_ = 0.0;
  probes_ = 0;
  last_distance_mm_ = -1.0;
  move_forward_ = false;
  frozen_target_time_s_ = now_s;
  task_started_s_ = now_s;
  if (task == NavTask::Automatic || task == NavTask::Assisted) {
    // Re-initialize from scratch for each automatic task (3.8): after an undo the warm start
    // is stale anyway and the brute-force search is cheap next to a move.
    if (task == NavTask::Automatic) estimate_valid_ = false;
  }
}

void Navigator::enterFault(const std::string& why) {
  sm_.handle(NavEvent::FaultDetected);
  task_ = NavTask::None;
  requested_task_ = NavTask::None;
  status_.message = "FAULT: " + why;
}

MotionCommand Navigator::finalize(MotionCommand cmd, double now_s) {
  if (cmd.kind == MotionCommand::Kind::Move) {
    ClampReport rep;
    const TipSensitivity sens = status_.sensitivity;
    cmd = clampCommand(cmd, limits_, sens, &rep);
    if (cmd.kind == MotionCommand::Kind::Move) {
      // Axes the clamp left where they are do not move.
      for (auto a : model::kAllAxes) {
        const int i = static_cast<int>(a);
        const double step = robot_.axis(a).unitsPerStep();
        if (std::abs(model::handleValue(cmd.target, a) - model::handleValue(robot_state_.position, a)) < step) {
          cmd.phase[i] = -1;
          model::setHandleValue(cmd.target, a, model::handleValue(robot_state_.position, a));
        }
      }
      cmd.phase = compactPhases(cmd.phase);
      if (cmd.phaseCount() == 0) {
        cmd = MotionCommand::none();
      } else {
        if (rep.target_clamped || rep.speed_clamped || rep.tip_speed_scaled) ++status_.moves_clamped;
        cmd.id = next_id_++;
        last_issued_id_ = cmd.id;
        issued_at_s_ = now_s;
        issued_expected_s_ = expectedDuration(cmd, robot_state_.position);
        move_from_ = robot_state_.position;
        move_phase_ = cmd.phase;
        ++status_.moves_issued;
        // The baseline's δq_d is the task-space step of Alg 3.4 (its joint loop commands a
        // correction toward it); CathNav's is the IK displacement the move realises.
        status_.delta_q_d = !taskNeedsEstimate() ? Eigen::Vector3d::Zero()
                            : params_.kind == ControllerKind::Baseline ? inner_delta_q_d_ : move_delta_q_;
      }
    }
  }
  status_.state = sm_.state();
  status_.mode = mode_;
  status_.task = task_;
  status_.estimate_valid = estimate_valid_;
  status_.q_a = q_est_;
  status_.stall_recoveries = stall_.recoveriesUsed();
  return cmd;
}

// ---- helpers ---------------------------------------------------------------------------------

double Navigator::expectedDuration(const MotionCommand& cmd, const model::HandlePosition& from) const {
  // Phases run one after another; in a phase the slowest axis decides. Acceleration ramps are
  // left to the timeout's margin.
  double total = 0.0;
  for (int p = 0; p <= 2; ++p) {
    double phase_s = 0.0;
    for (auto a : model::kAllAxes) {
      const int i = static_cast<int>(a);
      if (cmd.phase[i] != p || !(cmd.speed_units_s[i] > 0.0)) continue;
      phase_s = std::max(phase_s, std::abs(model::handleValue(cmd.target, a) - model::handleValue(from, a)) / cmd.speed_units_s[i]);
    }
    total += phase_s;
  }
  return std::isfinite(total) ? total : 0.0;
}

std::array<double, 3> Navigator::syncedSpeeds(const model::HandlePosition& from, const model::HandlePosition& to,
                                               const std::array<int, 3>& phase) const {
  std::array<double, 3> speed{};
  for (int i = 0; i < 3; ++i) speed[i] = limits_.max_speed_units_s[i];
  for (int p = 0; p <= 2; ++p) {
    // The phase lasts as long as its slowest axis at full speed; the others slow down to match.
    double duration = 0.0;
    for (auto a : model::kAllAxes) {
      const int i = static_cast<int>(a);
      if (phase[i] != p) continue;
      duration = std::max(duration, std::abs(model::handleValue(to, a) - model::handleValue(from, a)) /
                                        limits_.max_speed_units_s[i]);
    }
    if (duration <= 0.0) continue;
    for (auto a : model::kAllAxes) {
      const int i = static_cast<int>(a);
      if (phase[i] != p) continue;
      const double v = std::abs(model::handleValue(to, a) - model::handleValue(from, a)) / duration;
      speed[i] = std::clamp(v, limits_.max_speed_units_s[i] * limits_.min_speed_units_fraction,
                            limits_.max_speed_units_s[i]);
    }
  }
  return speed;
}

std::array<int, 3> Navigator::axisPhases(const model::HandlePosition& from, const model::HandlePosition& to,
                                         AxisScheduling scheduling, const std::array<model::Axis, 3>& order) const {
  // An axis moves only if its change exceeds one motor step.
  std::array<double, 3> deadband{};
  for (auto a : model::kAllAxes) deadband[static_cast<int>(a)] = robot_.axis(a).unitsPerStep();
  return scheduleAxes(robot_, from, to, scheduling, order, deadband);
}

MotionCommand Navigator::quickestMove(const model::HandlePosition& from, const model::HandlePosition& to,
                                      const std::array<int, 3>& phase) const {
  MotionCommand best = handleSpaceMove(to, phase, syncedSpeeds(from, to, phase));
  // The knob (alone on its VXM unit) can run beside either of the other two axes. Beside the
  // travel it shares that phase's tip-speed budget and slows the travel with it (the tip moves
  // along the shaft and within the bending plane, nearly the same way); beside the twist it
  // moves the tip across the twist's direction, where the two add as orthogonal vectors. Thesis
  // seed 4, first move: 7 mm of pull-back at 11 mm/s beside a 1.4° knob change.
  const int k = static_cast<int>(model::Axis::Knob);
  const int tr = static_cast<int>(model::Axis::Travel);
  const int tw = static_cast<int>(model::Axis::Twist);
  if (phase[k] < 0 || phase[tr] < 0 || phase[tw] < 0 || phase[tr] == phase[tw]) return best;
  std::array<int, 3> other = phase;
  other[k] = phase[k] == phase[tr] ? phase[tw] : phase[tr];
  const MotionCommand alt = handleSpaceMove(to, other, syncedSpeeds(from, to, other));
  const TipSensitivity& sens = status_.sensitivity;
  const MotionCommand best_clamped = clampCommand(best, limits_, sens);
  const MotionCommand alt_clamped = clampCommand(alt, limits_, sens);
  if (alt_clamped.kind != MotionCommand::Kind::Move || best_clamped.kind != MotionCommand::Kind::Move) return best;
  if (expectedDuration(alt_clamped, from) < expectedDuration(best_clamped, from)) best = alt;
  return best;
}

MotionCommand Navigator::handleSpaceMove(const model::HandlePosition& target, const std::array<int, 3>& phase,
                                         const std::array<double, 3>& speed) const {
  MotionCommand c;
  c.kind = MotionCommand::Kind::Move;
  c.target = target;
  c.phase = phase;
  c.speed_units_s = speed;
  return c;
}

TipSensitivity Navigator::sensitivityAt(const std::vector<model::ShaftJoints>& qs,
                                        const std::vector<model::HandlePosition>& handle_path) const {
  // The configurations below are the ones the maps say the move passes through. An online
  // identification can make the maps mispredict the bend (a knob read low bends the shaft
  // further than planned, and the twist that follows swings a longer radius): with it on, the
  // plant's tip reached 24–38 mm/s against the 20 mm/s limit (random seeds 1–4, reversal-line
  // knob). The bound is then the configuration-independent one.
  if (params_.identify_online) return conservativeSensitivity();
  const double k1 = boundingSlopes()[0];
  const double k2 = boundingSlopes()[1];
  const double a = boundingSlopes()[2];
  TipSensitivity s;
  s.coupling = {0.0, 0.0, 0.0};
  // The configurations given and the midpoints between consecutive ones: the column directions
  // turn with the bend, and a move's joints pass between its ends.
  std::vector<model::ShaftJoints> samples;
  for (std::size_t k = 0; k < qs.size(); ++k) {
    samples.push_back(qs[k]);
    if (k + 1 < qs.size()) samples.push_back(model::ShaftJoints::fromVector(0.5 * (qs[k].asVector() + qs[k + 1].asVector())));
  }
  // The bends the maps predict at both ends of the move, beside the estimate's: the handle
  // target is the maps' inverse applied to the maps' own state, so where the maps and the last
  // estimate disagree on the bend, the shaft goes where the maps say (a near-straight shaft the
  // estimate put at −3.6° and the knob map at +2.4°: the move the estimate planned to end at 3°
  // ended at 9°, and its twist drove the tip at 24 mm/s, knob_k3 = 0.75, random seed 3, trial 98).
  if (!qs.empty() && handle_path.size() == 2) {
    HandleActuation maps = maps_;
    for (const model::HandlePosition& h : handle_path) {
      maps.update(h);
      samples.push_back(maps.shaft());
    }
  }
  double radius_mm = 0.0;  // the tip's largest distance from the shaft axis, |∂p/∂θ2|
  for (const auto& q : samples) {
    const Eigen::Matrix3d J = model::positionJacobian(catheter_, q);
    s[0] = std::max(s[0], J.col(0).norm() * k1);
    radius_mm = std::max(radius_mm, J.col(1).norm());
    s[2] = std::max(s[2], J.col(2).norm() * a * kDegToRad);
    const std::array<std::pair<int, int>, 3> pairs{{{0, 1}, {0, 2}, {1, 2}}};
    for (std::size_t p = 0; p < pairs.size(); ++p) {
      const Eigen::Vector3d a = J.col(pairs[p].first), b = J.col(pairs[p].second);
      const double n = a.norm() * b.norm();
      // A vanishing column (the twist of a straight shaft) moves nothing: no coupling.
      const double c = n > 1e-12 ? std::abs(a.dot(b)) / n : 0.0;
      s.coupling[p] = std::max(s.coupling[p], c);
    }
  }
  // The model is not the catheter (length, slopes, out-of-plane bending): margins keep the
  // bound an upper bound, on the magnitudes and on the directions. For the twist the margin is
  // relative or absolute, whichever is larger (the absolute one on a nearly straight shaft).
  s[0] *= kSensitivityMargin;
  s[1] = std::max(kSensitivityMargin * radius_mm, radius_mm + kOffAxisMarginMm) * k2 * kDegToRad;
  s[2] *= kSensitivityMargin;
  for (double& c : s.coupling) c = std::min(1.0, c + kCouplingMargin);
  return s;
}

std::array<double, 3> Navigator::boundingSlopes() const {
  // The tip-speed bound takes the larger of the identified and the configured slope of each map:
  // an online identification that reads a slope low (noise, play taken for slope) must not raise
  // the speeds.
  const ActuationParams& nominal = params_.actuation;
  return {std::max(maps_.translation().params().slope, nominal.translation.slope),
          std::max(maps_.twist().params().slope, nominal.twist.slope),
          std::max(maps_.knob().params().slope, nominal.knob.slope)};
}

TipSensitivity Navigator::conservativeSensitivity() const {
  const double reach = catheter_.bending_length_mm + catheter_.tip_length_mm;
  const std::array<double, 3> k = boundingSlopes();
  TipSensitivity s = conservativeTipSensitivity(reach, k[1], k[2], reach);
  s[0] = std::max(1.0, k[0]);
  for (double& v : s.per_unit) v *= kSensitivityMargin;
  return s;
}

void Navigator::measureHeartPeriod(double now_s) {
  const double found = observer_.cardiacPeriod(now_s, std::numeric_limits<double>::quiet_NaN());
  if (std::isfinite(found)) measured_periods_.emplace_back(now_s, std::clamp(found, 0.3, 2.0));
  while (!measured_periods_.empty() &&
         (measured_periods_.size() > kPeriodSamples || measured_periods_.front().first < now_s - kPeriodMemory_s)) {
    measured_periods_.pop_front();
  }
}

double Navigator::heartPeriod(double now_s) const {
  // The search finds no clear peak while its 5-s span holds the reference coil's step onto a
  // new landmark (placed one heart cycle before the command), and now and then it takes a
  // wrong one (2.0 s, the end of its range, on thesis seed 4); the configured rate is only a
  // prior (80 bpm against the plant's 90). A task's first decisions read the prior's 0.75 s
  // instead of 0.66 s, and the wrong peak made one look 2 s long. The median of the recent
  // searches stands in for both: the heart does not change its rate that fast.
  std::vector<double> recent;
  for (const auto& [t, period] : measured_periods_) {
    if (t >= now_s - kPeriodMemory_s && t <= now_s) recent.push_back(period);
  }
  if (recent.empty()) return std::clamp(60.0 / params_.heart_rate_bpm, 0.3, 2.0);
  std::nth_element(recent.begin(), recent.begin() + static_cast<std::ptrdiff_t>(recent.size() / 2), recent.end());
  return recent[recent.size() / 2];
}

bool Navigator::targetMean(const WindowMean& m, Eigen::Vector3d& target_F) const {
  if (auto_goal_.source == TargetSource::ReferenceSensor) {
    if (m.reference_samples < std::max(1, m.samples / 2)) return false;
    target_F = m.reference_F;
    return true;
  }
  target_F = observer_.trackerPointInF(auto_goal_.target_tracker_mm);
  return target_F.allFinite();
}

Eigen::Vector3d Navigator::goalFrom(const Eigen::Vector3d& tip_F, const Eigen::Vector3d& target_F) const {
  Eigen::Vector3d goal = target_F;
  if (auto_goal_.on_tissue && params_.reference_standoff_mm > 0.0) {
    // Contact-aware approach: the tip stops short of the coil by the standoff along the
    // direction it came from, so it touches the wall instead of pushing the coil into it.
    const Eigen::Vector3d dir = approach_dir_F_.norm() > 0.5 ? approach_dir_F_ : Eigen::Vector3d(target_F - tip_F);
    if (dir.norm() > 1e-9) goal -= params_.reference_standoff_mm * dir.normalized();
  }
  return clampToWorkspace(goal, params_.workspace_radius_mm);
}

model::ShaftJoints Navigator::onMapBranch(model::ShaftJoints q) const {
  // The estimate (3.8) cannot tell a bend from its mirror; the knob's side decides which one
  // the handle maps (and hence the joint increments) refer to.
  const double defl_map = model::kHalfPi - maps_.shaft().theta3_rad;
  const double defl_est = model::kHalfPi - q.theta3_rad;
  if (std::abs(defl_map) > 3.0 * kDegToRad && std::abs(defl_est) > 3.0 * kDegToRad && (defl_map > 0.0) != (defl_est > 0.0)) {
    q = model::mirrorConfiguration(q);
  }
  const double ref = estimate_valid_ ? q_est_.theta2_rad : 0.0;
  q.theta2_rad = ref + wrapToPi(q.theta2_rad - ref);
  return q;
}

std::optional<model::ShaftJoints> Navigator::estimateJoints(const Eigen::Vector3d& tip_F, bool force_global,
                                                            const Eigen::Vector3d& tip_axis_F) {
  JointEstimate r;
  if (!force_global && estimate_valid_) {
    r = refineJoints(catheter_, tip_F, q_est_, move_delta_q_.y(), move_delta_q_.z(), params_.refine);  // (3.9)
    if (r.status == SolverStatus::Failed || r.residual_mm > 6.0) force_global = true;
  } else {
    force_global = true;
  }
  if (force_global) {
    r = initializeJoints(catheter_, tip_F, params_.grid, estimate_valid_ ? &q_est_ : nullptr);  // (3.8)
    if (r.status == SolverStatus::Failed) return std::nullopt;
  }
  model::ShaftJoints q = r.q;
  if (params_.kind == ControllerKind::CathNav && tip_axis_F.norm() > 0.5) {
    // A small bend moves the tip by little more than the nominal model misses it by (the real
    // straight shaft's tip lies 1–2 mm off the model's axis), so a fit to the tip position reads
    // that offset as a bend of 1.5–3° in an arbitrary plane, and the next move twists the handle to
    // swing it. The tip coil's axis is not fooled: (2.2) turns it by 2(π/2 − θ3) about the
    // normal of the bending plane at θ2. Below kSmallBendRad the bend is taken from the axis (on
    // the side the fit chose) and the position offset is left to the model residual.
    const Eigen::Vector3d t = tip_axis_F.normalized();
    const double bend = 0.5 * std::acos(std::clamp(t.z(), -1.0, 1.0));
    const double fit_bend = model::kHalfPi - q.theta3_rad;
    if (bend < kSmallBendRad && std::abs(fit_bend) < kSmallBendRad) {
      const double side = fit_bend >= 0.0 ? 1.0 : -1.0;
      q.theta3_rad = model::kHalfPi - side * bend;
      if (bend > 1e-3) {
        const double plane = std::atan2(t.y(), t.x()) + (side > 0.0 ? 0.0 : kPi);
        q.theta2_rad += wrapToPi(plane - q.theta2_rad);
      }
    }
  }
  q = onMapBranch(q);  // after the axis: the knob's side decides the mirror of either estimate
  // A nearly straight shaft puts the tip on its axis whatever θ2 is, so the fit's θ2 is tracker
  // noise. Taken at face value it makes the next move turn the handle to "aim" a bend that is not
  // there, the straight shaft does not move, and the next fit asks for another turn: the handle
  // wound toward ±540° in 70° steps (random targets near the axis, 2026-12-22). Below
  // straight_shaft_deg θ2 is carried forward by what the twist map says the handle turned.
  const double map_theta2 = maps_.shaft().theta2_rad;
  // (Not in the baseline: the thesis fitted θ2 every time.)
  const double bend = std::abs(model::kHalfPi - q.theta3_rad);
  if (params_.kind == ControllerKind::CathNav && bend < params_.straight_shaft_deg * kDegToRad) {
    if (estimate_valid_) {
      q.theta2_rad = q_est_.theta2_rad + (map_theta2 - last_map_theta2_rad_);
    } else if (plane_known_) {
      // A task that starts on a straight shaft: the plane a bend will take is the twist map's θ2
      // plus the offset the last clear bend showed (kept across tasks; the shaft's bending plane
      // in F does not change while the catheter stays in place).
      q.theta2_rad += wrapToPi(map_theta2 + plane_offset_rad_ - q.theta2_rad);
    }
  }
  if (params_.kind == ControllerKind::CathNav && bend >= kPlaneRegistrationRad) {
    plane_offset_rad_ = wrapToPi(q.theta2_rad - map_theta2);
    plane_known_ = true;
  }
  last_map_theta2_rad_ = map_theta2;
  q_est_ = q;
  estimate_valid_ = true;
  status_.estimate_residual_mm = r.residual_mm;
  move_delta_q_.setZero();
  return q_est_;
}

void Navigator::identify(const model::ShaftJoints& q) {
  if (knob_play_id_) {
    knob_play_id_->addLook((model::kHalfPi - q.theta3_rad) / kDegToRad);
    const double k3 = knob_play_id_->k3();
    const double gap0 = knob_play_id_->minBacklashDeg();
    const double theta0 = knob_play_id_->deadZoneDeg();
    const KnobParams& now = maps_.knob().params();
    if (std::isfinite(k3) &&
        (k3 != now.backlash_factor_k3 || gap0 != now.min_backlash_deg || theta0 != now.dead_zone_deg)) {
      ActuationParams p{maps_.translation().params(), maps_.twist().params(), now};
      p.knob.backlash_factor_k3 = k3;
      p.knob.min_backlash_deg = gap0;
      p.knob.dead_zone_deg = theta0;
      maps_.setParams(p);
    }
  }
  if (!params_.identify_online || !twist_id_ || !knob_id_) return;
  const auto& h = robot_state_.position;
  // θ2 is only observable when the tip is well off the shaft axis.
  if (std::abs(model::radialReach(catheter_, q.theta3_rad)) >= 8.0) twist_id_->addSample(h.twist_deg, q.theta2_rad / kDegToRad);
  knob_id_->addSample(h.knob_deg, q.theta3_rad);
  ActuationParams p = params_.actuation;
  p.translation = maps_.translation().params();
  p.twist = maps_.twist().params();
  p.knob = maps_.knob().params();
  const auto tf = twist_id_->forward(), tb = twist_id_->backward();
  if (tf.samples + tb.samples >= 4) p.twist = twist_id_->estimate();
  if (knob_id_->samples() >= 6) p.knob = knob_id_->estimate();
  try {
    validate(p);
    // Only plausible identifications replace the model: a slope off by more than a factor two
    // from the nominal one means the data were not informative yet.
    const bool plausible = p.twist.slope > 0.5 * params_.actuation.twist.slope &&
                           p.twist.slope < 2.0 * params_.actuation.twist.slope &&
                           p.knob.slope > 0.5 * params_.actuation.knob.slope &&
                           p.knob.slope < 2.0 * params_.actuation.knob.slope;
    if (plausible) maps_.setParams(p);
  } catch (const std::invalid_argument&) {
    // Keep the current maps.
  }
}

void Navigator::identifyTravel(const WindowMean& look) {
  // d1 moves O1, F's origin, along F's z; the bending joints do not move O1. In F, then, the
  // reference coil recedes by Δd1 along z as the catheter is inserted, and the breathing, which
  // moves the base and the chamber together, cancels; a full look's heart-cycle mean takes out
  // the beat and the coil's sway (a quick look keeps up to a mm of it, which the identifier's
  // absolute-error score tolerates; with full looks alone it converged too late in a thesis run).
  // The coil's placement is an unknown offset: the identifier scores only changes between looks,
  // and a task (for which the coil may have been moved) breaks the chain.
  if (!travel_id_) return;
  if (look.reference_samples == 0 || look.reference_samples < static_cast<int>(0.6 * look.samples)) {
    travel_id_->breakChain();
    return;
  }
  travel_id_->addLook(-look.reference_F.z());
  if (const LinearPlayMap* best = travel_id_->best()) maps_.setTranslation(*best);
  reportIdentified();
}

// ---- initialization ---------------------------------------------------------------------------

bool Navigator::initialize(double now_s) {
  const double window =
      params_.kind == ControllerKind::Baseline ? params_.filter_window / params_.frame_rate_hz : heartPeriod(now_s);
  const WindowMean m = observer_.mean(now_s - window, now_s);
  const int needed = std::max(1, static_cast<int>(0.6 * window * params_.frame_rate_hz));
  if (m.samples < needed) {
    if (now_s - frozen_target_time_s_ > std::max(2.0, 3.0 * window)) {
      sm_.handle(NavEvent::EstimateFailed);
      status_.message = "initialization: not enough tracker frames";
    }
    return false;
  }
  if (!estimateJoints(m.tip_F, true, m.tip_F - m.o4_F)) {
    sm_.handle(NavEvent::EstimateFailed);
    task_ = NavTask::None;
    status_.message = "initialization: (3.8) found no joint values";
    return false;
  }
  sm_.handle(NavEvent::EstimateReady);
  return true;
}

// ---- handle-space tasks -----------------------------------------------------------------------

MotionCommand Navigator::stepSetPoint(double /*now_s*/) {
  const model::HandlePosition from = robot_state_.position;
  const model::HandlePosition to = limits_.clampToRange(set_point_.resolve(from));
  const bool retract = to.travel_mm < from.travel_mm;
  const std::array<model::Axis, 3> order = retract ? std::array<model::Axis, 3>{model::Axis::Travel, model::Axis::Knob, model::Axis::Twist}
                                                   : std::array<model::Axis, 3>{model::Axis::Twist, model::Axis::Knob, model::Axis::Travel};
  const auto phase = axisPhases(from, to, AxisScheduling::Simultaneous, order);
  if (phase[0] < 0 && phase[1] < 0 && phase[2] < 0) {
    if (sm_.state() == NavState::Navigating) {
      sm_.handle(NavEvent::GoalReached);
      status_.reached_at_s = last_now_s_;
    }
    return MotionCommand::none();
  }
  if (sm_.state() == NavState::Holding) sm_.handle(NavEvent::GoalLost);
  status_.sensitivity = conservativeSensitivity();
  return handleSpaceMove(to, phase, syncedSpeeds(from, to, phase));
}

MotionCommand Navigator::stepJog(double /*now_s*/) {
  const model::HandlePosition from = robot_state_.position;
  const int i = static_cast<int>(jog_.axis);
  const double v = std::clamp(jog_.velocity_units_s, -limits_.max_speed_units_s[i], limits_.max_speed_units_s[i]);
  model::HandlePosition to = from;
  model::setHandleValue(to, jog_.axis, model::handleValue(from, jog_.axis) + v * params_.jog_chunk_s);
  to = limits_.clampToRange(to);
  if (std::abs(model::handleValue(to, jog_.axis) - model::handleValue(from, jog_.axis)) <
      robot_.axis(jog_.axis).unitsPerStep()) {
    if (sm_.state() == NavState::Navigating) sm_.handle(NavEvent::GoalReached);
    return MotionCommand::none();
  }
  if (sm_.state() == NavState::Holding) sm_.handle(NavEvent::GoalLost);
  std::array<int, 3> phase{-1, -1, -1};
  phase[i] = 0;
  std::array<double, 3> speed{};
  for (int k = 0; k < 3; ++k) speed[k] = limits_.max_speed_units_s[k];
  speed[i] = std::max(std::abs(v), limits_.max_speed_units_s[i] * limits_.min_speed_units_fraction);
  status_.sensitivity = conservativeSensitivity();
  return handleSpaceMove(to, phase, speed);
}

MotionCommand Navigator::stepUndo(double now_s) {
  if (sm_.state() == NavState::Holding) return MotionCommand::none();
  if (undo_index_ >= undo_plan_.size()) {
    sm_.handle(NavEvent::GoalReached);
    status_.reached_at_s = now_s;
    journal_.mark(robot_state_.position);
    status_.message = "undo complete";
    return MotionCommand::none();
  }
  const UndoStep s = undo_plan_[undo_index_++];
  MotionCommand c = handleSpaceMove(s.target, s.phase, syncedSpeeds(robot_state_.position, s.target, s.phase));
  move_is_undo_ = true;
  status_.sensitivity = conservativeSensitivity();
  return c;
}

// ---- assisted -------------------------------------------------------------------------------

MotionCommand Navigator::stepAssisted(double now_s) {
  move_is_undo_ = false;
  const Eigen::Vector3d dp_tracker = assistedDisplacementTracker(assisted_, params_.assisted, now_s);
  if (dp_tracker.norm() == 0.0) {
    if (sm_.state() == NavState::Navigating) sm_.handle(NavEvent::GoalReached);
    return MotionCommand::none();
  }
  if (sm_.state() == NavState::Holding) sm_.handle(NavEvent::GoalLost);
  const WindowMean m = observer_.mean(now_s - 0.15, now_s);
  if (m.samples == 0) return MotionCommand::none();
  const auto q = estimateJoints(m.tip_F, false);
  if (!q) return MotionCommand::none();
  const Eigen::Vector3d p_d = clampToWorkspace(m.tip_F + observer_.trackerVectorInF(dp_tracker), params_.workspace_radius_mm);
  const DlsStep task = controller_.taskStep(*q, m.tip_F, p_d);  // (2.18) with K_T
  if (!task.finite) return MotionCommand::none();
  const Eigen::Vector3d dq_cmd = params_.gains.joint_gain * task.delta_q;
  const model::HandlePosition from = robot_state_.position;
  const model::HandlePosition to = limits_.clampToRange(CascadedController::handleTarget(maps_, dq_cmd));
  const auto phase = axisPhases(from, to, AxisScheduling::Simultaneous,
                                {model::Axis::Twist, model::Axis::Knob, model::Axis::Travel});
  model::ShaftJoints q_to = *q;
  q_to.d1_mm += dq_cmd.x();
  q_to.theta2_rad += dq_cmd.y();
  q_to.theta3_rad += dq_cmd.z();
  status_.sensitivity = sensitivityAt({*q, q_to}, {from, to});
  move_delta_q_ = dq_cmd;
  return handleSpaceMove(to, phase, syncedSpeeds(from, to, phase));
}

double Navigator::observationStart(double now_s, double T) const {
  // Frames taken after the last move describe the shaft. Those taken before the goal was given
  // describe it too, and the target as well, if nothing moved in them: the robot was at rest
  // (no move ended within the last heart cycle), the reference coil made no step the heartbeat
  // cannot make, and tip and coil stayed within what the heartbeat moves them (an operator
  // carrying the coil to a new place moves it by far more). Then the first decision of a task
  // reads a full cycle at once instead of planning its long first move from a fraction of one.
  // Only for that coarse first move: a coil moved by less than the guards can tell apart from
  // the heartbeat (a few mm) would make a stale look say "arrived", so a target within the
  // coarse zone is always judged from frames taken after the goal.
  const double since_goal = std::max(move_done_s_, task_started_s_);
  const double earliest = std::max(move_done_s_, task_started_s_ - T);
  const double look_back = observer_.referenceSteadySince(earliest, now_s, kReferenceJumpMm);
  if (!(look_back < since_goal)) return since_goal;
  const WindowMean m = observer_.mean(look_back, now_s);
  if (m.samples < static_cast<int>(0.6 * (now_s - look_back) * params_.frame_rate_hz)) return since_goal;
  if (m.tip_spread_mm > kRestingSpreadMm || m.reference_spread_mm > kRestingSpreadMm) return since_goal;
  Eigen::Vector3d target;
  if (!targetMean(m, target)) return since_goal;
  const double nearest_goal_mm = (target - m.tip_F).norm() - params_.reference_standoff_mm - params_.precontact_mm;
  if (!(nearest_goal_mm > params_.coarse_zone_mm)) return since_goal;
  return look_back;
}

// ---- automatic: holding -----------------------------------------------------------------------

void Navigator::holdAutomatic(double now_s) {
  const double T = heartPeriod(now_s);
  if (now_s - std::max(move_done_s_, task_started_s_) < T) return;
  const WindowMean m = observer_.mean(now_s - T, now_s);
  if (m.samples < static_cast<int>(0.6 * T * params_.frame_rate_hz)) return;
  Eigen::Vector3d target;
  if (!targetMean(m, target)) return;
  const Eigen::Vector3d goal = goalFrom(m.tip_F, target);
  const double d = (goal - m.tip_F).norm();
  status_.tip_F = m.tip_F;
  status_.goal_F = goal;
  status_.distance_mm = d;
  if (d > params_.hold_tolerance_mm) {
    sm_.handle(NavEvent::GoalLost);
    status_.reached_at_s = -1.0;
    status_.message = "holding: tip drifted, correcting";
  }
}

// ---- automatic: the thesis controller (Alg 3.4) ---------------------------------------------

MotionCommand Navigator::stepBaseline(double now_s) {
  move_is_undo_ = false;
  // Alg 3.4 reads the filtered state once the robot is ready and the moving average holds only
  // frames taken after the move.
  const double settle = params_.filter_window / params_.frame_rate_hz;
  if (now_s - move_done_s_ < settle || baseline_last_sample_s_ < move_done_s_) return MotionCommand::none();
  if (baseline_tip_filter_.filled() < params_.filter_window) return MotionCommand::none();
  const Eigen::Vector3d tip = baseline_tip_;
  Eigen::Vector3d target;
  if (auto_goal_.source == TargetSource::ReferenceSensor) {
    if (!baseline_has_ref_) return MotionCommand::none();
    target = baseline_ref_;
  } else {
    target = observer_.trackerPointInF(auto_goal_.target_tracker_mm);
  }
  target = clampToWorkspace(target, params_.workspace_radius_mm);
  status_.tip_F = tip;
  status_.goal_F = target;
  status_.distance_mm = (target - tip).norm();

  // Lines 1–2: the straight path, cut into steps (re-planned if the target moved a step away).
  if (!plan_started_ || (step_planner_.target() - target).norm() > params_.step_mm) {
    step_planner_.plan(tip, target);
    plan_started_ = true;
  }
  // Filtered key positions (tracker frame) for (3.3)–(3.6).
  ShaftObservation obs_now;
  obs_now.o1_tracker_mm = baseline_o1_;
  obs_now.o4_tracker_mm = baseline_o4_;
  obs_now.o6_tracker_mm = observer_.latest()->observation.o6_tracker_mm;
  obs_now.R_tracker_base = baseline_R_;

  if (inner_active_) {
    // Lines 9–13: the joint-space loop on the measured joint changes since it began.
    const JointDeltas dq = jointDeltas(inner_start_obs_, obs_now);
    const Eigen::Vector3d dq_a = dq.valid ? Eigen::Vector3d(dq.delta_d1_mm, dq.delta_theta2_rad, dq.delta_theta3_rad)
                                          : Eigen::Vector3d::Zero();
    const Eigen::Vector3d e = inner_delta_q_d_ - dq_a;
    if (e.cwiseAbs().maxCoeff() <= params_.epsilon_q || inner_iterations_ >= params_.max_inner_iterations) {
      inner_active_ = false;
    } else {
      const Eigen::Vector3d dq_cmd = controller_.jointStep(inner_delta_q_d_, dq_a);
      // δq_handle of line 11 is applied from the handle pose at which this loop began plus what
      // the loop has already actuated: the handle is moved by K_handle·K_J·e each time.
      const model::HandlePosition from = robot_state_.position;
      const model::HandlePosition to =
          limits_.clampToRange(CascadedController::handleTargetLinear(from, params_.actuation, dq_cmd));
      const auto phase = axisPhases(from, to, AxisScheduling::Sequential,
                                    {model::Axis::Knob, model::Axis::Twist, model::Axis::Travel});
      ++inner_iterations_;
      model::ShaftJoints q_to = q_est_;
      q_to.d1_mm += dq_cmd.x();
      q_to.theta2_rad += dq_cmd.y();
      q_to.theta3_rad += dq_cmd.z();
      status_.sensitivity = sensitivityAt({q_est_, q_to}, {from, to});
      move_delta_q_ += dq_cmd;
      if (phase[0] < 0 && phase[1] < 0 && phase[2] < 0) {
        inner_active_ = false;
      } else {
        return handleSpaceMove(to, phase, syncedSpeeds(from, to, phase));
      }
    }
  }

  // Lines 4–7: the task-space loop.
  Eigen::Vector3d p_d = step_planner_.desired();
  double err = (p_d - tip).norm();
  while (err <= params_.epsilon_p_mm) {
    if (step_planner_.onLastStep()) {
      sm_.handle(NavEvent::GoalReached);
      status_.reached_at_s = now_s;
      return MotionCommand::none();
    }
    step_planner_.advance();
    p_d = step_planner_.desired();
    err = (p_d - tip).norm();
  }
  // "Stops robotic manipulation when the tip configuration does not change after multiple
  // attempts" (§5.5): no recovery in the thesis controller.
  if (last_distance_mm_ >= 0.0) {
    const double dist = (target - tip).norm();
    const StallVerdict v = stall_.update({move_expected_progress_mm_, last_distance_mm_ - dist});
    if (v != StallVerdict::Progressing) {
      sm_.handle(NavEvent::StallConfirmed);
      status_.message = "baseline: the tip stopped moving (stalled)";
      return MotionCommand::none();
    }
  }
  const auto q = estimateJoints(tip, false);
  if (!q) return MotionCommand::none();
  const DlsStep task = controller_.taskStep(*q, tip, p_d);
  if (!task.finite) return MotionCommand::none();
  inner_delta_q_d_ = task.delta_q;
  inner_start_obs_ = obs_now;
  inner_active_ = true;
  inner_iterations_ = 0;
  controller_.resetIntegral();
  last_distance_mm_ = (target - tip).norm();
  const Eigen::Vector3d p_pred = tip + model::positionJacobian(catheter_, *q) * task.delta_q;
  move_expected_progress_mm_ = last_distance_mm_ - (target - p_pred).norm();
  // The first joint-space iteration follows at once (δq_a = 0).
  const Eigen::Vector3d dq_cmd = controller_.jointStep(inner_delta_q_d_, Eigen::Vector3d::Zero());
  const model::HandlePosition from = robot_state_.position;
  const model::HandlePosition to = limits_.clampToRange(CascadedController::handleTargetLinear(from, params_.actuation, dq_cmd));
  const auto phase = axisPhases(from, to, AxisScheduling::Sequential,
                                {model::Axis::Knob, model::Axis::Twist, model::Axis::Travel});
  ++inner_iterations_;
  model::ShaftJoints q_to = *q;
  q_to.d1_mm += dq_cmd.x();
  q_to.theta2_rad += dq_cmd.y();
  q_to.theta3_rad += dq_cmd.z();
  status_.sensitivity = sensitivityAt({*q, q_to}, {from, to});
  move_delta_q_ = dq_cmd;
  return handleSpaceMove(to, phase, syncedSpeeds(from, to, phase));
}

// ---- automatic: CathNav -------------------------------------------------------------------------

MotionCommand Navigator::stepCathNav(double now_s) {
  move_is_undo_ = false;
  const double T = heartPeriod(now_s);
  status_.heart_period_s = T;
  const double rate = params_.frame_rate_hz;
  const double window_start = observationStart(now_s, T) + 0.5 / rate;
  const double since = now_s - window_start;
  if (since < std::min(params_.coarse_settle_s, T)) return MotionCommand::none();
  const bool full = since >= T;
  const WindowMean m = observer_.mean(full ? now_s - T : window_start, now_s);
  const double span = full ? T : since;
  if (m.samples < std::max(2, static_cast<int>(0.6 * span * rate))) return MotionCommand::none();
  Eigen::Vector3d target;
  if (!targetMean(m, target)) return MotionCommand::none();
  const Eigen::Vector3d tip = m.tip_F;
  const bool tissue = auto_goal_.on_tissue;
  if (approach_dir_F_.norm() < 0.5 && (target - tip).norm() > 1e-6) {
    // The approach line. On tissue, the reference coil lies on the wall with its axis in the
    // tangent plane, so the part of the line normal to the coil axis estimates the wall normal:
    // approaching along it makes the tip touch where the coil is, not beside it.
    Eigen::Vector3d u = (target - tip).normalized();
    if (tissue && auto_goal_.source == TargetSource::ReferenceSensor && m.reference_axis_F.norm() > 0.5) {
      const Eigen::Vector3d a = m.reference_axis_F;
      const Eigen::Vector3d n = u - u.dot(a) * a;
      if (n.norm() > 0.5) u = n.normalized();
    }
    approach_dir_F_ = u;
  }
  // Targets on tissue are approached in two stages: first, in free space, a point precontact_mm
  // in front of the final one (lateral errors are corrected where nothing holds the tip), then
  // along the approach normal until the tip touches. Touching by the beat needs the reference
  // coil's beat: a typed point on tissue has none and is approached directly, as without it.
  const double precontact =
      params_.touch_by_band && auto_goal_.source != TargetSource::ReferenceSensor ? 0.0 : params_.precontact_mm;
  const Eigen::Vector3d final_goal = goalFrom(tip, target);
  const Eigen::Vector3d lined_up = final_goal - precontact * approach_dir_F_;
  const double d_final = (final_goal - tip).norm();
  Eigen::Vector3d goal = tissue && approach_stage_ == 0 ? lined_up : final_goal;
  double d = (goal - tip).norm();
  // A quick look is enough to decide on another coarse move; arrival needs a full heart cycle.
  if (!full && d <= params_.coarse_zone_mm) return MotionCommand::none();
  status_.tip_F = tip;
  status_.goal_F = goal;
  status_.distance_mm = d_final;
  status_.contact_band_low_mm = status_.contact_band_high_mm = status_.contact_level_mm = kNaN;
  status_.wall_contact = WallContact::Unknown;
  status_.wall_clearance_mm = kNaN;
  if (tissue && full && auto_goal_.source == TargetSource::ReferenceSensor && approach_dir_F_.norm() > 0.5) {
    // The band of the tip's motion against the coil along the wall normal over the last beat,
    // and the touch level on that axis (the goal). The free tip's band moves with the handle;
    // the wall cuts it off at the touch level.
    const Eigen::Vector3d n = approach_dir_F_.normalized();
    const ShaftObserver::RelativeBand band = observer_.relativeBand(now_s - T, now_s, n, 5, 0.1);
    if (band.samples >= 10) {
      const double lo = band.low_mm, hi = band.high_mm, lvl = (final_goal - target).dot(n);
      status_.contact_band_low_mm = lo;
      status_.contact_band_high_mm = hi;
      status_.contact_level_mm = lvl;
      // On the wall: the band reaches the touch level and is cut short there (narrower than
      // the band last seen clear of the wall, or narrow outright).
      const double width = hi - lo;
      const double tol = 0.5 * params_.touch_band_mm;
      const bool clipped = width <= params_.touch_band_mm || (std::isfinite(free_band_mm_) && width <= free_band_mm_ - tol);
      if (hi >= lvl - tol && clipped) {
        status_.wall_contact = width <= params_.touch_band_mm ? WallContact::AllBeat : WallContact::TopOfBeat;
        status_.wall_clearance_mm = 0.0;
      } else {
        status_.wall_contact = WallContact::Clear;
        status_.wall_clearance_mm = std::max(0.0, lvl - hi);
        free_band_mm_ = width;
      }
    }
  }

  StallVerdict verdict = StallVerdict::Progressing;
  bool no_progress = false;
  if (move_forward_ && last_distance_mm_ >= 0.0) {
    move_forward_ = false;
    const double progress = last_distance_mm_ - d;
    no_progress = move_expected_progress_mm_ >= params_.stall.min_expected_mm &&
                  progress < params_.stall.min_progress_ratio * move_expected_progress_mm_;
    verdict = stall_.update({move_expected_progress_mm_, progress});
    if (verdict == StallVerdict::Progressing && progress > 0.0) progress_poses_.push_back(robot_state_.position);
  }
  auto arrive = [&](const char* why) {
    sm_.handle(NavEvent::GoalReached);
    status_.reached_at_s = now_s;
    if (why) status_.message = why;
    last_distance_mm_ = d;
    return MotionCommand::none();
  };
  const bool by_band = tissue && params_.touch_by_band && std::isfinite(status_.contact_band_low_mm);
  bool touch_move = false;  // its depth comes from the band: not under-relaxed below
  if (by_band) {
    // Touching by the beat: [lo, hi] the band along the wall normal n, lvl the touch level.
    const Eigen::Vector3d n = approach_dir_F_.normalized();
    const double lo = status_.contact_band_low_mm, hi = status_.contact_band_high_mm, lvl = status_.contact_level_mm;
    const bool on_wall = status_.wall_contact == WallContact::AllBeat || status_.wall_contact == WallContact::TopOfBeat;
    const Eigen::Vector3d e = final_goal - tip;
    const Eigen::Vector3d e_t = e - e.dot(n) * n;
    const double side_tolerance =
        fine_moves_ >= params_.max_fine_moves ? params_.contact_tolerance_mm : params_.touch_side_tolerance_mm;
    if (on_wall && e_t.norm() <= side_tolerance) return arrive("touching the target");
    if (on_wall) {
      // Beside the target on the wall: slide along it, lifted off a little so the shaft is not
      // pressed harder while the tip is dragged.
      goal = tip + e_t - params_.touch_lift_mm * n;
    } else if (e_t.norm() <= params_.stage_tolerance_mm && lvl - hi <= 2.0 * params_.precontact_mm) {
      // Lined up (sideways, and in front of the wall, not across the chamber): in until the
      // lowest point of the beat reaches the touch level plus the margin, so the tip stays on
      // the wall the whole beat and no deeper than that needs, or until the highest point
      // reaches the cap, whichever is less. The heart swings the push by the beat's width, so
      // where that width exceeds the cap the tip touches for part of the beat only.
      goal = tip + e_t + std::min(lvl - lo + params_.touch_margin_mm, lvl + params_.touch_push_cap_mm - hi) * n;
      touch_move = true;
    } else {
      // Off to the side: line up with the whole beat precontact_mm clear of the wall.
      goal = tip + e_t + (lvl - params_.precontact_mm - hi) * n;
    }
    d = (goal - tip).norm();
    status_.goal_F = goal;
    verdict = StallVerdict::Progressing;
    no_progress = false;
  }
  if (full && !by_band && d_final <= params_.arrival_tolerance_mm) return arrive(nullptr);
  // Fine corrections are bounded: after max_fine_moves of them a tip within the contact
  // tolerance is taken as arrived (the remaining error is play and tracker noise, not distance).
  // In free space nothing holds the tip short of the goal, so only half of the relaxation applies.
  const double relaxed = tissue ? params_.contact_tolerance_mm
                                : 0.5 * (params_.arrival_tolerance_mm + params_.contact_tolerance_mm);
  if (full && fine_moves_ >= params_.max_fine_moves && d_final <= relaxed) {
    return arrive("arrived within the relaxed tolerance");
  }
  if (tissue && full && no_progress && !by_band) {
    // The tip stopped following: it touches the wall. Close to the target that is arrival;
    // beside it, lift off and line up again in free space.
    if (d_final <= params_.contact_tolerance_mm) return arrive("touching the target");
    if (approach_stage_ == 1 && precontact > 0.0) {
      approach_stage_ = 0;
      goal = lined_up;
      d = (goal - tip).norm();
      verdict = StallVerdict::Progressing;
    } else {
      // Touching beside the target: correct along the wall only, lifted off it a little, so the
      // shaft is not pressed harder into the wall while the tip slides.
      const Eigen::Vector3d e = final_goal - tip;
      goal = tip + (e - e.dot(approach_dir_F_) * approach_dir_F_) - params_.contact_tolerance_mm * approach_dir_F_;
      d = (goal - tip).norm();
    }
  }
  if (tissue && !by_band && precontact > 0.0 && approach_stage_ == 0 && full && d <= params_.stage_tolerance_mm) {
    // Lined up in front of the target: the final approach starts from this same measurement.
    approach_stage_ = 1;
    goal = final_goal;
    d = d_final;
    status_.goal_F = goal;
    verdict = StallVerdict::Progressing;
  }
  if (verdict == StallVerdict::Exhausted) {
    sm_.handle(NavEvent::StallConfirmed);
    status_.message = "stalled: the tip no longer follows the commands (recovery failed)";
    return MotionCommand::none();
  }
  if (verdict == StallVerdict::Stalled) return recoveryMove(now_s);

  const model::ShaftJoints q_before = q_est_;
  const bool had_estimate = estimate_valid_;
  const auto q = estimateJoints(tip, false, m.tip_F - m.o4_F);
  if (!q) return MotionCommand::none();
  identify(*q);
  identifyTravel(m);
  if (length_id_ && (!tissue || d_final > params_.coarse_zone_mm)) {
    // Only looks away from a wall target: in contact the wall bends the section and its chord
    // is not the free shaft's. F's origin is O1, so |o4_F| is the chord.
    length_id_->addLook(m.o4_F.norm(), q->theta3_rad);
    const double L = length_id_->lengthMm();
    if (std::isfinite(L)) catheter_.bending_length_mm = L;
  }
  reportIdentified();
  if (!plane_known_ && probes_ < kMaxProbes && std::abs(model::kHalfPi - q->theta3_rad) < params_.straight_shaft_deg * kDegToRad) {
    return probeMove();
  }
  if (had_estimate && last_cmd_valid_) {
    // Joint-space PI (fig 3.14): what the last move was meant to do minus what it did. The
    // handle maps are open-loop; play they do not know about shows up here and is made up by
    // the integral term on the next move. d1 is not observed directly in F: it is the axial tip
    // motion the bending joints do not explain.
    Eigen::Vector3d dq_meas = q->asVector() - q_before.asVector();
    const Eigen::Vector3d dtip = tip - last_cmd_tip_F_;
    const Eigen::Matrix3d J = model::positionJacobian(catheter_, q_before);
    dq_meas.x() = (dtip - J.col(1) * dq_meas.y() - J.col(2) * dq_meas.z()).z();
    controller_.jointStep(last_cmd_dq_, dq_meas);
  }
  const double last_progress = last_distance_mm_ >= 0.0 ? last_distance_mm_ - d : 0.0;
  const bool held = tissue && d <= params_.coarse_zone_mm && last_fine_expected_mm_ > kMinJudgedFineMm &&
                    last_progress < kHeldProgressRatio * last_fine_expected_mm_;
  last_distance_mm_ = d;
  double max_move = recovering_ ? 0.5 * params_.max_move_mm : params_.max_move_mm;
  if (tissue && approach_stage_ == 1) max_move = std::min(max_move, precontact + params_.contact_tolerance_mm);
  // Close to the goal the corrections are under-relaxed (K_T < 1 of fig 3.14): the tip then
  // approaches from one side and the axes do not reverse, so their backlash does not matter.
  const double gain = d <= params_.coarse_zone_mm && !touch_move ? params_.fine_task_gain : 1.0;
  if (d <= params_.coarse_zone_mm) ++fine_moves_;
  Eigen::Vector3d step = (goal - tip) * std::min(gain, max_move / std::max(d, 1e-9));
  if (held && approach_dir_F_.norm() > 0.5) {
    // The approach normal stands for the wall's: the part of the step along it is left alone.
    const Eigen::Vector3d n = approach_dir_F_.normalized();
    const Eigen::Vector3d normal = step.dot(n) * n;
    step = normal + kStictionBoost * (step - normal);
  }
  const Eigen::Vector3d p_d = clampToWorkspace(tip + step, params_.workspace_radius_mm);
  move_expected_progress_mm_ = d - (goal - p_d).norm();
  // What this correction was meant to achieve without the boost: the next decision judges it.
  last_fine_expected_mm_ = d <= params_.coarse_zone_mm ? d - (goal - (tip + (goal - tip) * gain)).norm() : 0.0;
  return cathnavMove(*q, tip, p_d, now_s);
}

MotionCommand Navigator::cathnavMove(const model::ShaftJoints& q_a, const Eigen::Vector3d& tip_F,
                                     const Eigen::Vector3d& p_d_F, double /*now_s*/) {
  IkOptions ik = params_.ik;
  // The model does not explain the measured tip exactly (its L and d7 are nominal, the shaft is
  // bent by flow and pressure): the fit leaves a residual r = tip − p(q_a). Solving p(q) = p_d
  // would leave r uncorrected for ever; the model is asked for the displacement instead,
  // p(q) = p_d − r, so a constant model error does not stop the tip short of the goal. Only a
  // model-sized residual is corrected: a larger one means the fit is poor (a tip held by
  // anatomy), and if the corrected set point has no reachable handle pose the uncorrected one is
  // planned instead.
  Eigen::Vector3d residual_F = tip_F - model::tipPosition(catheter_, q_a);
  if (!residual_F.allFinite()) residual_F.setZero();
  if (residual_F.norm() > kMaxCorrectedResidualMm) residual_F *= kMaxCorrectedResidualMm / residual_F.norm();
  const model::HandlePosition from = robot_state_.position;
  double best_cost = std::numeric_limits<double>::infinity();
  model::ShaftJoints best_q = q_a;
  std::string why = "no reachable handle pose for the next set point";
  for (int attempt = 0; attempt < 2 && !std::isfinite(best_cost); ++attempt) {
    const Eigen::Vector3d p_model_F = attempt == 0 ? Eigen::Vector3d(p_d_F - residual_F) : p_d_F;
    if (attempt == 1 && residual_F.isZero()) break;
    IkResult sol = solveIk(catheter_, p_model_F, q_a, ik);
    if (sol.status == SolverStatus::Failed) {
      why = std::string("IK failed: ") + sol.message;
      continue;
    }
    {
      // Near a straight shaft θ2 is poorly observed and hardly moves the tip: if the set point
      // is reachable without turning the handle, do not turn it (a turn there is mostly
      // estimation noise, and every reversal costs the twist backlash).
      IkOptions fixed = ik;
      fixed.bounds.theta2_min_rad = q_a.theta2_rad - 1e-6;
      fixed.bounds.theta2_max_rad = q_a.theta2_rad + 1e-6;
      const IkResult no_twist = solveIk(catheter_, p_model_F, q_a, fixed);
      if (no_twist.status != SolverStatus::Failed && no_twist.residual_mm <= 0.5 * params_.arrival_tolerance_mm) sol = no_twist;
    }
    // Of the equivalent joint solutions (the mirror bend, whole turns of twist) take the one the
    // handle reaches soonest; the maps add dead zone and backlash to each.
    for (int mirror = 0; mirror < 2; ++mirror) {
      model::ShaftJoints base = mirror ? model::mirrorConfiguration(sol.q) : sol.q;
      if (base.theta3_rad < model::kMinPhysicalTheta3 || base.theta3_rad > model::kMaxPhysicalTheta3) continue;
      for (int turns = -1; turns <= 1; ++turns) {
        model::ShaftJoints c = base;
        c.theta2_rad = q_a.theta2_rad + wrapToPi(base.theta2_rad - q_a.theta2_rad) + 2.0 * kPi * turns;
        const Eigen::Vector3d dq = c.asVector() - q_a.asVector();
        const Eigen::Vector3d dq_cmd = params_.gains.joint_gain * dq;
        const model::HandlePosition h = CascadedController::handleTarget(maps_, dq_cmd);
        if (!h.asVector().allFinite() || !limits_.inRange(h)) continue;
        double cost = 0.0;
        for (auto a : model::kAllAxes) {
          cost = std::max(cost, std::abs(model::handleValue(h, a) - model::handleValue(from, a)) /
                                    limits_.max_speed_units_s[static_cast<int>(a)]);
        }
        // A small bend stays on the side the knob is on. Crossing to the mirror takes the knob
        // through the whole dead zone and its reversal play, which the maps know only roughly:
        // near a straight shaft the chooser otherwise flipped sides every move, the tip jumping
        // between a straight and an over-bent shaft. Such a candidate is taken only when no
        // same-side one is in range. A large bend on the other side is another pose the maps
        // reach well; forcing half a turn of twist instead made the live low-RA approach stall.
        // Random protocol, seeds 1–24: 2289 of 2400 without the rule, 2312 with it for any bend,
        // 2323 with it for bends under 10°.
        if (std::abs(from.knob_deg) > 0.5 * maps_.knob().params().dead_zone_deg && h.knob_deg * from.knob_deg < 0.0 &&
            std::abs(model::kHalfPi - c.theta3_rad) < kOtherBendSideMaxDeflectionRad) {
          cost += kOtherBendSidePenalty_s;
        }
        if (cost < best_cost) {
          best_cost = cost;
          best_q = c;
        }
      }
    }
  }
  if (!std::isfinite(best_cost)) {
    status_.message = why;
    return MotionCommand::none();
  }
  const Eigen::Vector3d dq = best_q.asVector() - q_a.asVector();
  // K_J on the new joint error plus K_I times the accumulated shortfall of earlier moves, the
  // latter only for joints still moving the same way (after a reversal the maps' backlash model
  // takes over and an old shortfall would overshoot).
  // Never toward tissue: against a wall the shortfall is the wall, and integrating it would push.
  Eigen::Vector3d dq_cmd = params_.gains.joint_gain * dq;
  for (int j = 0; j < 3 && !auto_goal_.on_tissue; ++j) {
    const double acc = controller_.integral()(j);
    if (acc * dq(j) > 0.0) dq_cmd(j) += params_.gains.joint_integral_gain * acc;
  }
  last_cmd_dq_ = dq_cmd;
  last_cmd_tip_F_ = tip_F;
  last_cmd_valid_ = true;
  const model::HandlePosition to = limits_.clampToRange(CascadedController::handleTarget(maps_, dq_cmd));
  // Pull back before turning, turn before pushing in: the shaft clears the wall on the way.
  const bool retract = to.travel_mm < from.travel_mm;
  const std::array<model::Axis, 3> order = retract ? std::array<model::Axis, 3>{model::Axis::Travel, model::Axis::Knob, model::Axis::Twist}
                                                   : std::array<model::Axis, 3>{model::Axis::Twist, model::Axis::Knob, model::Axis::Travel};
  const auto phase = axisPhases(from, to, AxisScheduling::Simultaneous, order);
  status_.sensitivity = sensitivityAt({q_a, best_q}, {from, to});
  move_delta_q_ = dq;
  move_forward_ = true;
  return quickestMove(from, to, phase);
}

MotionCommand Navigator::probeMove() {
  // A straight shaft shows no bending plane, and none has been seen yet: a move planned now
  // would bend the shaft in a guessed plane, often away from the target and into the wall (a
  // task started on a straight shaft, 2026-12-22). The knob alone bends the shaft a little, on
  // the side it is on; the next estimate then registers the plane against the twist map.
  ++probes_;
  const model::HandlePosition from = robot_state_.position;
  model::HandlePosition to = from;
  const double side = from.knob_deg >= 0.0 ? 1.0 : -1.0;
  to.knob_deg = maps_.knob().knobForTheta3(model::kHalfPi - side * kProbeBendRad);
  to = limits_.clampToRange(to);
  const auto phase = axisPhases(from, to, AxisScheduling::Simultaneous,
                                {model::Axis::Knob, model::Axis::Twist, model::Axis::Travel});
  status_.sensitivity = conservativeSensitivity();
  status_.message = "probing the bending plane";
  move_forward_ = false;
  last_cmd_valid_ = false;
  last_distance_mm_ = -1.0;
  move_delta_q_ = Eigen::Vector3d(0.0, 0.0, -side * kProbeBendRad);
  return handleSpaceMove(to, phase, syncedSpeeds(from, to, phase));
}

MotionCommand Navigator::recoveryMove(double now_s) {
  // Back off: return to the last pose from which the tip still made progress (or stay), and pull
  // the catheter back along the shaft; then re-approach in shorter moves.
  (void)now_s;
  stall_.recoveryStarted();
  recovering_ = true;
  move_forward_ = false;
  const model::HandlePosition from = robot_state_.position;
  model::HandlePosition to = progress_poses_.empty() ? from : progress_poses_.front();
  to.travel_mm = std::min(to.travel_mm, from.travel_mm) - params_.stall_backoff_mm / maps_.translation().params().slope;
  to = limits_.clampToRange(to);
  const auto phase = axisPhases(from, to, AxisScheduling::Simultaneous,
                                {model::Axis::Travel, model::Axis::Knob, model::Axis::Twist});
  // The tip-speed bound from the bends at both ends of the way back, as the maps see them and as
  // the last estimate saw the shaft: the worst-case bend (conservativeSensitivity) paced a 230°
  // turn of a nearly straight shaft at 19°/s, 12 s of a near-axis trial (random seed 1, trial 76).
  HandleActuation at_target = maps_;
  at_target.update(to);
  std::vector<model::ShaftJoints> path{maps_.shaft(), at_target.shaft()};
  if (estimate_valid_) path.push_back(q_est_);
  status_.sensitivity = sensitivityAt(path, {});  // the maps' ends are in `path` already
  status_.message = "stall: backing off and re-approaching";
  last_distance_mm_ = -1.0;
  move_delta_q_.setZero();
  estimate_valid_ = false;  // contact deformed the shaft: estimate afresh after the back-off
  last_cmd_valid_ = false;
  controller_.resetIntegral();
  return handleSpaceMove(to, phase, syncedSpeeds(from, to, phase));
}

}  // namespace cathnav::control
