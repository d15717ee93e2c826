#pragma once
// Breathing and heartbeat as functions of time only (no state advanced by stepping), so the
// plant gives the same motion however finely or coarsely it is stepped.
#include <Eigen/Core>
#include <cstdint>

#include "cathnav/sim/plant_params.hpp"

namespace cathnav::sim {

/// Everything the plant needs from the motion at one instant, evaluated together (one sine for
/// breathing, one sine/cosine pair for the heart).
struct MotionSample {
  double cardiac_wave = 0.0;  ///< drives the pressure pulse and wall size
  double chamber_scale = 1.0;
  Eigen::Vector3d base_displacement_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d chamber_displacement_mm = Eigen::Vector3d::Zero();
  Eigen::Vector3d shaft_flex_mm = Eigen::Vector3d::Zero();
  double reference_sway_mm = 0.0;
};

class PhysiologicalMotion {
 public:
  /// Phases are drawn once from `seed`; everything after that is deterministic in t.
  PhysiologicalMotion(const BreathingParams& breathing, const HeartParams& heart, std::uint64_t seed);

  MotionSample at(double t_s) const;

  /// Normalised waveforms in [−1, 1].
  double breathingWave(double t_s) const;
  double cardiacWave(double t_s, double lag_rad = 0.0) const;

  /// Displacements in the tracker frame (mm). Breathing moves base, wall and targets alike.
  Eigen::Vector3d baseDisplacement_mm(double t_s) const;
  Eigen::Vector3d chamberDisplacement_mm(double t_s) const;
  /// Uniform scale of the chamber about its centre (1 ± wall_pulsation).
  double chamberScale(double t_s) const;
  /// Lateral load on the distal shaft from the beating wall and flow (mm of O4 deflection).
  Eigen::Vector3d shaftFlex_mm(double t_s) const;
  /// Extra sway of the reference coil along its wall tangent (mm, signed).
  double referenceSway_mm(double t_s) const;

  /// Changes the heart rate at t_s without a jump in the cardiac phase.
  void setHeartRate(double rate_bpm, double t_s);
  double heartRate_bpm() const { return heart_.rate_bpm; }
  /// The rate at t with its variability (the derivative of the cardiac phase, in beats/min).
  double instantaneousHeartRate_bpm(double t_s) const;

  /// The cardiac phase at t (rad, unwrapped); one beat per 2π.
  double cardiacPhase(double t_s) const;

 private:
  /// The cardiac phase without its constant φ0 for a base rate: ∫ 2π f(t) dt.
  double phaseIntegral(double rate_bpm, double t_s) const;
  /// The cardiac waveform at a fixed lag from (sin φ, cos φ) of the current phase.
  struct Lagged {
    double c1 = 1.0, s1 = 0.0, c2 = 1.0, s2 = 0.0;
  };
  Lagged lagged(double lag_rad) const;
  double waveFrom(const Lagged& l, double s, double c) const;

  BreathingParams breathing_;
  HeartParams heart_;
  double breathing_phase_rad_ = 0.0;
  double cardiac_phase0_rad_ = 0.0;
  double sway_phase_rad_ = 0.0;
  double harmonic_phase_rad_ = 0.0;
  double cardiac_norm_ = 1.0;
  double slow_variation_phase_rad_ = 0.0;
  Lagged lag_none_, lag_base_, lag_flex_, lag_sway_;
};

}  // namespace cathnav::sim
