#pragma once
// The physical plant of the simulated cath lab: a SteeroCath-T-like catheter whose true
// geometry and handle transfer differ from the controller's nominal model, inside a beating,
// breathing right atrium, watched by a noisy Aurora. Deterministic for a seed; time is always
// an argument (no clock is read), so it runs as fast as the caller steps it.
//
//   CathLabPlant plant(loadPlantParams("config/plant/default.toml"));
//   plant.advance(stage_positions, t);     // stages' actual handle position at time t
//   PlantTruth truth = plant.truth();      // ground truth for benchmarks and tests
//   TrackerSample s = plant.measure(t);    // what the Aurora reports for a frame at t
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "cathnav/model/types.hpp"
#include "cathnav/sim/anatomy.hpp"
#include "cathnav/sim/plant_motion.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "cathnav/sim/plant_sensors.hpp"
#include "cathnav/sim/plant_transfer.hpp"
#include "cathnav/sim/tracker_source.hpp"

namespace cathnav::sim {

/// Ground truth at the last advance(), all in the tracker frame.
struct PlantTruth {
  double t_s = 0.0;
  model::HandlePosition handle;
  model::ShaftJoints joints;                                         ///< true d1, θ2, θ3 after the handle transfer
  double deflection_deg = 0.0;                                       ///< θ = 90° − θ3
  double pressure_mmHg = 0.0;                                        ///< pressure the shaft felt
  Eigen::Isometry3d T_tracker_base = Eigen::Isometry3d::Identity();  ///< O0 (non-twisting), moving
  Eigen::Isometry3d T_tracker_o1 = Eigen::Isometry3d::Identity();    ///< O1 frame twisted by θ2
  Eigen::Isometry3d T_tracker_tip = Eigen::Isometry3d::Identity();   ///< tip segment frame at O4, z → O6
  Eigen::Vector3d o1_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d o4_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d o6_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d free_o6_mm = Eigen::Vector3d::Zero();  ///< where the tip would be without the wall
  bool in_contact = false;
  bool slipping = false;                                      ///< in contact and dragged along the wall this step
  double wall_push_mm = 0.0;                                  ///< how far past the wall the free tip would be
  std::array<model::SensorPose, kSensorCount> sensors{};      ///< true coil poses (S1, S2, S3)
  std::string target_landmark;                                ///< where the reference coil sits
  Eigen::Vector3d target_wall_mm = Eigen::Vector3d::Zero();   ///< the landmark on the moving wall
  Eigen::Vector3d target_touch_mm = Eigen::Vector3d::Zero();  ///< tip-centre position touching it
};

class CathLabPlant final : public TrackerSource {
 public:
  /// Seeded from params.seed.
  explicit CathLabPlant(PlantParams params);
  CathLabPlant(PlantParams params, std::uint64_t seed);

  /// Moves the plant to time t_s with the stages' actual handle position. The catheter starts
  /// as if placed by hand at params().start_handle; a first handle far from it is reached
  /// through the hysteresis like any other move. Times must not go backwards (earlier times
  /// are treated as the current time).
  void advance(const model::HandlePosition& handle, double t_s);
  PlantTruth truth() const;
  /// A frame taken at t_s: advances to t_s with the last handle position first if needed.
  TrackerSample measure(double t_s);
  /// TrackerSource (for the Aurora emulator's thread): same as measure().
  TrackerSample sample(double t_s) override;

  model::HandlePosition startHandle() const { return params_.start_handle; }
  /// The parameters in force (the setters below change pressure and heart rate in it); read it
  /// from the thread that calls those setters.
  const PlantParams& params() const { return params_; }

  // ---- scenario controls -------------------------------------------------------------------
  /// Mean pressure at the shaft base (the phantom's water column, or the chamber's pressure).
  void setChamberPressure(double mmHg);
  void setHeartRate(double rate_bpm, double t_s);
  /// Moves the reference coil to a named landmark; false for an unknown name.
  bool setTargetLandmark(const std::string& name);
  /// The named targets (not while addTargetPoint runs on another thread).
  const std::vector<Landmark>& landmarks() const { return landmarks_; }
  std::optional<Landmark> landmark(const std::string& name) const;
  /// Landmark on the wall (tracker frame) at t_s, and the tip-centre point that touches it
  /// (moved inward along the wall normal by the tip radius).
  Eigen::Vector3d landmarkWallPoint(const std::string& name, double t_s) const;
  Eigen::Vector3d landmarkTouchPoint(const std::string& name, double t_s) const;
  /// Signed distance (mm, < 0 inside) of a tracker-frame point to the chamber wall at t_s.
  double wallSignedDistance(const Eigen::Vector3d& p_tracker_mm, double t_s) const;
  /// Adds a target the reference coil can be put on (setTargetLandmark): `point_chamber_mm` in
  /// the chamber frame at rest, on the wall or inside the chamber (it then moves with the
  /// chamber like a point of the blood pool); the coil's normal is the nearest wall point's.
  /// False if the name is taken. Used by the random protocol of the navigation benchmark.
  bool addTargetPoint(const std::string& name, const Eigen::Vector3d& point_chamber_mm);
  /// Where the tracker's field puts a coil that truly sits at `p_tracker_mm` at t_s: the
  /// accuracy error (the per-seed bias field, its drift, distortion) without the per-frame
  /// noise. A third coil held on a key point in a calibration (Alg 3.1/3.2) reads in this same
  /// field as the shaft coils, so its reading is this plus noise.
  Eigen::Vector3d trackedPositionOf(const Eigen::Vector3d& p_tracker_mm, double t_s) const;
  /// A tracker-frame point expressed in the chamber frame at rest, for the chamber as it is at t_s.
  Eigen::Vector3d trackerToChamber(const Eigen::Vector3d& p_tracker_mm, double t_s) const;

  /// The free (no-wall) tip O6 in the tracker frame for given true joints at t_s, with the
  /// plant's pressure deformation. For reachability searches and model-error checks.
  Eigen::Vector3d freeTipFor(const model::ShaftJoints& q, double t_s) const;

  // ---- fault hooks -----------------------------------------------------------------------
  void forceSensorMissing(SensorSlot slot, double t_begin_s, double t_end_s);
  /// Pulls the reference coil out past the tracker volume for [t_begin_s, t_end_s).
  void forceReferenceOutOfVolume(double t_begin_s, double t_end_s);
  void setFieldDistortion(double level);
  void setSensorPluggedIn(SensorSlot slot, bool plugged_in);

 private:
  struct Shape;
  struct ChamberPose;

  void stepLocked(const model::HandlePosition& handle, double t_s);
  TrackerSample measureLocked(double t_s);
  ChamberPose chamberAt(const MotionSample& m) const;
  Eigen::Isometry3d baseAt(const MotionSample& m) const;
  Shape freeShape(const model::ShaftJoints& q, const Eigen::Isometry3d& T_tracker_base, const MotionSample& m) const;
  /// Base-frame displacement of the section's end (and tip) from the constant-curvature shape
  /// caused by the curvature profile (CurvatureProfileParams).
  Eigen::Vector3d curvatureDeviation(const model::ShaftJoints& q) const;
  bool inVeinLumen(const Eigen::Vector3d& p_tracker_mm, const Eigen::Isometry3d& T_tracker_base,
                   const ChamberPose& chamber) const;
  model::SensorPose referenceCoilPose(const MotionSample& m, double t_s) const;
  const Landmark& landmarkOrThrow(const std::string& name) const;

  PlantParams params_;
  std::uint64_t seed_;
  Eigen::Isometry3d T_tracker_base_rest_ = Eigen::Isometry3d::Identity();
  Eigen::Matrix3d R_tracker_chamber_ = Eigen::Matrix3d::Identity();
  Eigen::Isometry3d T_o1_s1_ = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d T_tip_s2_ = Eigen::Isometry3d::Identity();
  std::unique_ptr<ChamberSurface> chamber_;
  std::vector<Landmark> landmarks_;
  PhysiologicalMotion motion_;
  TrackerErrorModel tracker_;
  HandleToShaftTransfer transfer_;

  void fillSensorsLocked() const;

  mutable std::mutex mutex_;
  mutable PlantTruth truth_;
  mutable bool sensors_filled_ = false;
  MotionSample truth_motion_;
  bool started_ = false;
  model::HandlePosition last_handle_;
  // Stick point of the tip on the wall, chamber frame at rest (moves and scales with the wall).
  bool stuck_ = false;
  Eigen::Vector3d stick_wall_chamber_mm_ = Eigen::Vector3d::Zero();
  int reference_index_ = 0;
  std::vector<std::pair<double, double>> reference_out_spans_;
};

}  // namespace cathnav::sim
