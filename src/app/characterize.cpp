#include "cathnav/app/characterize.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "cathnav/common/numbers.hpp"
#include "cathnav/control/estimation.hpp"
#include "cathnav/model/calibration.hpp"
#include "cathnav/model/kinematics.hpp"
#include "cathnav/sim/plant.hpp"

namespace cathnav::app {
namespace {

constexpr double kFramePeriodS = 0.025;  // Aurora at 40 Hz

/// Calibration vectors that Alg 3.1/3.2 converge to on this plant: the inverse of its coil
/// mounts (S1 on the twisting O1 frame, S2 on the tip-segment frame at O4, O6 = O4 + d7·z).
model::CalibrationVectors plantCalibration(const sim::PlantParams& p) {
  const Eigen::Matrix3d R_o1_s1 = sim::rotationFromRpyDeg(p.mounts.base_rpy_deg);
  const Eigen::Matrix3d R_tip_s2 = sim::rotationFromRpyDeg(p.mounts.tip_rpy_deg);
  model::CalibrationVectors v;
  v.v1_sensor = -(R_o1_s1.transpose() * p.mounts.base_position_mm);
  v.v4_sensor = -(R_tip_s2.transpose() * p.mounts.tip_position_mm);
  v.v6_sensor = R_tip_s2.transpose() * (p.catheter.tip_length_mm * Eigen::Vector3d::UnitZ() - p.mounts.tip_position_mm);
  return v;
}

/// Per-step sums of the key positions and the O1 orientation over reps and frames.
struct StepAccumulator {
  Eigen::Vector3d o1 = Eigen::Vector3d::Zero(), o4 = Eigen::Vector3d::Zero(), o6 = Eigen::Vector3d::Zero();
  Eigen::Vector4d q_sum = Eigen::Vector4d::Zero();
  std::size_t n = 0;

  void add(const model::KeyPositions& k, const Eigen::Quaterniond& q_tracker_o1) {
    o1 += k.o1_mm;
    o4 += k.o4_mm;
    o6 += k.o6_mm;
    Eigen::Vector4d c = q_tracker_o1.coeffs();
    if (n > 0 && c.dot(q_sum) < 0.0) c = -c;  // q and −q are one rotation
    q_sum += c;
    ++n;
  }
  control::ShaftObservation mean() const {
    control::ShaftObservation obs;
    const double inv = 1.0 / static_cast<double>(n);
    obs.o1_tracker_mm = o1 * inv;
    obs.o4_tracker_mm = o4 * inv;
    obs.o6_tracker_mm = o6 * inv;
    // Normalised quaternion mean: exact enough for the 0.2° scatter of the readings.
    Eigen::Quaterniond q;
    q.coeffs() = q_sum.normalized();
    obs.R_tracker_base = q.toRotationMatrix();
    return obs;
  }
};

struct AveragedSweep {
  std::vector<model::HandlePosition> path;
  std::vector<control::ShaftObservation> steps;
  std::size_t frames = 0;
};

AveragedSweep runSweep(const sim::PlantParams& params, std::uint64_t seed, double pressure_mmHg,
                       const std::vector<model::HandlePosition>& path, const CharacterizationOptions& opt) {
  sim::CathLabPlant plant(params, seed);
  plant.setChamberPressure(pressure_mmHg);
  const model::CalibrationVectors cal = plantCalibration(params);
  const Eigen::Quaterniond q_s1_o1(sim::rotationFromRpyDeg(params.mounts.base_rpy_deg).transpose());
  std::vector<StepAccumulator> acc(path.size());
  double t = 0.0;
  std::size_t frames = 0;
  for (int rep = 0; rep < opt.reps; ++rep) {
    for (std::size_t k = 0; k < path.size(); ++k) {
      plant.advance(path[k], t += kFramePeriodS);
      for (int f = 0; f < opt.frames_per_step; ++f) {
        const sim::TrackerSample s = plant.measure(t += kFramePeriodS);
        const auto& s1 = s[static_cast<int>(sim::SensorSlot::Base)];
        const auto& s2 = s[static_cast<int>(sim::SensorSlot::Tip)];
        if (!s1.plugged_in || !s2.plugged_in || s1.missing || s2.missing || s1.out_of_volume || s2.out_of_volume)
          continue;  // a real session drops such frames too
        acc[k].add(model::keyPositions(s1.pose, s2.pose, cal), s1.pose.orientation * q_s1_o1);
        ++frames;
      }
    }
  }
  AveragedSweep out;
  out.path = path;
  out.frames = frames;
  for (const auto& a : acc) {
    if (a.n == 0) throw std::runtime_error("characterize: a sweep step got no valid tracker frame");
    out.steps.push_back(a.mean());
  }
  return out;
}

/// Joint values of every averaged step, relative to the base frame of step 0:
/// θ2 accumulates (3.4) (the sum telescopes, so the per-step noise does not random-walk), d1
/// accumulates the axial component of the O1 displacement (the printed (3.3) takes |ΔO1| and
/// would turn lateral noise into insertion), θ3 is (3.5) at each step.
std::vector<model::ShaftJoints> estimateJoints(const AveragedSweep& s) {
  std::vector<model::ShaftJoints> q(s.steps.size());
  double theta2 = 0.0, d1 = 0.0;
  for (std::size_t k = 0; k < s.steps.size(); ++k) {
    if (k > 0) {
      const control::JointDeltas dq = control::jointDeltas(s.steps[k - 1], s.steps[k]);
      if (!dq.valid) throw std::runtime_error("characterize: degenerate key positions (O4 on O1)");
      theta2 += dq.delta_theta2_rad;
      d1 += control::translationAlongAxis(s.steps[k - 1], s.steps[k]);
    }
    q[k] = {d1, theta2, control::deflectionFromKeyPositions(s.steps[k])};
  }
  return q;
}

AxisCharacterization axisStats(const std::vector<double>& measured, const std::vector<double>& modelled) {
  AxisCharacterization a;
  try {
    a.errors = model::stats::summarizeErrors(measured, modelled);
    a.fit = model::stats::fitLine(modelled, measured, 0.99);
    a.valid = true;
  } catch (const std::invalid_argument& e) {
    a.note = e.what();
  }
  return a;
}

SweepCharacterization evaluate(const std::string& experiment, const PressureBand& band, const AveragedSweep& s,
                               const model::CatheterParams& nominal) {
  const std::vector<model::ShaftJoints> q = estimateJoints(s);
  const Eigen::Matrix3d R0 = s.steps.front().R_tracker_base;
  const Eigen::Vector3d o1_0 = s.steps.front().o1_tracker_mm;
  std::vector<double> pos_err, d4_err;
  std::array<std::vector<double>, 3> measured, modelled;
  for (std::size_t k = 0; k < s.steps.size(); ++k) {
    const auto& obs = s.steps[k];
    const Eigen::Vector3d p_meas = R0.transpose() * (obs.o6_tracker_mm - o1_0);
    const Eigen::Vector3d p_model = model::tipPosition(nominal, q[k]);  // (2.2)
    pos_err.push_back((p_meas - p_model).norm());
    const double d4_meas = (obs.o4_tracker_mm - obs.o1_tracker_mm).norm();
    d4_err.push_back(std::abs(d4_meas - model::chordLength(nominal.bending_length_mm, q[k].theta3_rad)));
    for (int i = 0; i < 3; ++i) {
      measured[static_cast<std::size_t>(i)].push_back(p_meas[i]);
      modelled[static_cast<std::size_t>(i)].push_back(p_model[i]);
    }
  }
  SweepCharacterization r;
  r.experiment = experiment;
  r.band = band.label;
  r.pressure_mmHg = band.mean_mmHg;
  r.steps = s.steps.size();
  r.frames = s.frames;
  r.position_error_mm = model::stats::meanAndSd(pos_err);
  r.d4_error_mm = model::stats::meanAndSd(d4_err);
  for (std::size_t i = 0; i < 3; ++i) r.axes[i] = axisStats(measured[i], modelled[i]);
  return r;
}

/// Back and forth between `from` and `to` in `steps` equal steps each way (start included once).
void appendLinear(std::vector<model::HandlePosition>& path, const model::HandlePosition& from,
                  const model::HandlePosition& to, int steps) {
  for (int i = path.empty() ? 0 : 1; i <= steps; ++i) {
    const double f = static_cast<double>(i) / steps;
    path.push_back(model::HandlePosition::fromVector(from.asVector() + f * (to.asVector() - from.asVector())));
  }
}

}  // namespace

std::vector<model::HandlePosition> characterizationPath(const std::string& experiment, double zero_travel_mm) {
  std::vector<model::HandlePosition> path;
  const double tv = zero_travel_mm;
  if (experiment == "twist") {  // ±360° at 5° steps (144 DOF per direction pair), knob fixed
    const model::HandlePosition z{tv, 0.0, 30.0};
    appendLinear(path, z, {tv, 360.0, 30.0}, 72);
    appendLinear(path, {tv, 360.0, 30.0}, z, 72);
    appendLinear(path, z, {tv, -360.0, 30.0}, 72);
    appendLinear(path, {tv, -360.0, 30.0}, z, 72);
  } else if (experiment == "deflection") {  // knob 0 → 45° at 1° steps and back, twist 75°
    appendLinear(path, {tv, 75.0, 0.0}, {tv, 75.0, 45.0}, 45);
    appendLinear(path, {tv, 75.0, 45.0}, {tv, 75.0, 0.0}, 45);
  } else if (experiment == "combined") {  // knob 36° with twist 360°: linear, then sinusoidal
    appendLinear(path, {tv, 0.0, 0.0}, {tv, 360.0, 36.0}, 36);
    appendLinear(path, {tv, 360.0, 36.0}, {tv, 0.0, 0.0}, 36);
    for (int i = 1; i <= 72; ++i) {
      const double s = std::sin(M_PI * i / 72.0);
      path.push_back({tv, 360.0 * s, 36.0 * s});
    }
  } else if (experiment == "full") {  // knob 40°, twist 400°, travel 50 mm: linear, then sinusoidal
    appendLinear(path, {tv, 0.0, 0.0}, {tv + 50.0, 400.0, 40.0}, 40);
    appendLinear(path, {tv + 50.0, 400.0, 40.0}, {tv, 0.0, 0.0}, 40);
    for (int i = 1; i <= 80; ++i) {
      const double s = std::sin(M_PI * i / 80.0);
      path.push_back({tv + 50.0 * s, 400.0 * s, 40.0 * s});
    }
  } else if (experiment == "twist-line") {  // §4.2: 180° back and forth at ≈ 60° of deflection
    appendLinear(path, {tv, 0.0, 31.0}, {tv, 180.0, 31.0}, 36);
    appendLinear(path, {tv, 180.0, 31.0}, {tv, 0.0, 31.0}, 36);
  } else if (experiment == "deflection-line") {  // §4.2: knob 40° back and forth at twist 75°
    appendLinear(path, {tv, 75.0, 0.0}, {tv, 75.0, 40.0}, 40);
    appendLinear(path, {tv, 75.0, 40.0}, {tv, 75.0, 0.0}, 40);
  } else {
    throw std::invalid_argument("characterizationPath: unknown experiment '" + experiment + "'");
  }
  return path;
}

CharacterizationReport characterizeBench(const sim::PlantParams& plant, const CharacterizationOptions& opt) {
  if (opt.reps < 1) throw std::invalid_argument("characterize: reps must be at least 1");
  if (opt.frames_per_step < 1) throw std::invalid_argument("characterize: frames per step must be at least 1");
  CharacterizationReport r;
  r.plant_name = plant.name;
  r.seed = opt.seed.value_or(plant.seed);
  r.reps = opt.reps;
  r.frames_per_step = opt.frames_per_step;
  const double tv = plant.translation.zero_travel_mm;
  std::uint64_t sweep_seed = r.seed;
  for (const char* exp : {"twist", "deflection", "combined", "full"}) {
    const auto path = characterizationPath(exp, tv);
    for (const PressureBand& band : kPressureBands)
      r.sweeps.push_back(evaluate(exp, band, runSweep(plant, sweep_seed++, band.mean_mmHg, path, opt), opt.nominal));
  }

  // §4.2 was in free air: no load on the shaft.
  {
    const AveragedSweep s = runSweep(plant, sweep_seed++, 0.0, characterizationPath("twist-line", tv), opt);
    const auto q = estimateJoints(s);
    r.twist_transfer.name = "twist";
    for (std::size_t k = 0; k < q.size(); ++k) {
      r.twist_transfer.input_deg.push_back(s.path[k].twist_deg);
      r.twist_transfer.output_deg.push_back(q[k].theta2_rad / kDegToRad);
    }
    r.twist_transfer.fit = model::stats::fitActuationTransfer(r.twist_transfer.input_deg, r.twist_transfer.output_deg,
                                                              std::nullopt, 0.99);
  }
  {
    const AveragedSweep s = runSweep(plant, sweep_seed++, 0.0, characterizationPath("deflection-line", tv), opt);
    const auto q = estimateJoints(s);
    auto& d = r.deflection_transfer;
    d.name = "deflection";
    for (std::size_t k = 0; k < q.size(); ++k) {
      d.input_deg.push_back(s.path[k].knob_deg);
      d.output_deg.push_back(90.0 - q[k].theta3_rad / kDegToRad);  // θ = 90° − θ3 (2.22)
    }
    d.dead_zone_deg = model::stats::estimateDeadZone(d.input_deg, d.output_deg);
    d.fit = model::stats::fitActuationTransfer(d.input_deg, d.output_deg, d.dead_zone_deg, 0.99);
  }
  return r;
}

}  // namespace cathnav::app
