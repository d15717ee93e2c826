#pragma once
// Shared fixtures of the navigator tests: the thesis robot (tables 3.1/3.2) as the shipped
// config describes it, navigator parameters close to config/cathnav.toml, and a small kinematic
// "fake cath lab" (no heart, no wall unless asked) that closes the loop in virtual time without
// the sim layer: the control tests stay free of the layers above control.
#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Geometry>

#include "cathnav/control/actuation.hpp"
#include "cathnav/control/navigator.hpp"
#include "cathnav/model/kinematics.hpp"
#include "cathnav/model/robot.hpp"

namespace cathnav::navtest {

inline model::RobotParams thesisRobot() {
  model::RobotParams r;
  auto& travel = r.axis(model::Axis::Travel);
  travel.vxm_unit = 0;
  travel.vxm_motor = 1;
  travel.units_per_rev = 10.16;
  travel.min_units = 0.0;
  travel.max_units = 254.0;
  travel.max_speed_units_s = 67.0;
  auto& twist = r.axis(model::Axis::Twist);
  twist.vxm_unit = 0;
  twist.vxm_motor = 2;
  twist.units_per_rev = 20.0;
  twist.min_units = -540.0;
  twist.max_units = 540.0;
  twist.max_speed_units_s = 200.0;
  auto& knob = r.axis(model::Axis::Knob);
  knob.vxm_unit = 1;
  knob.vxm_motor = 3;
  knob.units_per_rev = 4.0;
  knob.min_units = -45.0;
  knob.max_units = 45.0;
  knob.max_speed_units_s = 40.2;
  return r;
}

inline control::ActuationParams nominalActuation() {
  control::ActuationParams a;
  a.translation = {1.0, 0.0, 0.0};
  a.twist = {1.0, 0.0, 0.0};
  a.knob = {2.5, 10.0, 1.0};
  return a;
}

inline control::NavigatorParams navParams(control::ControllerKind kind) {
  using namespace control;
  constexpr double kPi = 3.14159265358979323846;
  NavigatorParams p;
  p.kind = kind;
  const bool base = kind == ControllerKind::Baseline;
  p.gains.task_gain = base ? 0.5 : 1.0;
  p.gains.joint_gain = base ? 0.8 : 1.0;
  p.gains.joint_integral_gain = 0.0;
  p.gains.integral_limit = 1.0;
  p.gains.dls = {50.0, 200.0, 1.0};
  p.epsilon_p_mm = 1.0;
  p.epsilon_q = 0.02;
  p.max_inner_iterations = 3;
  p.step_mm = 2.0;
  p.max_tip_speed_mm_s = 20.0;
  p.workspace_radius_mm = 60.0;
  p.frame_rate_hz = 40.0;
  p.filter_window = 15;
  p.heart_rate_bpm = 80.0;
  p.grid = {1.0, -kPi / 2, kPi / 2};
  p.refine = {20, 0.05, 1e-6, 1e-3};
  p.ik.dls = {50.0, 200.0, 1.0};
  p.ik.bounds = {-60.0, 60.0, -20.0, 20.0, -kPi / 2, 3 * kPi / 2};
  p.ik.max_iterations = 50;
  p.ik.tolerance_mm = 0.05;
  p.ik.stall_improvement_mm = 1e-4;
  p.ik.max_restarts = 2;
  p.ik.damping_residual_scale_mm = 5.0;
  p.actuation = nominalActuation();
  p.identify_online = false;
  p.identification.rls = {0.98, 100.0, 1e4};
  p.identification.motion_threshold = 0.05;
  p.identification.engagement_threshold = 0.5;
  p.stall = {3, 0.5, 0.25, base ? 0 : 2};
  p.stall_backoff_mm = 5.0;
  p.arrival_tolerance_mm = 0.8;
  p.hold_tolerance_mm = 1.8;
  p.reference_standoff_mm = 0.8;
  p.precontact_mm = 0.0;
  p.stage_tolerance_mm = 1.2;
  p.contact_tolerance_mm = 1.6;
  p.coarse_zone_mm = 4.0;
  p.coarse_settle_s = 0.2;
  p.fine_task_gain = 0.75;
  p.max_fine_moves = 6;
  p.straight_shaft_deg = 3.0;
  p.max_move_mm = 40.0;
  p.stale_after_s = 0.1;
  p.tracker_fault_after_s = 1.0;
  p.max_rms_error = 1.0;
  p.move_timeout_s = 30.0;
  p.assisted.sensitivity_mm = 5.0;
  p.jog_chunk_s = 0.25;
  return p;
}

/// A kinematic cath lab: the nominal model is the truth (handle → joints through a
/// HandleActuation with `truth_maps`), the base frame is fixed, the reference coil is a point.
/// The robot runs each Move for as long as its phases need at their speeds, then reports it
/// complete; a Halt ends the running move where the axes are at that instant.
class FakeCathLab {
 public:
  explicit FakeCathLab(control::ActuationParams truth_maps = nominalActuation(),
                       model::HandlePosition start = {127.0, 0.0, 20.0})
      : truth_(truth_maps, start, control::MotionDirection::Positive), handle_(start), robot_(thesisRobot()) {
    truth_.update(start);
    T_tracker_base_.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
    T_tracker_base_.translation() = Eigen::Vector3d(10.0, -20.0, -200.0);
    reference_tracker_ = tipTracker();
  }

  static model::CalibrationVectors calibration() {
    model::CalibrationVectors v;
    v.v6_sensor = Eigen::Vector3d(0.0, 0.0, 5.0);
    return v;
  }
  static model::CatheterParams catheter() { return {50.0, 5.0, 1.17}; }
  const model::RobotParams& robot() const { return robot_; }

  double t() const { return t_; }
  const model::HandlePosition& handle() const { return handle_; }
  bool busy() const { return busy_; }
  model::ShaftJoints joints() const {
    model::ShaftJoints q = truth_.shaft();
    q.d1_mm = truth_.shaft().d1_mm - d1_offset_;
    return q;
  }

  /// The true catheter (default: the navigator's nominal model). A longer bending section
  /// than the model's makes the model unable to explain the measured tip exactly.
  void setTrueCatheter(const model::CatheterParams& c) { cat_ = c; }
  /// Places the reference coil at a tracker point / at the tip position for joints q.
  void setReferenceTracker(const Eigen::Vector3d& p) { reference_tracker_ = p; }
  /// The reference coil beats about its position: amplitude·sin(2π·rate/60·t) along `axis`
  /// (x unless given).
  void setReferenceBeat(double amplitude_mm, double rate_bpm, const Eigen::Vector3d& axis = Eigen::Vector3d::UnitX()) {
    reference_beat_mm_ = amplitude_mm;
    reference_beat_bpm_ = rate_bpm;
    reference_beat_axis_ = axis.normalized();
  }
  /// A flat wall the reference coil lies on, moving with its beat: the tip's centre stays
  /// `standoff_mm` in front of the coil's along the wall's outward normal `normal` (tracker
  /// frame). The shaft keeps its shape, shifted back by the part the wall does not let through
  /// (no friction); wallPush() is the most that part ever was (the plant's push proxy).
  void setWall(const Eigen::Vector3d& normal, double standoff_mm) {
    wall_ = true;
    wall_normal_ = normal.normalized();
    wall_standoff_mm_ = standoff_mm;
  }
  double wallPush() const { return wall_push_max_; }
  /// The push now (0 off the wall).
  double wallPushNow() const { return std::max(0.0, wallPenetration()); }
  /// The reference coil's orientation (its z is the coil axis; identity by default).
  void setReferenceOrientation(const Eigen::Quaterniond& q) { reference_orientation_ = q; }
  Eigen::Vector3d trackerPointFor(const model::ShaftJoints& q) const {
    return T_tracker_base_ * (model::tipPosition(cat_, q) + push_base_mm_);
  }
  void setReferenceValid(bool v) { reference_valid_ = v; }
  /// While set, the tip is stuck where it is (anatomy holds it): commands change the handle only.
  void freezeTip(bool frozen) {
    if (frozen && !frozen_) frozen_tip_ = tipTracker();  // where the tip is now, before it sticks
    frozen_ = frozen;
  }
  void setTrackerDelivering(bool on) { delivering_ = on; }
  /// A sideways push on the distal shaft that does not turn with it (flow drag, §4.3): the tip
  /// coil (O4 and O6) sits `offset_base_mm` (base frame) from where the joints put it.
  void setTipPush(const Eigen::Vector3d& offset_base_mm) { push_base_mm_ = offset_base_mm; }
  void setRobotFault(bool f) { fault_ = f; }
  /// While set, a running move never completes (a VXM that never sends its ready character).
  void setRobotFrozen(bool f) { frozen_robot_ = f; }

  Eigen::Vector3d tipTracker() const {
    if (frozen_) return frozen_tip_;
    return T_tracker_base_ * (model::tipPosition(cat_, joints()) + push_base_mm_) - wallPushNow() * wall_normal_;
  }
  Eigen::Vector3d referenceAt(double t) const {
    return reference_tracker_ + reference_beat_axis_ * reference_beat_mm_ * std::sin(2.0 * kPi * reference_beat_bpm_ / 60.0 * t);
  }

  control::TrackerFrame frame() const {
    control::TrackerFrame f;
    f.timestamp_s = t_;
    f.frame_number = frame_no_;
    if (!delivering_) {
      f.timestamp_s = last_delivered_t_;
      return f;
    }
    const model::ShaftJoints q = joints();
    auto& s1 = f.coil(control::TrackedCoil::Base);
    s1.valid = true;
    const Eigen::Vector3d o1 = T_tracker_base_ * Eigen::Vector3d(0, 0, q.d1_mm);
    s1.pose.position_mm = o1;
    s1.pose.orientation = Eigen::Quaterniond(T_tracker_base_.linear() * Eigen::AngleAxisd(q.theta2_rad, Eigen::Vector3d::UnitZ()));
    auto& s2 = f.coil(control::TrackedCoil::Tip);
    s2.valid = true;
    Eigen::Vector3d o4 = T_tracker_base_ * model::bendEndPosition(cat_, q);
    Eigen::Vector3d o6 = T_tracker_base_ * model::tipPosition(cat_, q);
    if (frozen_) {
      o4 += frozen_tip_ - o6;
      o6 = frozen_tip_;
    }
    o4 += T_tracker_base_.linear() * push_base_mm_;
    o6 += T_tracker_base_.linear() * push_base_mm_;
    if (!frozen_) {
      const double held = wallPushNow();
      o4 -= held * wall_normal_;
      o6 -= held * wall_normal_;
    }
    const Eigen::Vector3d z = (o6 - o4).normalized();
    Eigen::Vector3d x = z.unitOrthogonal();
    Eigen::Matrix3d R;
    R.col(0) = x;
    R.col(1) = z.cross(x);
    R.col(2) = z;
    s2.pose.position_mm = o4;
    s2.pose.orientation = Eigen::Quaterniond(R);
    auto& s3 = f.coil(control::TrackedCoil::Reference);
    s3.valid = reference_valid_;
    s3.pose.position_mm = referenceAt(t_);
    s3.pose.orientation = reference_orientation_;
    return f;
  }

  control::RobotState robotState() const {
    control::RobotState r;
    r.timestamp_s = t_;
    r.position = handle_;
    r.busy = busy_;
    r.fault = fault_;
    r.fault_reason = fault_ ? "injected" : "";
    r.completed_command_id = completed_id_;
    return r;
  }

  /// Accepts the navigator's output. Returns false for a Move sent while busy (a protocol
  /// violation the navigator must never commit).
  bool apply(const control::MotionCommand& c) {
    if (c.kind == control::MotionCommand::Kind::Halt) {
      ++halts_;
      last_halt_ = c.halt_kind;
      if (busy_) {
        handle_ = positionAt(t_);
        truth_.update(handle_);
        busy_ = false;
        completed_id_ = running_.id;
      }
      return true;
    }
    if (c.kind != control::MotionCommand::Kind::Move) return true;
    if (busy_) {
      ++violations_;
      return false;
    }
    moves_.push_back(c);
    running_ = c;
    move_start_ = handle_;
    move_t0_ = t_;
    // Each phase lasts as long as its slowest axis.
    phase_end_.clear();
    double t = t_;
    for (int p = 0; p < c.phaseCount(); ++p) {
      double dur = 0.0;
      for (int i = 0; i < 3; ++i) {
        if (c.phase[i] != p) continue;
        const double d = std::abs(c.target.asVector()(i) - handle_.asVector()(i));
        dur = std::max(dur, d / c.speed_units_s[i]);
      }
      t += dur + 0.02;  // + the program's transmission and the ready character
      phase_end_.push_back(t);
    }
    move_end_ = t;
    busy_ = true;
    return true;
  }

  /// Advances time by dt; the catheter follows the handle continuously through the phases.
  void advance(double dt) {
    t_ += dt;
    wall_push_max_ = std::max(wall_push_max_, wallPushNow());
    if (delivering_) {
      ++frame_no_;
      last_delivered_t_ = t_;
    }
    if (!busy_) return;
    handle_ = positionAt(t_);
    truth_.update(handle_);
    if (t_ >= move_end_ && !frozen_robot_) {
      handle_ = running_.target;
      truth_.update(handle_);
      busy_ = false;
      completed_id_ = running_.id;
    }
  }

  const std::vector<control::MotionCommand>& moves() const { return moves_; }
  int violations() const { return violations_; }
  int halts() const { return halts_; }
  control::HaltKind lastHalt() const { return last_halt_; }

 private:
  /// How far the free tip's centre is past where the wall lets it be (negative: in front).
  double wallPenetration() const {
    if (!wall_) return -1.0;
    const Eigen::Vector3d free_tip = T_tracker_base_ * (model::tipPosition(cat_, joints()) + push_base_mm_);
    return (free_tip - referenceAt(t_)).dot(wall_normal_) + wall_standoff_mm_;
  }
  model::HandlePosition positionAt(double t) const {
    model::HandlePosition h = move_start_;
    double phase_t0 = move_t0_;
    for (int p = 0; p < static_cast<int>(phase_end_.size()); ++p) {
      const double t1 = phase_end_[static_cast<std::size_t>(p)];
      const double f = t >= t1 ? 1.0 : std::max(0.0, (t - phase_t0) / (t1 - phase_t0));
      for (int i = 0; i < 3; ++i) {
        if (running_.phase[i] != p) continue;
        const double v = move_start_.asVector()(i) + f * (running_.target.asVector()(i) - move_start_.asVector()(i));
        model::setHandleValue(h, static_cast<model::Axis>(i), v);
      }
      if (t < t1) break;
      phase_t0 = t1;
    }
    return h;
  }

  model::CatheterParams cat_ = catheter();
  control::HandleActuation truth_;
  model::HandlePosition handle_;
  model::RobotParams robot_;
  double d1_offset_ = 127.0;  // d1 = 0 at travel 127 (translation slope 1, intercept 0)
  Eigen::Isometry3d T_tracker_base_ = Eigen::Isometry3d::Identity();
  Eigen::Vector3d reference_tracker_ = Eigen::Vector3d::Zero();
  double reference_beat_mm_ = 0.0;
  double reference_beat_bpm_ = 60.0;
  Eigen::Vector3d reference_beat_axis_ = Eigen::Vector3d::UnitX();
  bool wall_ = false;
  Eigen::Vector3d wall_normal_ = Eigen::Vector3d::UnitX();
  double wall_standoff_mm_ = 0.0;
  double wall_push_max_ = 0.0;
  Eigen::Quaterniond reference_orientation_ = Eigen::Quaterniond::Identity();
  bool reference_valid_ = true;
  bool frozen_ = false;
  Eigen::Vector3d frozen_tip_ = Eigen::Vector3d::Zero();
  bool delivering_ = true;
  bool fault_ = false;
  bool frozen_robot_ = false;
  double t_ = 0.0;
  double last_delivered_t_ = 0.0;
  std::uint32_t frame_no_ = 0;
  Eigen::Vector3d push_base_mm_ = Eigen::Vector3d::Zero();

  bool busy_ = false;
  control::MotionCommand running_;
  model::HandlePosition move_start_;
  double move_t0_ = 0.0;
  std::vector<double> phase_end_;
  double move_end_ = 0.0;
  std::uint64_t completed_id_ = 0;
  std::vector<control::MotionCommand> moves_;
  int violations_ = 0;
  int halts_ = 0;
  control::HaltKind last_halt_ = control::HaltKind::Kill;
};

/// One closed-loop cycle at 40 Hz: frame → navigator → fake robot.
inline control::MotionCommand cycle(FakeCathLab& lab, control::Navigator& nav, double dt = 0.025) {
  lab.advance(dt);
  const control::MotionCommand c = nav.step(lab.frame(), lab.robotState(), lab.t());
  lab.apply(c);
  return c;
}

}  // namespace cathnav::navtest
