#include "cathnav/sim/plant.hpp"

#include "cathnav/anatomy/mesh_io.hpp"
#include "cathnav/common/numbers.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "cathnav/model/kinematics.hpp"

namespace cathnav::sim {

namespace {

Eigen::Isometry3d isometry(const Eigen::Matrix3d& R, const Eigen::Vector3d& t) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R;
  T.translation() = t;
  return T;
}

model::SensorPose poseOf(const Eigen::Isometry3d& T) {
  model::SensorPose s;
  s.position_mm = T.translation();
  s.orientation = Eigen::Quaterniond(T.rotation()).normalized();
  return s;
}

void requirePositive(double v, const char* what) {
  if (!(v > 0.0) || !std::isfinite(v))
    throw std::invalid_argument(std::string("CathLabPlant: ") + what + " must be positive");
}
}  // namespace

/// The distal shaft in the tracker frame, before or after the wall acts on it.
struct CathLabPlant::Shape {
  Eigen::Vector3d o1 = Eigen::Vector3d::Zero();
  Eigen::Vector3d o4 = Eigen::Vector3d::Zero();
  Eigen::Vector3d o6 = Eigen::Vector3d::Zero();
  Eigen::Isometry3d T_tracker_o1 = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_tracker_tip = Eigen::Isometry3d::Identity();
  double pressure_mmHg = 0.0;
};

/// The chamber at one instant: tracker point p = centre + scale · R · x_chamber.
struct CathLabPlant::ChamberPose {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  double scale = 1.0;

  Eigen::Vector3d toTracker(const Eigen::Vector3d& x) const { return center + scale * (R * x); }
  Eigen::Vector3d toChamber(const Eigen::Vector3d& p) const { return R.transpose() * (p - center) / scale; }
};

CathLabPlant::CathLabPlant(PlantParams params) : CathLabPlant(params, params.seed) {}

CathLabPlant::CathLabPlant(PlantParams params, std::uint64_t seed)
    : params_(std::move(params)),
      seed_(seed),
      motion_(params_.breathing, params_.heart, seed),
      tracker_(params_.tracker, params_.chamber.center_mm, seed),
      transfer_(params_.knob, params_.twist, params_.translation) {
  requirePositive(params_.catheter.bending_length_mm, "catheter bending length");
  requirePositive(params_.catheter.tip_length_mm, "catheter tip length");
  if (!(params_.catheter.tip_radius_mm >= 0.0)) throw std::invalid_argument("CathLabPlant: tip radius must be >= 0");
  T_tracker_base_rest_ = isometry(frameFromZX(params_.base.axis_z, params_.base.axis_x), params_.base.position_mm);
  R_tracker_chamber_ = frameFromXY(params_.chamber.axis_x, params_.chamber.axis_y);
  if (params_.chamber.mesh_file.empty()) {
    chamber_ = std::make_unique<EllipsoidChamber>(params_.chamber.semi_axes_mm);
  } else {
    chamber_ = std::make_unique<MeshChamber>(anatomy::loadMesh(params_.chamber.mesh_file));
  }
  for (const LandmarkParams& lp : params_.landmarks) {
    Landmark l;
    l.name = lp.name;
    l.wall_point_mm = chamber_->wallPointAlong(lp.direction_chamber);
    l.outward_normal = chamber_->outwardNormalAt(l.wall_point_mm);
    landmarks_.push_back(l);
  }
  if (!setTargetLandmark(params_.reference_landmark)) {
    throw std::invalid_argument("CathLabPlant: unknown reference landmark '" + params_.reference_landmark + "'");
  }
  T_o1_s1_ = isometry(rotationFromRpyDeg(params_.mounts.base_rpy_deg), params_.mounts.base_position_mm);
  T_tip_s2_ = isometry(rotationFromRpyDeg(params_.mounts.tip_rpy_deg), params_.mounts.tip_position_mm);

  std::lock_guard<std::mutex> lock(mutex_);
  transfer_.placeAt(params_.start_handle);
  last_handle_ = params_.start_handle;
  stepLocked(params_.start_handle, 0.0);
}

// ---- geometry at an instant --------------------------------------------------------------

Eigen::Isometry3d CathLabPlant::baseAt(const MotionSample& m) const {
  Eigen::Isometry3d T = T_tracker_base_rest_;
  T.translation() += m.base_displacement_mm;
  return T;
}

CathLabPlant::ChamberPose CathLabPlant::chamberAt(const MotionSample& m) const {
  ChamberPose c;
  c.center = params_.chamber.center_mm + m.chamber_displacement_mm;
  c.R = R_tracker_chamber_;
  c.scale = m.chamber_scale;
  return c;
}

namespace {

// End point (lateral, axial) of a planar section of length L whose tangent turns by θ ≥ 0 with
// curvature κ(s) = (θ/L)·(1 + ε·u + η·(1 − 3u²)), u = 2s/L − 1 (midpoint rule; only the
// difference to the constant-curvature case is used, so the rule's own error cancels).
Eigen::Vector2d profileEnd(double L, double theta, double eps, double eta) {
  constexpr int kSteps = 48;
  const double ds = L / kSteps;
  const double kbar = theta / L;
  double phi = 0.0;
  Eigen::Vector2d end = Eigen::Vector2d::Zero();
  for (int i = 0; i < kSteps; ++i) {
    const double u = 2.0 * (i + 0.5) * ds / L - 1.0;
    const double k = kbar * (1.0 + eps * u + eta * (1.0 - 3.0 * u * u));
    const double mid = phi + 0.5 * k * ds;
    end += ds * Eigen::Vector2d(std::sin(mid), std::cos(mid));
    phi += k * ds;
  }
  return end;
}

}  // namespace

Eigen::Vector3d CathLabPlant::curvatureDeviation(const model::ShaftJoints& q) const {
  const CurvatureProfileParams& cp = params_.curvature;
  const double theta = std::abs(kHalfPi - q.theta3_rad);  // the section's total turn
  if ((cp.mid_excess_at_reference == 0.0 && cp.distal_gradient == 0.0) || theta < 1e-6) return Eigen::Vector3d::Zero();
  const double ratio = theta / (cp.reference_deflection_deg * kDegToRad);
  // η and ε grow with the bend; η never so far that the curvature changes sign along the section.
  const double growth = std::pow(ratio, cp.growth_exponent);
  const double eps = std::clamp(cp.distal_gradient * growth, -1.0, 1.0);
  const double eta_max = 0.5 * (1.0 - std::abs(eps));
  const double eta = std::clamp(cp.mid_excess_at_reference * growth, -eta_max, eta_max);
  const double L = params_.catheter.bending_length_mm;
  const Eigen::Vector2d d = profileEnd(L, theta, eps, eta) - profileEnd(L, theta, 0.0, 0.0);
  // The bend's lateral direction in the base frame: where the constant-curvature section ends.
  Eigen::Vector3d lateral = model::bendEndPosition(params_.catheter, q);
  lateral.z() = 0.0;
  if (lateral.norm() < 1e-9) return Eigen::Vector3d::Zero();
  lateral.normalize();
  return d.x() * lateral + d.y() * Eigen::Vector3d::UnitZ();
}

CathLabPlant::Shape CathLabPlant::freeShape(const model::ShaftJoints& q, const Eigen::Isometry3d& T_tracker_base,
                                            const MotionSample& m) const {
  const model::CatheterParams& cat = params_.catheter;
  const PressureParams& pr = params_.pressure;
  const Eigen::Matrix3d& R_base = T_tracker_base.linear();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d o1_b(0.0, 0.0, q.d1_mm);

  // Chord of the undisturbed constant-curvature section: it decides how the load acts.
  // The true section: constant curvature plus the profile's departure from it (the tip segment
  // keeps its direction, the section's end angle being θ either way).
  const Eigen::Vector3d profile_dev = curvatureDeviation(q);
  const Eigen::Vector3d o4_cc = model::bendEndPosition(cat, q) + profile_dev;
  const Eigen::Vector3d chord = o4_cc - o1_b;
  const Eigen::Vector3d chord_hat = chord.norm() > 1e-6 ? Eigen::Vector3d(chord.normalized()) : z;

  // Pressure felt by the shaft: the set mean, the cardiac pulse and (phantom) the water column
  // above the middle of the bending section.
  const Eigen::Vector3d mid_tracker = T_tracker_base * (0.5 * (o1_b + o4_cc));
  const Eigen::Vector3d o1_tracker = T_tracker_base * o1_b;
  const double depth_mm = (o1_tracker - mid_tracker).dot(pr.up_direction.normalized());
  const double p = std::max(0.0, pr.mean_mmHg + pr.pulse_mmHg * m.cardiac_wave + pr.hydrostatic_mmHg_per_mm * depth_mm);

  // Lateral load (base frame): pressure-field bending plus the heart's flex of the shaft.
  const double bend_mm = pr.bend_at_zero_mm + pr.bend_growth_mm * (std::exp(p / pr.bend_growth_scale_mmHg) - 1.0);
  const Eigen::Vector3d load_b = R_base.transpose() * (bend_mm * pr.load_direction.normalized() + m.shaft_flex_mm);
  const Eigen::Vector3d lateral = load_b - load_b.dot(chord_hat) * chord_hat;

  // Torsion of the bending plane against the base: the load's lever about the base axis.
  const Eigen::Vector3d load_dir_b = R_base.transpose() * pr.load_direction.normalized();
  const double lever = z.dot(chord_hat.cross(load_dir_b));
  const double tau_rad = pr.torsion_deg_per_mmHg * p * lever * kDegToRad;

  // θ2 only turns the bending plane about the base axis, so the torsion is a rotation of the
  // constant-curvature shape.
  const Eigen::AngleAxisd torsion(tau_rad, z);
  const Eigen::Vector3d o4_cc_t = torsion * (o4_cc - o1_b) + o1_b;
  const Eigen::Vector3d o6_t = torsion * (model::tipPosition(cat, q) + profile_dev - o1_b) + o1_b;
  const Eigen::Vector3d tangent = (o6_t - o4_cc_t).normalized();
  const double theta2_t = q.theta2_rad + tau_rad;
  // A curved section under load no longer keeps constant curvature: its chord shortens in
  // proportion to the load and to how much it is bent (the d4 error of tables 4.2–4.8).
  const double shortening_mm = pr.chord_shortening_ratio * bend_mm * std::abs(std::cos(q.theta3_rad));
  const Eigen::Vector3d o4_t = o4_cc_t - shortening_mm * (o4_cc_t - o1_b).normalized();

  // Uniformly loaded cantilever: end displacement δ, end slope (4/3)·δ/L.
  const Eigen::Vector3d o4_b = o4_t + lateral;
  const Eigen::Vector3d tip_dir = (tangent + (4.0 / 3.0) * lateral / cat.bending_length_mm).normalized();
  const Eigen::Vector3d o6_b = o4_b + cat.tip_length_mm * tip_dir;

  // Tip-segment frame: z along the tip, y normal to the bending plane, x = y × z (the in-plane
  // bending direction; equals the twisted base frame's x when straight).
  const Eigen::Vector3d binormal(-std::sin(theta2_t), std::cos(theta2_t), 0.0);
  const Eigen::Vector3d y_tip = (binormal - binormal.dot(tip_dir) * tip_dir).normalized();
  Eigen::Matrix3d R_tip;
  R_tip.col(0) = y_tip.cross(tip_dir);
  R_tip.col(1) = y_tip;
  R_tip.col(2) = tip_dir;

  Shape s;
  s.pressure_mmHg = p;
  s.o1 = o1_tracker;
  s.o4 = T_tracker_base * o4_b;
  s.o6 = T_tracker_base * o6_b;
  s.T_tracker_o1 = T_tracker_base * Eigen::Translation3d(o1_b) * Eigen::AngleAxisd(q.theta2_rad, z);
  s.T_tracker_tip = isometry(R_base * R_tip, s.o4);
  return s;
}

bool CathLabPlant::inVeinLumen(const Eigen::Vector3d& p, const Eigen::Isometry3d& T_tracker_base,
                               const ChamberPose& chamber) const {
  // The vein runs along the shaft's base axis and opens into the inferior half of the chamber.
  const Eigen::Vector3d axis = T_tracker_base.linear().col(2);
  const Eigen::Vector3d v = p - T_tracker_base.translation();
  const double radial = (v - v.dot(axis) * axis).norm();
  return radial <= params_.chamber.vein_radius_mm && (p - chamber.center).dot(axis) < 0.0;
}

model::SensorPose CathLabPlant::referenceCoilPose(const MotionSample& m, double t_s) const {
  const Landmark& l = landmarks_[static_cast<std::size_t>(reference_index_)];
  const ChamberPose c = chamberAt(m);
  const Eigen::Vector3d n = c.R * l.outward_normal;
  Eigen::Vector3d along = n.cross(c.R.col(0));
  if (along.norm() < 0.1) along = n.cross(c.R.col(1));
  along.normalize();
  Eigen::Vector3d p =
      c.toTracker(l.wall_point_mm) - params_.mounts.reference_coil_radius_mm * n + m.reference_sway_mm * along;
  for (const auto& span : reference_out_spans_) {
    if (t_s >= span.first && t_s < span.second) {
      // Pulled back out of the field: beyond the volume, but not so far that it is lost.
      p.x() = params_.tracker.volume_max_mm.x() + 0.5 * std::min(params_.tracker.lost_margin_mm, 100.0) + 1e-3;
    }
  }
  Eigen::Matrix3d R;
  R.col(0) = n;
  R.col(2) = along;
  R.col(1) = along.cross(n);
  return poseOf(isometry(R, p));
}

// ---- stepping ----------------------------------------------------------------------------

void CathLabPlant::stepLocked(const model::HandlePosition& handle, double t_s) {
  if (started_ && t_s < truth_.t_s) t_s = truth_.t_s;
  const model::ShaftJoints q = transfer_.step(handle);
  const MotionSample m = motion_.at(t_s);
  const Eigen::Isometry3d T_base = baseAt(m);
  Shape s = freeShape(q, T_base, m);
  const ChamberPose c = chamberAt(m);
  const double r_tip = params_.catheter.tip_radius_mm;

  PlantTruth tr;
  tr.t_s = t_s;
  tr.handle = handle;
  tr.joints = q;
  tr.deflection_deg = 90.0 - q.theta3_rad / kDegToRad;
  tr.pressure_mmHg = s.pressure_mmHg;
  tr.T_tracker_base = T_base;
  tr.free_o6_mm = s.o6;

  // The tip's centre must stay r_tip inside the wall. The penetration of the free tip past
  // that offset surface is the contact-force proxy.
  const Eigen::Vector3d tip_chamber = c.toChamber(s.o6);
  WallPoint w;
  double penetration = -1.0;
  if (chamber_->clearanceLowerBound(tip_chamber) * c.scale <= r_tip) {  // else far from any wall
    w = chamber_->nearestWallPoint(tip_chamber);
    penetration = w.signed_distance_mm * c.scale + r_tip;
  }
  if (penetration > 0.0 && !inVeinLumen(s.o6, T_base, c)) {
    auto touchPointOf = [&](const Eigen::Vector3d& wall_chamber) {
      return Eigen::Vector3d(c.toTracker(wall_chamber) - r_tip * (c.R * chamber_->outwardNormalAt(wall_chamber)));
    };
    const Eigen::Vector3d nearest = touchPointOf(w.point_mm);
    if (!stuck_) {
      stuck_ = true;
      stick_wall_chamber_mm_ = w.point_mm;
    }
    Eigen::Vector3d held = touchPointOf(stick_wall_chamber_mm_);
    // Coulomb-like sticking: the tip stays put until the shaft's lateral push exceeds the
    // static threshold plus friction times the normal push; then it slides to the edge of
    // that cone (rate independent, like the transfer).
    const double lateral = (nearest - held).norm();
    const double limit = params_.contact.stick_threshold_mm + params_.contact.friction_coefficient * penetration;
    if (lateral > limit) {
      const Eigen::Vector3d target = nearest + (held - nearest) * (limit / lateral);
      stick_wall_chamber_mm_ = chamber_->nearestWallPoint(c.toChamber(target)).point_mm;
      held = touchPointOf(stick_wall_chamber_mm_);
      tr.slipping = true;
    }
    // Bend the shaft so O4 and O6 stay consistent: the tip segment keeps its length d7, O4
    // takes the share of the correction an end-loaded cantilever gives it, the rest is a
    // rotation of the tip segment.
    const double L = params_.catheter.bending_length_mm;
    const double d7 = params_.catheter.tip_length_mm;
    const double kappa = L / (L + 1.5 * d7);
    const Eigen::Vector3d delta = held - s.o6;
    const Eigen::Vector3d t_old = (s.o6 - s.o4).normalized();
    const Eigen::Vector3d t_new = (d7 * t_old + (1.0 - kappa) * delta).normalized();
    const Eigen::Quaterniond turn = Eigen::Quaterniond::FromTwoVectors(t_old, t_new);
    s.o6 = held;
    s.o4 = held - d7 * t_new;
    s.T_tracker_tip.linear() = turn.toRotationMatrix() * s.T_tracker_tip.linear();
    s.T_tracker_tip.translation() = s.o4;
    tr.in_contact = true;
    tr.wall_push_mm = penetration;
  } else {
    stuck_ = false;
  }

  tr.o1_mm = s.o1;
  tr.o4_mm = s.o4;
  tr.o6_mm = s.o6;
  tr.T_tracker_o1 = s.T_tracker_o1;
  tr.T_tracker_tip = s.T_tracker_tip;
  const Landmark& target = landmarks_[static_cast<std::size_t>(reference_index_)];
  tr.target_landmark = target.name;
  tr.target_wall_mm = c.toTracker(target.wall_point_mm);
  tr.target_touch_mm = tr.target_wall_mm - r_tip * (c.R * target.outward_normal);

  truth_ = tr;
  truth_motion_ = m;
  sensors_filled_ = false;
  last_handle_ = handle;
}

void CathLabPlant::fillSensorsLocked() const {
  // Coil poses are derived on demand: the plant is stepped much faster than it is read.
  if (sensors_filled_) return;
  truth_.sensors[static_cast<int>(SensorSlot::Base)] = poseOf(truth_.T_tracker_o1 * T_o1_s1_);
  truth_.sensors[static_cast<int>(SensorSlot::Tip)] = poseOf(truth_.T_tracker_tip * T_tip_s2_);
  truth_.sensors[static_cast<int>(SensorSlot::Reference)] = referenceCoilPose(truth_motion_, truth_.t_s);
  sensors_filled_ = true;
}

void CathLabPlant::advance(const model::HandlePosition& handle, double t_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  stepLocked(handle, t_s);
  started_ = true;
}

PlantTruth CathLabPlant::truth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  fillSensorsLocked();
  return truth_;
}

TrackerSample CathLabPlant::measureLocked(double t_s) {
  if (!started_ || t_s > truth_.t_s) {
    stepLocked(last_handle_, t_s);
    started_ = true;
  }
  fillSensorsLocked();
  const double t = truth_.t_s;
  TrackerSample out;
  for (int i = 0; i < kSensorCount; ++i) {
    out[static_cast<std::size_t>(i)] =
        tracker_.read(static_cast<SensorSlot>(i), truth_.sensors[static_cast<std::size_t>(i)], t);
  }
  return out;
}

TrackerSample CathLabPlant::measure(double t_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  return measureLocked(t_s);
}

TrackerSample CathLabPlant::sample(double t_s) { return measure(t_s); }

// ---- queries and controls ----------------------------------------------------------------

Eigen::Vector3d CathLabPlant::freeTipFor(const model::ShaftJoints& q, double t_s) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const MotionSample m = motion_.at(t_s);
  return freeShape(q, baseAt(m), m).o6;
}

void CathLabPlant::setChamberPressure(double mmHg) {
  if (!(mmHg >= 0.0) || !std::isfinite(mmHg)) throw std::invalid_argument("setChamberPressure: pressure must be >= 0");
  std::lock_guard<std::mutex> lock(mutex_);
  params_.pressure.mean_mmHg = mmHg;
}

void CathLabPlant::setHeartRate(double rate_bpm, double t_s) {
  if (!(rate_bpm > 0.0) || !std::isfinite(rate_bpm)) throw std::invalid_argument("setHeartRate: rate must be > 0");
  std::lock_guard<std::mutex> lock(mutex_);
  motion_.setHeartRate(rate_bpm, t_s);
  params_.heart.rate_bpm = rate_bpm;
}

bool CathLabPlant::setTargetLandmark(const std::string& name) {
  std::lock_guard<std::mutex> lock(mutex_);
  for (std::size_t i = 0; i < landmarks_.size(); ++i) {
    if (landmarks_[i].name == name) {
      reference_index_ = static_cast<int>(i);
      params_.reference_landmark = name;
      return true;
    }
  }
  return false;
}

std::optional<Landmark> CathLabPlant::landmark(const std::string& name) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Landmark& l : landmarks_) {
    if (l.name == name) return l;
  }
  return std::nullopt;
}

const Landmark& CathLabPlant::landmarkOrThrow(const std::string& name) const {
  for (const Landmark& l : landmarks_) {
    if (l.name == name) return l;
  }
  throw std::invalid_argument("CathLabPlant: unknown landmark '" + name + "'");
}

Eigen::Vector3d CathLabPlant::landmarkWallPoint(const std::string& name, double t_s) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return chamberAt(motion_.at(t_s)).toTracker(landmarkOrThrow(name).wall_point_mm);
}

Eigen::Vector3d CathLabPlant::landmarkTouchPoint(const std::string& name, double t_s) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const Landmark& l = landmarkOrThrow(name);
  const ChamberPose c = chamberAt(motion_.at(t_s));
  return c.toTracker(l.wall_point_mm) - params_.catheter.tip_radius_mm * (c.R * l.outward_normal);
}

bool CathLabPlant::addTargetPoint(const std::string& name, const Eigen::Vector3d& point_chamber_mm) {
  if (!point_chamber_mm.allFinite()) throw std::invalid_argument("addTargetPoint: point must be finite");
  std::lock_guard<std::mutex> lock(mutex_);
  for (const Landmark& l : landmarks_) {
    if (l.name == name) return false;
  }
  const WallPoint w = chamber_->nearestWallPoint(point_chamber_mm);
  Landmark l;
  l.name = name;
  l.wall_point_mm = point_chamber_mm;
  l.outward_normal = w.outward_normal;
  landmarks_.push_back(l);
  return true;
}

Eigen::Vector3d CathLabPlant::trackedPositionOf(const Eigen::Vector3d& p_tracker_mm, double t_s) const {
  std::lock_guard<std::mutex> lock(mutex_);
  model::SensorPose at;
  at.position_mm = p_tracker_mm;
  return tracker_.biased(SensorSlot::Reference, at, t_s).position_mm;
}

Eigen::Vector3d CathLabPlant::trackerToChamber(const Eigen::Vector3d& p_tracker_mm, double t_s) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return chamberAt(motion_.at(t_s)).toChamber(p_tracker_mm);
}

double CathLabPlant::wallSignedDistance(const Eigen::Vector3d& p, double t_s) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const ChamberPose c = chamberAt(motion_.at(t_s));
  return chamber_->nearestWallPoint(c.toChamber(p)).signed_distance_mm * c.scale;
}

void CathLabPlant::forceSensorMissing(SensorSlot slot, double t_begin_s, double t_end_s) {
  std::lock_guard<std::mutex> lock(mutex_);
  tracker_.forceMissing(slot, t_begin_s, t_end_s);
}

void CathLabPlant::forceReferenceOutOfVolume(double t_begin_s, double t_end_s) {
  if (!(t_end_s >= t_begin_s)) throw std::invalid_argument("forceReferenceOutOfVolume: end before begin");
  std::lock_guard<std::mutex> lock(mutex_);
  reference_out_spans_.emplace_back(t_begin_s, t_end_s);
}

void CathLabPlant::setFieldDistortion(double level) {
  std::lock_guard<std::mutex> lock(mutex_);
  tracker_.setDistortion(level);
}

void CathLabPlant::setSensorPluggedIn(SensorSlot slot, bool plugged_in) {
  std::lock_guard<std::mutex> lock(mutex_);
  tracker_.setPluggedIn(slot, plugged_in);
}

}  // namespace cathnav::sim
