// §5.2 in-vivo kinematic model validation on the plant: the catheter goes through the thesis's
// pre-programmed motions, every step's tracked tip (O1 frame, Alg 3.3 + (3.13)) is compared with
// the model position p_m(q) of (2.2)/(3.7) at the joint values found by (3.8)/(3.9).
#include <cmath>
#include <vector>

#include "cathnav/app/nav_bench.hpp"
#include "cathnav/common/numbers.hpp"
#include "cathnav/control/estimation.hpp"
#include "cathnav/model/kinematics.hpp"
#include "cathnav/model/statistics.hpp"

namespace cathnav::app {
namespace {

struct Accumulator {
  std::vector<double> x, y, z, e;
  void add(const Eigen::Vector3d& err) {
    x.push_back(err.x());
    y.push_back(err.y());
    z.push_back(err.z());
    e.push_back(err.norm());
  }
  ModelErrorTable table(const std::string& name) const {
    ModelErrorTable t;
    t.experiment = name;
    t.samples = static_cast<int>(e.size());
    if (e.size() < 2) return t;
    t.mean_mm = {model::stats::mean(x), model::stats::mean(y), model::stats::mean(z)};
    t.sd_mm = {model::stats::standardDeviation(x), model::stats::standardDeviation(y), model::stats::standardDeviation(z)};
    t.mean_euclidean_mm = model::stats::mean(e);
    t.sd_euclidean_mm = model::stats::standardDeviation(e);
    return t;
  }
};

class ModelExperiment {
 public:
  ModelExperiment(const ModelBenchOptions& o, const config::AppConfig& cfg, const sim::PlantParams& plant)
      : cfg_(cfg), lab_(cfg, plant, o.seed) {
    calib_ = o.calibrate_on_plant ? lab_.calibrate(cfg.calibration) : calibrationFrom(cfg);
    grid_ = {cfg.controller.brute_force_step_deg, -kPi / 2.0, kPi / 2.0};
    refine_ = {20, 2.0 * kDegToRad, 1e-6, 1e-3};
  }

  /// Moves the handle (axes on different units together), waits for '^', lets the catheter
  /// settle for a frame or two and takes one measurement, as the thesis recorded one per step.
  void stepTo(const model::HandlePosition& h, Accumulator* acc) {
    control::MotionCommand c;
    c.kind = control::MotionCommand::Kind::Move;
    c.id = ++id_;
    c.target = h;
    const model::HandlePosition now = lab_.robotState().position;
    for (auto a : model::kAllAxes) {
      const int i = static_cast<int>(a);
      c.speed_units_s[i] = cfg_.robot.axis(a).max_speed_units_s * 0.5;
      c.phase[i] = std::abs(model::handleValue(h, a) - model::handleValue(now, a)) > 1e-9 ? 0 : -1;
    }
    // Twist (master) and knob (slave) run together; travel does not move here.
    lab_.send(c);
    const double dt = 1.0 / cfg_.tracker.frame_rate_hz;
    double t = lab_.now_s();
    const double t_give_up = t + 30.0;
    while (lab_.busy() && t < t_give_up) {
      t += 0.005;
      lab_.advanceTo(t);
    }
    lab_.advanceTo(t + 2.0 * dt);
    if (acc) measure(*acc);
  }

  void measure(Accumulator& acc) {
    const control::TrackerFrame f = lab_.frame();
    const auto& s1 = f.coil(control::TrackedCoil::Base);
    const auto& s2 = f.coil(control::TrackedCoil::Tip);
    if (!s1.valid || !s2.valid) return;
    const model::KeyPositions k = model::keyPositions(s1.pose, s2.pose, calib_);  // Alg 3.3
    control::ShaftObservation obs;
    obs.o1_tracker_mm = k.o1_mm;
    obs.o4_tracker_mm = k.o4_mm;
    obs.o6_tracker_mm = k.o6_mm;
    obs.R_tracker_base = s1.pose.orientation.normalized().toRotationMatrix();  // (3.12)
    const Eigen::Vector3d p_a = control::tipInBaseFrame(obs);                  // (3.13)
    control::JointEstimate est;
    if (!have_q_) {
      est = control::initializeJoints(cfg_.catheter, p_a, grid_);  // (3.8)
    } else {
      const control::JointDeltas d = control::jointDeltas(prev_obs_, obs);
      est = control::refineJoints(cfg_.catheter, p_a, q_, d.valid ? d.delta_theta2_rad : 0.0,
                                  d.valid ? d.delta_theta3_rad : 0.0, refine_);  // (3.9)
      if (est.status == control::SolverStatus::Failed) est = control::initializeJoints(cfg_.catheter, p_a, grid_, &q_);
    }
    if (est.status == control::SolverStatus::Failed) return;
    q_ = est.q;
    have_q_ = true;
    prev_obs_ = obs;
    acc.add(p_a - model::tipPosition(cfg_.catheter, q_));  // measured − model, O1 frame
  }

  VirtualCathLab& lab() { return lab_; }

 private:
  const config::AppConfig& cfg_;
  VirtualCathLab lab_;
  model::CalibrationVectors calib_;
  control::GridSearchParams grid_;
  control::LocalRefineParams refine_;
  std::uint64_t id_ = 0;
  bool have_q_ = false;
  model::ShaftJoints q_;
  control::ShaftObservation prev_obs_;
};

}  // namespace

ModelBenchReport runModelValidationBenchmark(const ModelBenchOptions& options, const config::AppConfig& cfg,
                                             const sim::PlantParams& plant) {
  ModelBenchReport rep;
  rep.seed = options.seed;
  rep.plant_name = plant.name;
  const model::HandlePosition start = plant.start_handle;
  {
    // Deflection: knob 0 → 40° → 0 in 1° steps, twist fixed.
    ModelExperiment ex(options, cfg, plant);
    Accumulator acc;
    model::HandlePosition h = start;
    h.knob_deg = 0.0;
    ex.stepTo(h, nullptr);
    for (int c = 0; c < options.cycles; ++c) {
      for (int k = 1; k <= 40; ++k) {
        h.knob_deg = k;
        ex.stepTo(h, &acc);
      }
      for (int k = 39; k >= 0; --k) {
        h.knob_deg = k;
        ex.stepTo(h, &acc);
      }
    }
    rep.deflection = acc.table("deflection");
    rep.virtual_time_s += ex.lab().now_s();
  }
  {
    // Combined: knob 0 → 36° in 1° steps with twist 0 → 360° in 10° steps, and back.
    ModelExperiment ex(options, cfg, plant);
    Accumulator acc;
    model::HandlePosition h = start;
    h.knob_deg = 0.0;
    h.twist_deg = 0.0;
    ex.stepTo(h, nullptr);
    for (int c = 0; c < options.cycles; ++c) {
      for (int k = 1; k <= 36; ++k) {
        h.knob_deg = k;
        h.twist_deg = 10.0 * k;
        ex.stepTo(h, &acc);
      }
      for (int k = 35; k >= 0; --k) {
        h.knob_deg = k;
        h.twist_deg = 10.0 * k;
        ex.stepTo(h, &acc);
      }
    }
    rep.combined = acc.table("combined twist and deflection");
    rep.virtual_time_s += ex.lab().now_s();
  }
  return rep;
}

}  // namespace cathnav::app
