#pragma once
// Parameters of the simulated cath lab's physical plant: the TRUE catheter, the handle→shaft
// transfer, the right atrium, heart and breathing motion and the tracker's error model.
// They live in their own plant file (config/plant/*.toml), read through config::TomlReader,
// and the controller never sees them: the plant is deliberately not the controller's model.
// Every field's meaning and its source in the thesis is in docs/simulation.md.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>

#include "cathnav/model/types.hpp"

namespace cathnav::config {
class TomlReader;
}

namespace cathnav::sim {

inline constexpr std::int64_t kPlantSchemaVersion = 1;

/// Knob → deflection θ = 90° − θ3: (2.23) with the dead zone θ0, a play operator for the
/// reversal backlash of (2.24) and a mild end-of-range stiffening.
struct KnobTransferParams {
  double dead_zone_deg = 10.0;    ///< θ0: knob travel around zero that does not deflect
  double slope = 2.8;             ///< deflection degrees per knob degree past θ0 (2.23)
  double end_softening = 0.15;    ///< fraction of the slope lost at the full knob range
  double range_deg = 45.0;        ///< mechanical knob stop (±)
  double k3 = 0.8;                ///< (2.21)/(2.24) backlash factor, 1 = both wires taut
  double cam_ratio = 0.5;         ///< r_cam of (2.24) as a dimensionless ratio
  double min_backlash_deg = 1.0;  ///< reversal dead band at zero deflection (knob degrees)
};

/// Handle twist → θ2 (2.25): slope k2 < 1, reversal dead band (B2 = k2·backlash/2) that widens
/// with the twist wound into the body (wind-up, §6.1.2).
struct TwistTransferParams {
  double k2 = 0.8;
  double backlash_deg = 6.0;     ///< full reversal dead band at zero twist (handle degrees)
  double windup_per_deg = 0.01;  ///< growth of the half dead band per degree of wound twist
  double offset_deg = 0.0;       ///< θ2 at handle twist 0
  /// Stick-slip of the shaft in its sheath and the vessels: the shaft lags the torque-free angle
  /// of (2.25) by 0…Δ (this, shaft degrees) and slips forward when the friction texture's cell
  /// ends; 0 switches it off.
  double stick_slip_deg = 0.0;
  double stick_slip_period_deg = 4.0;  ///< shaft degrees per cell of the friction texture (> 0)
};

/// Handle travel → d1 (2.26): slope k1 ≤ 1 and a reversal dead band, so |Δd1| ≤ |Δtravel|.
struct TranslationTransferParams {
  double k1 = 0.95;
  double backlash_mm = 1.0;       ///< full reversal dead band (handle mm)
  double zero_travel_mm = 127.0;  ///< stage travel at which d1 = 0 (base at its configured pose)
};

/// How the bending section's curvature departs from constant (§4.3's d4 "curvature constancy"
/// error, present in free air): κ(s) = κ̄·(1 + ε·u + η(θ)·(1 − 3u²)), u = 2s/L − 1 ∈ [−1, 1],
/// κ̄ = θ/L. Both terms have zero mean over the section, so the tip still turns by θ (what the
/// coils measure); η > 0 concentrates the bend in the middle and shortens the chord, ε > 0 bends
/// the distal end more. Both grow with the bend, η(θ) = η_ref·(θ/θ_ref)^n and
/// ε(θ) = ε_ref·(θ/θ_ref)^n, as the pull wire compresses the section harder the further it is
/// pulled (and the stiffer part, the one carrying the tip coil, lags the more); η is capped at
/// (1 − |ε|)/2 so that κ never changes sign.
struct CurvatureProfileParams {
  double mid_excess_at_reference = 0.0;  ///< η_ref
  double distal_gradient = 0.0;          ///< ε_ref
  double reference_deflection_deg = 90.0;  ///< θ_ref
  double growth_exponent = 2.0;            ///< n
};

/// Deformation of the distal shaft by the chamber's pressure field and flow (§4.3, tables 4.2–4.7).
struct PressureParams {
  double mean_mmHg = 4.0;                          ///< pressure at the shaft base (settable at run time)
  double pulse_mmHg = 2.0;                         ///< cardiac pulsation amplitude around the mean
  double hydrostatic_mmHg_per_mm = 0.0;            ///< phantom water column: 1 mmHg per 13 mm of depth
  Eigen::Vector3d up_direction{-1.0, 0.0, 0.0};    ///< tracker frame, for the hydrostatic depth
  Eigen::Vector3d load_direction{-1.0, 0.0, 0.0};  ///< tracker frame, lateral load on the shaft
  double bend_at_zero_mm = 0.05;                   ///< lateral deflection of O4 under load at 0 mmHg
  double bend_growth_mm = 0.1;                     ///< growth term: bend = zero + growth·(exp(p/scale) − 1)
  double bend_growth_scale_mmHg = 9.0;
  double torsion_deg_per_mmHg = 0.05;   ///< twist of the bending plane against the base per mmHg
  double chord_shortening_ratio = 0.5;  ///< chord shortening per mm of bend, times sin(deflection)
};

struct BreathingParams {
  double frequency_hz = 0.25;
  double amplitude_mm = 5.0;
  Eigen::Vector3d direction{0.0, 1.0, 0.0};  ///< tracker frame, moves base, chamber and targets
};

struct HeartParams {
  double rate_bpm = 90.0;
  double second_harmonic = 0.35;      ///< relative amplitude of 2f in the cardiac waveform
  double chamber_amplitude_mm = 2.5;  ///< wall translation
  Eigen::Vector3d chamber_direction{0.0, 0.6, -0.8};
  double wall_pulsation = 0.03;    ///< relative change of the chamber size over a beat
  double base_amplitude_mm = 1.5;  ///< shaft base translation
  Eigen::Vector3d base_direction{0.0, 0.8, -0.6};
  double base_phase_lag_deg = 40.0;
  double shaft_flex_mm = 0.8;  ///< lateral flex of the distal shaft by the beating wall/flow
  Eigen::Vector3d flex_direction{0.0, 0.0, 1.0};
  double reference_sway_mm = 3.0;  ///< extra sway of the flexible reference coil
  /// Heart-rate variability: the rate is rate_bpm·(1 + rsa·sin(breathing) + slow·sin(2π·0.1 Hz·t)),
  /// respiratory sinus arrhythmia locked to the breathing plus a slow (Mayer-wave) drift.
  double rsa_fraction = 0.0;
  double slow_variation_fraction = 0.0;
};

/// The right atrium: an ellipsoid in its own chamber frame, plus the vein lumen the shaft
/// comes through (inside that lumen the tip is free).
struct ChamberParams {
  Eigen::Vector3d center_mm{0.0, 0.0, -200.0};  ///< tracker frame
  Eigen::Vector3d axis_x{0.0, 1.0, 0.0};        ///< chamber x (superior) in the tracker frame
  Eigen::Vector3d axis_y{0.0, 0.0, -1.0};       ///< chamber y (lateral), orthogonalised to x
  Eigen::Vector3d semi_axes_mm{22.5, 20.0, 17.5};
  double vein_radius_mm = 8.0;
  /// A triangle mesh (STL, OBJ, PLY) of the wall in the chamber frame, mm, instead of the
  /// ellipsoid (which then only sizes the scene); the path as resolved (relative paths are
  /// relative to the plant file). Empty: the ellipsoid.
  std::string mesh_file;
};

struct ContactParams {
  double stick_threshold_mm = 0.8;    ///< lateral push the stuck tip resists at zero wall push
  double friction_coefficient = 0.4;  ///< extra resistance per mm of wall push
};

struct LandmarkParams {
  std::string name;
  Eigen::Vector3d direction_chamber{1.0, 0.0, 0.0};  ///< ray from the chamber centre to the wall
};
inline constexpr int kLandmarkCount = 3;

/// Shaft base frame O0 at d1 = 0 (non-twisting; z along the shaft, x = bending direction at
/// θ2 = 0). O1 = O0 + d1·z.
struct BasePoseParams {
  Eigen::Vector3d position_mm{0.0, -55.0, -190.0};
  Eigen::Vector3d axis_z{0.0, 1.0, 0.0};
  Eigen::Vector3d axis_x{0.0, 0.0, -1.0};
};

/// Rigid coil mounts (the calibration vectors of Alg 3.1/3.2 are the inverse of these).
struct SensorMountParams {
  Eigen::Vector3d base_position_mm{0.0, 1.57, -4.5};  ///< S1 centre in the twisting O1 frame
  Eigen::Vector3d base_rpy_deg{0.0, 0.0, 0.0};
  Eigen::Vector3d tip_position_mm{0.0, 1.57, 4.5};  ///< S2 centre in the tip-segment frame at O4
  Eigen::Vector3d tip_rpy_deg{0.0, 0.0, 0.0};
  double reference_coil_radius_mm = 0.4;  ///< S3 lies on the wall, centre this far inside
};

/// Aurora error model (§3.3): precision = per-frame RMS, accuracy = fixed per-seed RMS bias.
struct TrackerErrorParams {
  double precision_mm = 0.4;
  double precision_deg = 0.2;
  double accuracy_mm = 0.6;
  double accuracy_deg = 0.4;
  double bias_gradient = 0.002;  ///< non-rigid part of the bias, mm per mm from the bias centre
  double bias_drift_mm = 0.1;    ///< slowly varying part
  double bias_drift_period_s = 90.0;
  double missing_probability = 0.001;  ///< per sensor and frame
  Eigen::Vector3d volume_min_mm{-250.0, -250.0, -550.0};
  Eigen::Vector3d volume_max_mm{250.0, 250.0, -50.0};
  double partial_margin_mm = 10.0;  ///< inside the boundary by less than this: partially out
  double lost_margin_mm = 100.0;    ///< outside the boundary by more than this: MISSING
  double rms_error_nominal = 0.05;
  double rms_error_per_distortion = 0.5;
  double noise_per_distortion = 1.0;  ///< noise multiplier added per unit of distortion
  double bias_mm_per_distortion = 2.0;
};

struct PlantParams {
  std::string name = "default";
  std::uint64_t seed = 1;
  model::CatheterParams catheter{51.5, 5.3, 1.17};  ///< the TRUE shaft
  CurvatureProfileParams curvature;
  KnobTransferParams knob;
  TwistTransferParams twist;
  TranslationTransferParams translation;
  PressureParams pressure;
  BreathingParams breathing;
  HeartParams heart;
  ChamberParams chamber;
  ContactParams contact;
  std::array<LandmarkParams, kLandmarkCount> landmarks{};
  std::string reference_landmark = "high_ra";
  BasePoseParams base;
  SensorMountParams mounts;
  TrackerErrorParams tracker;
  model::HandlePosition start_handle{127.0, 0.0, 14.0};
};

/// Reads every key of the plant schema (all required), then reader.finish(): a missing,
/// unknown, mistyped or out-of-range key, or an inconsistent combination, is a ConfigError.
PlantParams plantParamsFromToml(config::TomlReader& reader);
/// Same, from a file (config/plant/default.toml, config/plant/bench-phantom.toml).
PlantParams loadPlantParams(const std::string& path);

/// Rotation whose z (resp. x) column is `z` and whose x column is `x` orthogonalised to it.
Eigen::Matrix3d frameFromZX(const Eigen::Vector3d& z, const Eigen::Vector3d& x);
Eigen::Matrix3d frameFromXY(const Eigen::Vector3d& x, const Eigen::Vector3d& y);
/// Roll-pitch-yaw (about x, then y, then z of the fixed frame: R = Rz·Ry·Rx), degrees.
Eigen::Matrix3d rotationFromRpyDeg(const Eigen::Vector3d& rpy_deg);

}  // namespace cathnav::sim
