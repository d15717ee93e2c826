#include "cathnav/sim/plant_params.hpp"

#include <filesystem>

#include <cmath>
#include <string>

#include "cathnav/common/numbers.hpp"
#include "cathnav/config/toml_reader.hpp"

namespace cathnav::sim {

namespace {

[[noreturn]] void fail(const config::TomlReader& r, const std::string& key, const std::string& what) {
  throw config::ConfigError(r.fileName() + ": key '" + key + "': " + what);
}

Eigen::Vector3d vec3(config::TomlReader& r, const std::string& key, double lo, double hi) {
  const std::vector<double> v = r.numbers(key, 3, lo, hi);
  return {v[0], v[1], v[2]};
}

/// A direction: any non-zero vector, returned unit length.
Eigen::Vector3d direction(config::TomlReader& r, const std::string& key) {
  const Eigen::Vector3d v = vec3(r, key, -1000.0, 1000.0);
  if (!(v.norm() > 1e-9)) fail(r, key, "a direction must not be the zero vector");
  return v.normalized();
}

}  // namespace

Eigen::Matrix3d frameFromZX(const Eigen::Vector3d& z, const Eigen::Vector3d& x) {
  const Eigen::Vector3d zu = z.normalized();
  const Eigen::Vector3d xu = (x - x.dot(zu) * zu).normalized();
  Eigen::Matrix3d R;
  R.col(0) = xu;
  R.col(1) = zu.cross(xu);
  R.col(2) = zu;
  return R;
}

Eigen::Matrix3d frameFromXY(const Eigen::Vector3d& x, const Eigen::Vector3d& y) {
  const Eigen::Vector3d xu = x.normalized();
  const Eigen::Vector3d yu = (y - y.dot(xu) * xu).normalized();
  Eigen::Matrix3d R;
  R.col(0) = xu;
  R.col(1) = yu;
  R.col(2) = xu.cross(yu);
  return R;
}

Eigen::Matrix3d rotationFromRpyDeg(const Eigen::Vector3d& rpy_deg) {
  return (Eigen::AngleAxisd(rpy_deg.z() * kDegToRad, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy_deg.y() * kDegToRad, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy_deg.x() * kDegToRad, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

PlantParams plantParamsFromToml(config::TomlReader& r) {
  PlantParams p;
  r.integer("schema_version", kPlantSchemaVersion, kPlantSchemaVersion);
  p.name = r.string("name");
  p.seed = static_cast<std::uint64_t>(r.integer("seed", 0, (std::int64_t{1} << 62)));

  p.catheter.bending_length_mm = r.number("catheter.bending_length_mm", 20.0, 100.0);
  p.catheter.tip_length_mm = r.number("catheter.tip_length_mm", 1.0, 20.0);
  p.catheter.tip_radius_mm = r.number("catheter.tip_radius_mm", 0.3, 3.0);
  // Bounds keep κ(s) ≥ 0 along the section at θ_ref: 1 − |ε| − 2η ≥ 0 at the ends.
  p.curvature.mid_excess_at_reference = r.number("catheter.curvature_mid_excess", -0.5, 0.5);
  p.curvature.distal_gradient = r.number("catheter.curvature_distal_gradient", -0.5, 0.5);
  p.curvature.reference_deflection_deg = r.number("catheter.curvature_reference_deflection_deg", 10.0, 180.0);
  p.curvature.growth_exponent = r.number("catheter.curvature_growth_exponent", 0.0, 8.0);
  if (std::abs(p.curvature.distal_gradient) + 2.0 * std::abs(p.curvature.mid_excess_at_reference) > 1.0) {
    fail(r, "catheter.curvature_mid_excess",
         "|curvature_distal_gradient| + 2·|curvature_mid_excess| must be ≤ 1 (the curvature would change sign "
         "inside the bending section)");
  }

  KnobTransferParams& k = p.knob;
  k.dead_zone_deg = r.number("knob.dead_zone_deg", 0.0, 30.0);
  k.slope = r.number("knob.slope", 0.1, 10.0);
  k.end_softening = r.number("knob.end_softening", 0.0, 0.9);
  k.range_deg = r.number("knob.range_deg", 5.0, 90.0);
  k.k3 = r.number("knob.k3", 0.0, 1.0);
  k.cam_ratio = r.number("knob.cam_ratio", 0.0, 1.8);
  k.min_backlash_deg = r.number("knob.min_backlash_deg", 0.0, 20.0);
  if (k.dead_zone_deg >= k.range_deg)
    fail(r, "knob.dead_zone_deg", "the dead zone must be smaller than the knob range");

  TwistTransferParams& tw = p.twist;
  tw.k2 = r.number("twist.k2", 0.05, 1.0);
  tw.backlash_deg = r.number("twist.backlash_deg", 0.0, 90.0);
  tw.windup_per_deg = r.number("twist.windup_per_deg", 0.0, 0.5);
  tw.offset_deg = r.number("twist.offset_deg", -360.0, 360.0);
  tw.stick_slip_deg = r.number("twist.stick_slip_deg", 0.0, 10.0);
  tw.stick_slip_period_deg = r.number("twist.stick_slip_period_deg", 0.1, 90.0);
  if (tw.k2 / (1.0 - tw.windup_per_deg) > 1.0 + 1e-12) {
    fail(r, "twist.windup_per_deg",
         "k2 / (1 - windup_per_deg) exceeds 1: unwinding would turn the shaft more than the handle (§3.7)");
  }

  TranslationTransferParams& tr = p.translation;
  tr.k1 = r.number("translation.k1", 0.05, 1.0);
  tr.backlash_mm = r.number("translation.backlash_mm", 0.0, 20.0);
  tr.zero_travel_mm = r.number("translation.zero_travel_mm", 0.0, 254.0);

  PressureParams& pr = p.pressure;
  pr.mean_mmHg = r.number("pressure.mean_mmHg", 0.0, 40.0);
  pr.pulse_mmHg = r.number("pressure.pulse_mmHg", 0.0, 20.0);
  pr.hydrostatic_mmHg_per_mm = r.number("pressure.hydrostatic_mmHg_per_mm", 0.0, 0.2);
  pr.up_direction = direction(r, "pressure.up_direction");
  pr.load_direction = direction(r, "pressure.load_direction");
  pr.bend_at_zero_mm = r.number("pressure.bend_at_zero_mm", 0.0, 10.0);
  pr.bend_growth_mm = r.number("pressure.bend_growth_mm", 0.0, 10.0);
  pr.bend_growth_scale_mmHg = r.number("pressure.bend_growth_scale_mmHg", 1.0, 100.0);
  pr.torsion_deg_per_mmHg = r.number("pressure.torsion_deg_per_mmHg", 0.0, 2.0);
  pr.chord_shortening_ratio = r.number("pressure.chord_shortening_ratio", 0.0, 2.0);

  p.breathing.frequency_hz = r.number("breathing.frequency_hz", 0.05, 1.0);
  p.breathing.amplitude_mm = r.number("breathing.amplitude_mm", 0.0, 30.0);
  p.breathing.direction = direction(r, "breathing.direction");

  HeartParams& h = p.heart;
  h.rate_bpm = r.number("heart.rate_bpm", 20.0, 240.0);
  h.second_harmonic = r.number("heart.second_harmonic", 0.0, 1.0);
  h.chamber_amplitude_mm = r.number("heart.chamber_amplitude_mm", 0.0, 15.0);
  h.chamber_direction = direction(r, "heart.chamber_direction");
  h.wall_pulsation = r.number("heart.wall_pulsation", 0.0, 0.2);
  h.base_amplitude_mm = r.number("heart.base_amplitude_mm", 0.0, 15.0);
  h.base_direction = direction(r, "heart.base_direction");
  h.base_phase_lag_deg = r.number("heart.base_phase_lag_deg", -360.0, 360.0);
  h.shaft_flex_mm = r.number("heart.shaft_flex_mm", 0.0, 10.0);
  h.flex_direction = direction(r, "heart.flex_direction");
  h.reference_sway_mm = r.number("heart.reference_sway_mm", 0.0, 15.0);
  h.rsa_fraction = r.number("heart.rsa_fraction", 0.0, 0.3);
  h.slow_variation_fraction = r.number("heart.slow_variation_fraction", 0.0, 0.3);

  ChamberParams& c = p.chamber;
  c.center_mm = vec3(r, "chamber.center_mm", -2000.0, 2000.0);
  c.axis_x = direction(r, "chamber.axis_x");
  c.axis_y = direction(r, "chamber.axis_y");
  if (c.axis_x.cross(c.axis_y).norm() < 0.1)
    fail(r, "chamber.axis_y", "must not be (nearly) parallel to chamber.axis_x");
  c.semi_axes_mm = vec3(r, "chamber.semi_axes_mm", 5.0, 150.0);
  c.vein_radius_mm = r.number("chamber.vein_radius_mm", 0.0, 30.0);
  if (r.has("chamber.mesh_file")) {
    const std::string f = r.string("chamber.mesh_file");
    if (f.empty()) fail(r, "chamber.mesh_file", "must name a mesh file (or leave the key out for the ellipsoid)");
    const std::filesystem::path fp(f);
    c.mesh_file = fp.is_absolute() ? f : (std::filesystem::path(r.fileName()).parent_path() / fp).string();
  }

  p.contact.stick_threshold_mm = r.number("contact.stick_threshold_mm", 0.0, 20.0);
  p.contact.friction_coefficient = r.number("contact.friction_coefficient", 0.0, 5.0);

  const char* names[kLandmarkCount] = {"high_ra", "low_ra", "tricuspid_annulus"};
  for (int i = 0; i < kLandmarkCount; ++i) {
    p.landmarks[static_cast<std::size_t>(i)].name = names[i];
    p.landmarks[static_cast<std::size_t>(i)].direction_chamber = direction(r, std::string("landmarks.") + names[i]);
  }
  p.reference_landmark = r.string("landmarks.reference", {names[0], names[1], names[2]});

  p.base.position_mm = vec3(r, "base.position_mm", -2000.0, 2000.0);
  p.base.axis_z = direction(r, "base.axis_z");
  p.base.axis_x = direction(r, "base.axis_x");
  if (p.base.axis_z.cross(p.base.axis_x).norm() < 0.1)
    fail(r, "base.axis_x", "must not be (nearly) parallel to base.axis_z");

  SensorMountParams& m = p.mounts;
  m.base_position_mm = vec3(r, "sensors.base_position_mm", -20.0, 20.0);
  m.base_rpy_deg = vec3(r, "sensors.base_rpy_deg", -180.0, 180.0);
  m.tip_position_mm = vec3(r, "sensors.tip_position_mm", -20.0, 20.0);
  m.tip_rpy_deg = vec3(r, "sensors.tip_rpy_deg", -180.0, 180.0);
  m.reference_coil_radius_mm = r.number("sensors.reference_coil_radius_mm", 0.0, 3.0);

  TrackerErrorParams& t = p.tracker;
  t.precision_mm = r.number("tracker.precision_mm", 0.0, 5.0);
  t.precision_deg = r.number("tracker.precision_deg", 0.0, 5.0);
  t.accuracy_mm = r.number("tracker.accuracy_mm", 0.0, 10.0);
  t.accuracy_deg = r.number("tracker.accuracy_deg", 0.0, 10.0);
  t.bias_gradient = r.number("tracker.bias_gradient", 0.0, 0.1);
  t.bias_drift_mm = r.number("tracker.bias_drift_mm", 0.0, 5.0);
  t.bias_drift_period_s = r.number("tracker.bias_drift_period_s", 1.0, 3600.0);
  t.missing_probability = r.number("tracker.missing_probability", 0.0, 1.0);
  t.volume_min_mm = vec3(r, "tracker.volume_min_mm", -3000.0, 3000.0);
  t.volume_max_mm = vec3(r, "tracker.volume_max_mm", -3000.0, 3000.0);
  for (int i = 0; i < 3; ++i) {
    if (!(t.volume_min_mm[i] < t.volume_max_mm[i]))
      fail(r, "tracker.volume_max_mm", "must exceed tracker.volume_min_mm on every axis");
  }
  t.partial_margin_mm = r.number("tracker.partial_margin_mm", 0.0, 100.0);
  t.lost_margin_mm = r.number("tracker.lost_margin_mm", 0.0, 1000.0);
  t.rms_error_nominal = r.number("tracker.rms_error_nominal", 0.0, 1.0);
  t.rms_error_per_distortion = r.number("tracker.rms_error_per_distortion", 0.0, 10.0);
  t.noise_per_distortion = r.number("tracker.noise_per_distortion", 0.0, 20.0);
  t.bias_mm_per_distortion = r.number("tracker.bias_mm_per_distortion", 0.0, 50.0);

  p.start_handle.travel_mm = r.number("start.travel_mm", 0.0, 254.0);
  p.start_handle.twist_deg = r.number("start.twist_deg", -540.0, 540.0);
  p.start_handle.knob_deg = r.number("start.knob_deg", -p.knob.range_deg, p.knob.range_deg);

  r.finish();
  return p;
}

PlantParams loadPlantParams(const std::string& path) {
  config::TomlReader r = config::TomlReader::fromFile(path);
  return plantParamsFromToml(r);
}

}  // namespace cathnav::sim
