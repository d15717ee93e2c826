// The virtual cath lab and the navigation benchmark (issue 4). See nav_bench.hpp.
#include "cathnav/app/nav_bench.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <iomanip>
#include <sstream>
#include <limits>
#include <random>
#include <stdexcept>

#include "cathnav/common/numbers.hpp"
#include "cathnav/control/estimation.hpp"
#include "cathnav/devices/vxm_protocol.hpp"
#include "cathnav/model/kinematics.hpp"
#include "cathnav/model/statistics.hpp"
#include "cathnav/sim/anatomy.hpp"

namespace cathnav::app {
namespace {

control::TrackedSensor toTracked(const sim::SimulatedSensorReading& r) {
  control::TrackedSensor s;
  s.valid = r.plugged_in && !r.missing && !r.out_of_volume;
  s.pose = r.pose;
  s.rms_error = r.rms_error;
  return s;
}

}  // namespace

// ---- the virtual cath lab -----------------------------------------------------------------------

VirtualCathLab::VirtualCathLab(const config::AppConfig& cfg, const sim::PlantParams& plant, std::uint64_t seed)
    : cfg_(cfg),
      plant_(plant, seed),
      vxm_(
          [&] {
            sim::VxmConfig c = sim::VxmConfig::forRobot(cfg.robot);
            c.baud = cfg.robot.vxm_baud;
            return c;
          }(),
          cfg.robot, sim::robotStages(cfg.robot, plant.start_handle), 0.0),
      power_on_handle_(plant.start_handle) {
  vxm_.feed("F", 0.0);  // on-line, no echo (the driver's first byte)
  stepPlant(0.0);
}

void VirtualCathLab::stepPlant(double t_s) {
  const model::HandlePosition h = vxm_.actualHandlePosition(t_s);
  plant_.advance(h, t_s);
  const sim::PlantTruth tr = plant_.truth();
  max_wall_push_mm_ = std::max(max_wall_push_mm_, tr.wall_push_mm);
  if (!cfg_.robot.withinLimits(h)) ++limit_violations_;
  // The free tip for the joints of now, in one fixed physiological state (the plant's at t = 0):
  // heartbeat and breathing are then the same for every sample and drop out of the differences,
  // at one shape evaluation per plant step that changed the joints (two, at the instant of each
  // sample, took 40 % of the benchmark's run time; sampling every 10 or 20 ms instead missed the
  // speed peaks by up to 0.9 mm/s).
  const Eigen::Vector3d q = tr.joints.asVector();
  if (!free_tip_valid_ || q != free_tip_joints_) {
    free_tip_ = plant_.freeTipFor(tr.joints, 0.0);
    free_tip_joints_ = q;
    free_tip_valid_ = true;
  }
  // Acceleration: the second difference over two windows, through the sample nearest their
  // middle (the plant steps every frame while idle, every fine step while a stage moves, so the
  // spacing is uneven). Idle samples count: a ramp from rest starts from one.
  accel_tips_.emplace_back(t_s, free_tip_);
  while (accel_tips_.size() > 3 && t_s - accel_tips_[1].first >= 2.0 * kTipSpeedWindow_s - 1e-9) accel_tips_.pop_front();
  if (accel_tips_.size() >= 3 && t_s - accel_tips_.front().first >= 2.0 * kTipSpeedWindow_s - 1e-9) {
    const double mid_t = 0.5 * (t_s + accel_tips_.front().first);
    std::size_t k = 1;
    for (std::size_t i = 2; i + 1 < accel_tips_.size(); ++i) {
      if (std::abs(accel_tips_[i].first - mid_t) < std::abs(accel_tips_[k].first - mid_t)) k = i;
    }
    const auto& [t0, p0] = accel_tips_.front();
    const auto& [t1, p1] = accel_tips_[k];
    const auto& [t2, p2] = accel_tips_.back();
    const Eigen::Vector3d a = 2.0 * ((p2 - p1) / (t2 - t1) - (p1 - p0) / (t1 - t0)) / (t2 - t0);
    max_robot_tip_accel_mm_s2_ = std::max(max_robot_tip_accel_mm_s2_, a.norm());
  }
  if (!busy_) {
    recent_tips_.clear();
    return;
  }
  recent_tips_.emplace_back(t_s, free_tip_);
  while (recent_tips_.size() > 2 && t_s - recent_tips_[1].first >= kTipSpeedWindow_s - 1e-9) recent_tips_.pop_front();
  const double w = t_s - recent_tips_.front().first;
  if (w >= kTipSpeedWindow_s - 1e-9) {
    const double moved = (recent_tips_.back().second - recent_tips_.front().second).norm();
    max_robot_tip_speed_mm_s_ = std::max(max_robot_tip_speed_mm_s_, moved / w);
  }
}

void VirtualCathLab::onReply(const std::string& bytes) {
  for (const auto& e : scanner_.feed(bytes)) {
    if (e.kind == devices::vxm::EventKind::RunFinished) {
      busy_ = false;
      completed_id_ = running_id_;
    } else if (e.kind == devices::vxm::EventKind::LimitTripped || e.kind == devices::vxm::EventKind::ControllerError) {
      ++limit_violations_;
    }
  }
}

void VirtualCathLab::advanceTo(double t_s) {
  while (t_s_ < t_s - 1e-12) {
    const double step = busy_ ? fine_step_s_ : t_s - t_s_;
    const double next = std::min(t_s, t_s_ + step);
    const std::string out = vxm_.advance(next);
    if (!out.empty()) onReply(out);
    stepPlant(next);
    t_s_ = next;
  }
}

control::TrackerFrame VirtualCathLab::frame() {
  const sim::TrackerSample s = plant_.measure(t_s_);
  control::TrackerFrame f;
  f.timestamp_s = t_s_;
  f.frame_number = ++frame_number_;
  for (int i = 0; i < control::kTrackedCoilCount; ++i) f.sensors[static_cast<std::size_t>(i)] = toTracked(s[static_cast<std::size_t>(i)]);
  return f;
}

control::RobotState VirtualCathLab::robotState() const {
  control::RobotState r;
  r.timestamp_s = t_s_;
  const model::HandlePosition h = vxm_.actualHandlePosition(t_s_);
  // Encoders: 400 lines in quadrature per motor turn.
  for (auto a : model::kAllAxes) {
    const auto& p = cfg_.robot.axis(a);
    const double count = p.units_per_rev / p.encoder_counts_per_rev;
    model::setHandleValue(r.position, a, std::round(model::handleValue(h, a) / count) * count);
  }
  r.busy = busy_;
  r.completed_command_id = completed_id_;
  return r;
}

void VirtualCathLab::send(const control::MotionCommand& cmd) {
  using devices::vxm::Motion;
  last_program_.clear();
  if (cmd.kind == control::MotionCommand::Kind::Halt) {
    if (busy_) {
      last_program_ = cmd.halt_kind == control::HaltKind::Kill ? "K" : "D";
      vxm_.feed(last_program_, t_s_);
    }
    return;
  }
  if (cmd.kind != control::MotionCommand::Kind::Move) return;
  if (busy_) {  // the VXM accepts no program while one runs
    ++limit_violations_;
    return;
  }
  if (!cfg_.robot.withinLimits(cmd.target)) {
    ++limit_violations_;
    return;
  }
  devices::vxm::VxmProgram prog;
  std::array<std::int64_t, 3> delta{};
  bool any = false;
  for (auto a : model::kAllAxes) {
    const int i = static_cast<int>(a);
    const auto& p = cfg_.robot.axis(a);
    if (first_program_) prog.acceleration(p.vxm_motor, p.acceleration);
    if (cmd.phase[i] < 0) continue;
    const std::int64_t target = p.toSteps(model::handleValue(cmd.target, a) - model::handleValue(power_on_handle_, a));
    delta[i] = target - vxm_.positionRegister(p.vxm_motor, t_s_);
    if (delta[i] == 0) continue;
    any = true;
    if (cmd.speed_units_s[i] > p.max_speed_units_s * (1.0 + 1e-9)) ++limit_violations_;
    const int sps = static_cast<int>(std::clamp(std::floor(cmd.speed_units_s[i] / p.unitsPerStep()), 1.0, 6000.0));
    prog.speed(p.vxm_motor, sps);
  }
  first_program_ = false;
  if (!any) {
    completed_id_ = cmd.id;
    return;
  }
  for (int ph = 0; ph < 3; ++ph) {
    std::vector<model::Axis> axes;
    for (auto a : model::kAllAxes) {
      if (cmd.phase[static_cast<int>(a)] == ph && delta[static_cast<int>(a)] != 0) axes.push_back(a);
    }
    if (axes.empty()) continue;
    if (axes.size() == 1) {
      prog.index(cfg_.robot.axis(axes[0]).vxm_motor, delta[static_cast<int>(axes[0])]);
      continue;
    }
    // "( )": the slave's motor first, then the master's (two axes of one unit cannot share a phase).
    model::Axis slave = axes[0], master = axes[1];
    if (cfg_.robot.axis(slave).vxm_unit == 0) std::swap(slave, master);
    if (cfg_.robot.axis(slave).vxm_unit == cfg_.robot.axis(master).vxm_unit || axes.size() > 2) {
      ++limit_violations_;  // an impossible schedule: run them one after another instead
      for (auto a : axes) prog.index(cfg_.robot.axis(a).vxm_motor, delta[static_cast<int>(a)]);
      continue;
    }
    prog.together(Motion{cfg_.robot.axis(slave).vxm_motor, delta[static_cast<int>(slave)], false},
                  Motion{cfg_.robot.axis(master).vxm_motor, delta[static_cast<int>(master)], false});
  }
  last_program_ = prog.text();
  vxm_.feed(last_program_, t_s_);
  busy_ = true;
  running_id_ = cmd.id;
}

void VirtualCathLab::resetTrialCounters() {
  max_wall_push_mm_ = 0.0;
  limit_violations_ = 0;
  max_robot_tip_speed_mm_s_ = 0.0;
  max_robot_tip_accel_mm_s2_ = 0.0;
}

model::CalibrationVectors VirtualCathLab::calibrate(const config::CalibrationConfig& rule) {
  // The third coil of Alg 3.2 touches each key point in turn; its reading is as noisy as any
  // Aurora reading and lies in the same (biased) field as the shaft coils' readings, so the
  // field's bias does not go into the vectors. Each sample: ^S v = R_A^S (third-coil reading −
  // sensor reading).
  model::StudentTStoppingRule stop;
  stop.precision_mm = rule.stop_precision_mm;
  stop.min_samples = 20;
  stop.max_samples = 4000;
  model::CalibrationVectorEstimator e1(stop), e4(stop), e6(stop);
  std::mt19937_64 rng(0xca11b7a7e5ULL ^ static_cast<std::uint64_t>(frame_number_));
  const double sigma = plant_.params().tracker.precision_mm / std::sqrt(3.0);
  std::normal_distribution<double> n(0.0, sigma);
  auto noisy = [&](const Eigen::Vector3d& p) {
    return Eigen::Vector3d(plant_.trackedPositionOf(p, t_s_) + Eigen::Vector3d(n(rng), n(rng), n(rng)));
  };
  for (int k = 0; k < stop.max_samples; ++k) {
    advanceTo(t_s_ + 0.025);
    const control::TrackerFrame f = frame();
    const sim::PlantTruth tr = plant_.truth();
    const auto& s1 = f.coil(control::TrackedCoil::Base);
    const auto& s2 = f.coil(control::TrackedCoil::Tip);
    if (!s1.valid || !s2.valid) continue;
    const Eigen::Matrix3d R1 = s1.pose.orientation.normalized().toRotationMatrix();
    const Eigen::Matrix3d R2 = s2.pose.orientation.normalized().toRotationMatrix();
    if (e1.status() == model::CalibrationStatus::Collecting) e1.add(R1.transpose() * (noisy(tr.o1_mm) - s1.pose.position_mm));
    if (e4.status() == model::CalibrationStatus::Collecting) e4.add(R2.transpose() * (noisy(tr.o4_mm) - s2.pose.position_mm));
    if (e6.status() == model::CalibrationStatus::Collecting) e6.add(R2.transpose() * (noisy(tr.o6_mm) - s2.pose.position_mm));
    if (e1.status() != model::CalibrationStatus::Collecting && e4.status() != model::CalibrationStatus::Collecting &&
        e6.status() != model::CalibrationStatus::Collecting)
      break;
  }
  model::CalibrationVectors v;
  v.v1_sensor = e1.mean();
  v.v4_sensor = e4.mean();
  v.v6_sensor = e6.mean();
  return v;
}

// ---- statistics ---------------------------------------------------------------------------------

Figures figuresOf(const std::vector<double>& values) {
  Figures f;
  std::vector<double> v;
  for (double x : values) {
    if (std::isfinite(x)) v.push_back(x);
  }
  if (v.empty()) return {kNaN, kNaN, kNaN, kNaN};
  f.mean = model::stats::mean(v);
  f.sd = v.size() >= 2 ? model::stats::standardDeviation(v) : kNaN;
  f.median = model::stats::median(v);
  f.p95 = model::stats::percentile(v, 95.0);
  return f;
}

// ---- one controller's run ---------------------------------------------------------------------

namespace {

struct TargetSpec {
  std::string name;
  bool on_wall = true;
};

/// Heart-cycle moving average of a scalar sampled at the frame rate.
class CycleAverage {
 public:
  explicit CycleAverage(double period_s) : period_s_(period_s) {}
  void add(double t, double v) {
    if (!std::isfinite(v)) return;
    samples_.emplace_back(t, v);
    sum_ += v;
    while (!samples_.empty() && samples_.front().first < t - period_s_) {
      sum_ -= samples_.front().second;
      samples_.pop_front();
    }
  }
  double value() const { return samples_.empty() ? kNaN : sum_ / static_cast<double>(samples_.size()); }
  void clear() {
    samples_.clear();
    sum_ = 0.0;
  }

 private:
  double period_s_;
  std::deque<std::pair<double, double>> samples_;
  double sum_ = 0.0;
};

/// Mean over the last period of a vector signal, and the mean distance of the samples from that
/// mean (what a constant correction cannot remove).
class CycleVectorAverage {
 public:
  explicit CycleVectorAverage(double period_s) : period_s_(period_s) {}
  void add(double t, const Eigen::Vector3d& v) {
    if (!v.allFinite()) return;
    samples_.emplace_back(t, v);
    while (!samples_.empty() && samples_.front().first < t - period_s_) samples_.pop_front();
  }
  Eigen::Vector3d mean() const {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    for (const auto& s : samples_) m += s.second;
    return samples_.empty() ? Eigen::Vector3d::Constant(kNaN) : Eigen::Vector3d(m / static_cast<double>(samples_.size()));
  }
  double offset() const { return mean().norm(); }
  double spread() const {
    if (samples_.empty()) return kNaN;
    const Eigen::Vector3d m = mean();
    double sum = 0.0;
    for (const auto& s : samples_) sum += (s.second - m).norm();
    return sum / static_cast<double>(samples_.size());
  }
  void clear() { samples_.clear(); }

 private:
  double period_s_;
  std::deque<std::pair<double, Eigen::Vector3d>> samples_;
};

/// Lower bound of the time to target: the slowest axis at its maximum speed, straight to the
/// plant's true joint solution (no ramps, no dead zone, no backlash, no serial time).
double lowerBound_s(const sim::CathLabPlant& plant, const config::AppConfig& cfg, const Eigen::Vector3d& target,
                    double t_s) {
  const sim::PlantTruth tr = plant.truth();
  const auto& pp = plant.params();
  const model::ShaftJoints q0 = tr.joints;
  std::vector<model::ShaftJoints> starts;
  starts.push_back(q0);
  starts.push_back(model::mirrorConfiguration(q0));
  double best = std::numeric_limits<double>::infinity();
  for (const auto& s0 : starts) {
    for (int turn = -1; turn <= 1; ++turn) {
      model::ShaftJoints q = s0;
      q.theta2_rad += 2.0 * kPi * turn;
      // Damped Newton on the plant's free tip with a finite-difference Jacobian.
      double residual = 1e9;
      for (int it = 0; it < 40; ++it) {
        const Eigen::Vector3d p = plant.freeTipFor(q, t_s);
        const Eigen::Vector3d e = target - p;
        residual = e.norm();
        if (residual < 0.05) break;
        Eigen::Matrix3d J;
        const double h[3] = {1e-3, 1e-5, 1e-5};
        for (int j = 0; j < 3; ++j) {
          Eigen::Vector3d v = q.asVector();
          v(j) += h[j];
          J.col(j) = (plant.freeTipFor(model::ShaftJoints::fromVector(v), t_s) - p) / h[j];
        }
        const Eigen::Matrix3d A = J.transpose() * J + 1.0 * Eigen::Matrix3d::Identity();
        Eigen::Vector3d dq = A.ldlt().solve(J.transpose() * e);
        const double n = dq.tail<2>().norm();
        if (n > 0.3) dq *= 0.3 / n;
        Eigen::Vector3d v = q.asVector() + dq;
        v(2) = std::clamp(v(2), model::kMinPhysicalTheta3, model::kMaxPhysicalTheta3);
        q = model::ShaftJoints::fromVector(v);
      }
      if (residual > 0.5) continue;
      const double d_travel = (q.d1_mm - q0.d1_mm) / pp.translation.k1;
      const double d_twist = (q.theta2_rad - q0.theta2_rad) / kDegToRad / pp.twist.k2;
      const double d_knob = ((model::kHalfPi - q.theta3_rad) - (model::kHalfPi - q0.theta3_rad)) / kDegToRad / pp.knob.slope;
      const double t = std::max({std::abs(d_travel) / cfg.robot.axis(model::Axis::Travel).max_speed_units_s,
                                 std::abs(d_twist) / cfg.robot.axis(model::Axis::Twist).max_speed_units_s,
                                 std::abs(d_knob) / cfg.robot.axis(model::Axis::Knob).max_speed_units_s});
      best = std::min(best, t);
    }
  }
  return std::isfinite(best) ? best : kNaN;
}

/// Random targets "on and inside the chamber" that the true catheter can reach: free-tip
/// positions of random joint values near the start, kept inside the chamber (interior targets) or
/// projected onto the wall they would cross (wall targets).
std::vector<TargetSpec> addRandomTargets(sim::CathLabPlant& plant, int count, std::uint64_t seed, double t_s) {
  std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ULL + 17);
  std::uniform_real_distribution<double> d1(-12.0, 22.0), twist(-kPi, kPi), defl(-70.0 * kDegToRad, 70.0 * kDegToRad);
  const auto& pp = plant.params();
  const sim::EllipsoidChamber chamber(pp.chamber.semi_axes_mm);
  const double r_tip = pp.catheter.tip_radius_mm;
  const sim::PlantTruth tr = plant.truth();
  const Eigen::Vector3d start_tip = tr.o6_mm;
  std::vector<TargetSpec> out;
  for (int i = 0, attempts = 0; i < count && attempts < 200000; ++attempts) {
    const bool want_wall = (i % 2) == 0;
    model::ShaftJoints q = tr.joints;
    q.d1_mm += d1(rng);
    q.theta2_rad = twist(rng);
    q.theta3_rad = model::kHalfPi - defl(rng);
    const Eigen::Vector3d p = plant.freeTipFor(q, t_s);
    const double dist = (p - start_tip).norm();
    if (dist < 10.0 || dist > 45.0) continue;
    const Eigen::Vector3d pc = plant.trackerToChamber(p, t_s);
    const sim::WallPoint w = chamber.nearestWallPoint(pc);
    // Keep clear of the vein opening (no wall there) and of the inferior pole around it.
    const Eigen::Vector3d base_c = plant.trackerToChamber(tr.T_tracker_base.translation(), t_s);
    const Eigen::Vector3d axis_c = plant.trackerToChamber(tr.T_tracker_base.translation() + tr.T_tracker_base.linear().col(2), t_s) - base_c;
    Eigen::Vector3d point;
    if (want_wall) {
      if (w.signed_distance_mm < 0.5 || w.signed_distance_mm > 6.0) continue;  // just beyond the wall
      point = w.point_mm;
    } else {
      if (w.signed_distance_mm > -(r_tip + 3.0)) continue;  // well inside
      point = pc;
    }
    const Eigen::Vector3d rel = point - base_c;
    const double radial = (rel - rel.dot(axis_c.normalized()) * axis_c.normalized()).norm();
    if (radial < pp.chamber.vein_radius_mm + 4.0 && point.dot(axis_c) < 0.0) continue;
    TargetSpec s;
    s.name = "random-" + std::to_string(i + 1);
    s.on_wall = want_wall;
    if (!plant.addTargetPoint(s.name, point)) continue;
    out.push_back(s);
    ++i;
  }
  return out;
}

/// What keeping the tip on a target through the beat would ask of the robot: at the true shaft
/// joints `q` the trial arrived with, the free tip and the target move with the physiology alone;
/// the robot would have to move the tip by the difference, −(v(t) − mean v). Sampled over one
/// heart period from `t0_s` without stepping the plant (freeTipFor and the target are functions
/// of t).
PeakRates beatFollowDemand(const sim::CathLabPlant& plant, const model::ShaftJoints& q, const TargetSpec& spec,
                           double t0_s, double period_s, double dt_s) {
  std::vector<Eigen::Vector3d> v;
  for (double t = t0_s; t <= t0_s + period_s + 1e-9; t += dt_s) {
    const Eigen::Vector3d goal = spec.on_wall ? plant.landmarkTouchPoint(spec.name, t) : plant.landmarkWallPoint(spec.name, t);
    v.push_back(plant.freeTipFor(q, t) - goal);
  }
  return peakRates(v, dt_s);
}

struct RunContext {
  const NavBenchOptions& options;
  const config::AppConfig& cfg;
  const sim::PlantParams& plant_params;
};

std::vector<NavTrial> runController(const RunContext& ctx, control::ControllerKind kind,
                                    const std::vector<TargetSpec>* fixed_targets, int trials,
                                    const std::function<void(const NavTrial&)>& on_trial, double& virtual_time) {
  VirtualCathLab lab(ctx.cfg, ctx.plant_params, ctx.options.seed);
  const model::CalibrationVectors calib =
      ctx.options.calibrate_on_plant ? lab.calibrate(ctx.cfg.calibration) : calibrationFrom(ctx.cfg);
  control::Navigator nav(navigatorParamsFrom(ctx.cfg, kind), ctx.cfg.catheter, ctx.cfg.robot, calib);
  const double dt = 1.0 / ctx.cfg.tracker.frame_rate_hz;
  const double heart_T = 60.0 / ctx.plant_params.heart.rate_bpm;
  double t = lab.now_s();

  std::string target_name;
  bool on_wall = true;
  CycleAverage truth_avg(heart_T), tracker_avg(heart_T);
  CycleVectorAverage truth_vec(heart_T);
  double last_truth = kNaN, last_tracker = kNaN;
  control::NavState traced_state = control::NavState::Idle;
  bool traced_busy = false;
  double push_until_move_end = 0.0;  // the trial's max push when its latest move ended
  bool was_busy = false;
  auto cycle = [&] {
    t += dt;
    lab.advanceTo(t);
    const control::TrackerFrame f = lab.frame();
    const control::RobotState rs = lab.robotState();
    if (was_busy && !rs.busy) push_until_move_end = lab.maxWallPush_mm();
    was_busy = rs.busy;
    const control::MotionCommand c = nav.step(f, rs, t);
    if (c.kind == control::MotionCommand::Kind::Move &&
        !control::commandWithinLimits(c, nav.limits(), nav.status().sensitivity, 1e-6)) {
      lab.countViolation();
    }
    lab.send(c);
    if (ctx.options.trace && rs.busy != traced_busy) {
      traced_busy = rs.busy;
      std::ostringstream os;
      os << std::fixed << std::setprecision(3) << "t=" << t << (rs.busy ? " robot busy" : " robot idle");
      ctx.options.trace(os.str());
    }
    if (ctx.options.trace && (c.kind != control::MotionCommand::Kind::None || nav.state() != traced_state)) {
      traced_state = nav.state();
      const sim::PlantTruth tr = lab.plant().truth();
      std::ostringstream os;
      os << std::fixed << std::setprecision(3) << "t=" << t << " " << control::navStateName(nav.state())
         << " d=" << nav.status().distance_mm << " truth=" << last_truth << " push=" << tr.wall_push_mm
         << (tr.in_contact ? " contact" : "") << " q_a=" << nav.status().q_a.asVector().transpose()
         << " q_true=" << tr.joints.asVector().transpose()
         << " tipF=" << nav.status().tip_F.transpose() << " goalF=" << nav.status().goal_F.transpose();
      if (const auto ls = nav.observer().latest()) os << " lastref=" << ls->reference_F.transpose() << " lasttip=" << ls->tip_F.transpose() << (ls->has_reference ? "" : " NOREF");
      if (c.kind == control::MotionCommand::Kind::Move) {
        os << " MOVE " << c.target.asVector().transpose() << " phases " << c.phase[0] << c.phase[1] << c.phase[2]
           << " v " << c.speed_units_s[0] << "," << c.speed_units_s[1] << "," << c.speed_units_s[2]
           << " dq_d " << nav.status().delta_q_d.transpose();
      } else if (c.kind == control::MotionCommand::Kind::Halt) {
        os << " HALT";
      }
      os << " vmax=" << lab.maxRobotTipSpeed_mm_s() << " k2=" << nav.actuationMaps().twist().params().slope << " a=" << nav.actuationMaps().knob().params().slope
         << " k3=" << nav.actuationMaps().knob().params().backlash_factor_k3
         << " gap0=" << nav.actuationMaps().knob().params().min_backlash_deg << " T=" << nav.status().heart_period_s
         << " L=" << nav.catheterModel().bending_length_mm;
      if (std::isfinite(nav.status().contact_band_low_mm)) {
        os << " band " << nav.status().contact_band_low_mm << ".." << nav.status().contact_band_high_mm << " touch "
           << nav.status().contact_level_mm;
      }
      if (!nav.status().message.empty()) os << " [" << nav.status().message << "]";
      ctx.options.trace(os.str());
    }
    if (!target_name.empty()) {
      const sim::PlantTruth tr = lab.plant().truth();
      const Eigen::Vector3d goal = on_wall ? lab.plant().landmarkTouchPoint(target_name, t)
                                           : lab.plant().landmarkWallPoint(target_name, t);
      last_truth = (tr.o6_mm - goal).norm();
      truth_avg.add(t, last_truth);
      truth_vec.add(t, tr.o6_mm - goal);
      const auto& s1 = f.coil(control::TrackedCoil::Base);
      const auto& s2 = f.coil(control::TrackedCoil::Tip);
      const auto& s3 = f.coil(control::TrackedCoil::Reference);
      if (s1.valid && s2.valid && s3.valid) {
        const model::KeyPositions k = model::keyPositions(s1.pose, s2.pose, calib);
        last_tracker = (k.o6_mm - s3.pose.position_mm).norm();
        tracker_avg.add(t, last_tracker);
      }
    }
  };
  auto runFor = [&](double seconds) {
    const double end = t + seconds;
    while (t < end - 1e-9) cycle();
  };

  runFor(ctx.options.preroll_s);
  std::vector<TargetSpec> random_targets;
  if (!fixed_targets) random_targets = addRandomTargets(lab.plant(), trials, ctx.options.seed, t);
  const std::vector<TargetSpec>& targets = fixed_targets ? *fixed_targets : random_targets;

  std::vector<NavTrial> results;
  nav.markUndoStart();
  for (int i = 0; i < static_cast<int>(targets.size()); ++i) {
    const TargetSpec& spec = targets[static_cast<std::size_t>(i)];
    NavTrial r;
    r.controller = kind;
    r.index = i + 1;
    r.target = spec.name;
    r.on_wall = spec.on_wall;
    // The coil is placed on the target one heart cycle before the command (as an operator would).
    lab.plant().setTargetLandmark(spec.name);
    target_name = spec.name;
    on_wall = spec.on_wall;
    truth_avg.clear();
    tracker_avg.clear();
    truth_vec.clear();
    runFor(heart_T);
    r.initial_distance_mm = truth_avg.value();
    r.initial_distance_tracker_mm = tracker_avg.value();
    lab.resetTrialCounters();
    push_until_move_end = 0.0;
    const std::uint64_t moves0 = nav.status().moves_issued;
    const Eigen::Vector3d goal0 = spec.on_wall ? lab.plant().landmarkTouchPoint(spec.name, t)
                                               : lab.plant().landmarkWallPoint(spec.name, t);
    r.lower_bound_s = lowerBound_s(lab.plant(), ctx.cfg, goal0, t);

    nav.setMode(control::NavMode::Automatic);
    nav.setAutomaticGoal({control::TargetSource::ReferenceSensor, {}, spec.on_wall});
    const double t_cmd = t;
    double t_arrived = -1.0;
    model::ShaftJoints q_arrived;
    cycle();
    while (t - t_cmd < ctx.options.trial_timeout_s) {
      const control::NavState s = nav.state();
      if (s == control::NavState::Holding) {
        t_arrived = t;
        q_arrived = lab.plant().truth().joints;
        break;
      }
      if (s == control::NavState::Stalled || s == control::NavState::Fault || s == control::NavState::Idle ||
          s == control::NavState::Stopped)
        break;
      cycle();
    }
    const control::NavState end_state = nav.state();
    if (t_arrived >= 0.0) {
      r.outcome = "arrived";
      r.duration_s = t_arrived - t_cmd;
      // Hold for one full heart cycle: the filtered distance must stay below the threshold.
      bool ok = true, ok_tracker = true;
      const double t_hold_end = t + heart_T;
      r.push_until_last_move_mm = push_until_move_end;
      r.held_push_min_mm = std::numeric_limits<double>::infinity();
      r.held_push_max_mm = 0.0;
      while (t < t_hold_end - 1e-9) {
        const sim::PlantTruth held = lab.plant().truth();
        const double push = held.in_contact ? held.wall_push_mm : 0.0;
        r.held_push_min_mm = std::min(r.held_push_min_mm, push);
        r.held_push_max_mm = std::max(r.held_push_max_mm, push);
        ok = ok && truth_avg.value() <= ctx.options.success_threshold_mm;
        ok_tracker = ok_tracker && tracker_avg.value() <= ctx.options.success_threshold_mm;
        cycle();
      }
      ok = ok && truth_avg.value() <= ctx.options.success_threshold_mm;
      ok_tracker = ok_tracker && tracker_avg.value() <= ctx.options.success_threshold_mm;
      r.success = ok;
      r.success_tracker = ok_tracker;
    } else {
      r.outcome = end_state == control::NavState::Stalled ? "stalled"
                  : end_state == control::NavState::Fault ? "fault"
                                                          : "timeout";
      r.duration_s = t - t_cmd;
    }
    r.final_distance_mm = truth_avg.value();
    r.final_distance_tracker_mm = tracker_avg.value();
    r.final_offset_mm = truth_vec.offset();
    r.motion_floor_mm = truth_vec.spread();
    if (t_arrived >= 0.0) {
      const PeakRates follow = beatFollowDemand(lab.plant(), q_arrived, spec, t_arrived, heart_T, dt);
      r.follow_speed_mm_s = follow.speed;
      r.follow_accel_mm_s2 = follow.accel;
    }
    r.max_wall_push_mm = lab.maxWallPush_mm();
    if (!std::isfinite(r.push_until_last_move_mm)) r.push_until_last_move_mm = r.max_wall_push_mm;
    r.max_robot_tip_speed_mm_s = lab.maxRobotTipSpeed_mm_s();
    r.max_robot_tip_accel_mm_s2 = lab.maxRobotTipAccel_mm_s2();
    r.limit_violations = lab.limitViolations();
    r.moves = static_cast<int>(nav.status().moves_issued - moves0);
    r.travel_slope = nav.status().travel_slope;
    r.travel_backlash_mm = nav.status().travel_backlash_mm;
    results.push_back(r);
    if (on_trial) on_trial(r);

    // Back to the start pose along the reverse of every manipulation (§5.3).
    target_name.clear();
    nav.finish();
    cycle();
    if (nav.state() != control::NavState::Idle) {
      nav.acknowledge();
      cycle();
    }
    nav.startUndo();
    cycle();
    const double t_undo = t;
    while (t - t_undo < 300.0 && nav.state() != control::NavState::Holding &&
           nav.state() != control::NavState::Fault && nav.state() != control::NavState::Idle) {
      cycle();
    }
    nav.finish();
    cycle();
    if (nav.state() != control::NavState::Idle) {
      nav.acknowledge();
      cycle();
    }
    nav.markUndoStart();
  }
  virtual_time += t;
  return results;
}

NavControllerSummary summarize(control::ControllerKind kind, const std::vector<NavTrial>& trials) {
  NavControllerSummary s;
  s.controller = kind;
  std::vector<double> fin, dur, ini, fin_t, ini_t, ratio, offset, motion, wall_push, follow_v, follow_a;
  for (const auto& r : trials) {
    if (r.controller != kind) continue;
    ++s.trials;
    s.successes += r.success;
    s.successes_tracker += r.success_tracker;
    fin.push_back(r.final_distance_mm);
    dur.push_back(r.duration_s);
    ini.push_back(r.initial_distance_mm);
    fin_t.push_back(r.final_distance_tracker_mm);
    ini_t.push_back(r.initial_distance_tracker_mm);
    offset.push_back(r.final_offset_mm);
    motion.push_back(r.motion_floor_mm);
    s.limit_violations += r.limit_violations;
    s.max_wall_push_mm = std::max(s.max_wall_push_mm, r.max_wall_push_mm);
    if (r.on_wall) {
      ++s.wall_trials;
      s.wall_trials_over_2mm += r.max_wall_push_mm > 2.0;
      wall_push.push_back(r.max_wall_push_mm);
    } else if (std::isfinite(r.follow_accel_mm_s2)) {
      follow_v.push_back(r.follow_speed_mm_s);
      follow_a.push_back(r.follow_accel_mm_s2);
    }
    s.max_robot_tip_speed_mm_s = std::max(s.max_robot_tip_speed_mm_s, r.max_robot_tip_speed_mm_s);
    s.max_robot_tip_accel_mm_s2 = std::max(s.max_robot_tip_accel_mm_s2, r.max_robot_tip_accel_mm_s2);
    if (std::isfinite(r.lower_bound_s) && r.lower_bound_s > 0.0) ratio.push_back(r.duration_s / r.lower_bound_s);
  }
  s.final_distance_mm = figuresOf(fin);
  s.wall_push_median_mm = wall_push.empty() ? 0.0 : figuresOf(wall_push).median;
  s.duration_s = figuresOf(dur);
  s.initial_distance_mm = figuresOf(ini);
  s.final_distance_tracker_mm = figuresOf(fin_t);
  s.initial_distance_tracker_mm = figuresOf(ini_t);
  s.final_offset_mm = figuresOf(offset);
  s.motion_floor_mm = figuresOf(motion);
  s.interior_trials = static_cast<int>(follow_a.size());
  if (!follow_a.empty()) {
    s.follow_speed_mm_s = figuresOf(follow_v);
    s.follow_accel_mm_s2 = figuresOf(follow_a);
  }
  s.duration_over_bound_median = ratio.empty() ? kNaN : model::stats::median(ratio);
  std::vector<std::string> names;
  for (const auto& r : trials) {
    if (r.controller == kind && std::find(names.begin(), names.end(), r.target) == names.end()) names.push_back(r.target);
  }
  if (names.size() <= 3) {
    for (const auto& n : names) {
      LandmarkRow row;
      row.landmark = n;
      std::vector<double> a, b, c, d;
      for (const auto& r : trials) {
        if (r.controller != kind || r.target != n) continue;
        ++row.trials;
        row.successes += r.success;
        a.push_back(r.initial_distance_mm);
        b.push_back(r.final_distance_mm);
        c.push_back(r.duration_s);
        d.push_back(r.final_distance_tracker_mm);
      }
      row.initial_distance_mm = figuresOf(a);
      row.final_distance_mm = figuresOf(b);
      row.duration_s = figuresOf(c);
      row.final_distance_tracker_mm = figuresOf(d);
      s.landmarks.push_back(row);
    }
  }
  return s;
}

}  // namespace

PeakRates peakRates(const std::vector<Eigen::Vector3d>& samples, double dt_s) {
  if (!(dt_s > 0.0)) throw std::invalid_argument("peakRates: dt_s must be > 0");
  if (samples.size() < 3) return {kNaN, kNaN};
  PeakRates r;
  for (std::size_t i = 1; i + 1 < samples.size(); ++i) {
    r.speed = std::max(r.speed, (samples[i + 1] - samples[i - 1]).norm() / (2.0 * dt_s));
    r.accel = std::max(r.accel, (samples[i + 1] - 2.0 * samples[i] + samples[i - 1]).norm() / (dt_s * dt_s));
  }
  return r;
}

NavBenchReport runNavigationBenchmark(const NavBenchOptions& options, const config::AppConfig& cfg,
                                      const sim::PlantParams& plant, const std::function<void(const NavTrial&)>& on_trial) {
  NavBenchReport rep;
  rep.protocol = options.protocol;
  rep.seed = options.seed;
  rep.plant_name = plant.name;
  rep.max_tip_speed_mm_s = cfg.controller.max_tip_speed_mm_s;
  const RunContext ctx{options, cfg, plant};
  std::vector<TargetSpec> thesis_targets;
  int trials = options.trials;
  if (options.protocol == BenchProtocol::Thesis) {
    // §5.3: five trials per landmark, in the order of Table 5.3.
    const int per = trials > 0 ? std::max(1, (trials + 2) / 3) : 5;
    for (const char* name : {"tricuspid_annulus", "low_ra", "high_ra"}) {
      for (int k = 0; k < per; ++k) thesis_targets.push_back({name, true});
    }
    if (trials > 0) thesis_targets.resize(static_cast<std::size_t>(trials));
  } else if (trials <= 0) {
    trials = 100;
  }
  for (auto kind : options.controllers) {
    auto res = runController(ctx, kind, options.protocol == BenchProtocol::Thesis ? &thesis_targets : nullptr, trials,
                             on_trial, rep.virtual_time_s);
    rep.trials.insert(rep.trials.end(), res.begin(), res.end());
  }
  rep.duration_over_bound_median = kNaN;
  for (auto kind : options.controllers) {
    rep.summaries.push_back(summarize(kind, rep.trials));
    if (kind == control::ControllerKind::CathNav) rep.duration_over_bound_median = rep.summaries.back().duration_over_bound_median;
  }
  return rep;
}

}  // namespace cathnav::app
