#pragma once
// The controller-side configuration of CathNav (catheter, robot, tracker, controller,
// calibration), parsed once at start-up from one TOML file into plain structs. The simulator's
// plant has its own file (sim/plant_params.hpp); the controller never reads it.
#include <optional>
#include <string>

#include <Eigen/Core>

#include "cathnav/config/toml_reader.hpp"
#include "cathnav/model/robot.hpp"
#include "cathnav/model/types.hpp"

namespace cathnav::config {

inline constexpr int kConfigSchemaVersion = 1;

struct TrackerConfig {
  std::string reply_format = "TX";      ///< "TX" or "BX"
  int fast_baud = 115200;               ///< COMM target after INIT
  double frame_rate_hz = 40.0;
  double stale_after_s = 0.1;           ///< watchdog: no fresh frame for this long halts motion
  double rms_slow_threshold = 0.5;      ///< above: navigator slows
  double rms_stop_threshold = 1.0;      ///< above: navigator stops
};

/// Sensor-to-shaft calibration vectors in each sensor's own frame (3.1), (3.2), Alg 3.2.
struct CalibrationConfig {
  Eigen::Vector3d v1_mm = Eigen::Vector3d::Zero();  ///< base coil S1 → O1
  Eigen::Vector3d v4_mm = Eigen::Vector3d::Zero();  ///< tip coil S2 → O4
  Eigen::Vector3d v6_mm = Eigen::Vector3d::Zero();  ///< tip coil S2 → O6
  double stop_precision_mm = 0.05;                  ///< ε_d of the Alg 3.1 t-criterion
};

struct ControllerConfig {
  double task_gain = 0.5;          ///< K_T of fig 3.14
  double joint_gain = 0.8;         ///< K_J of fig 3.14
  double joint_integral_gain = 0.0;///< PI term (0 = the thesis's P controller)
  double dls_lambda0 = 50.0;       ///< λ0 of (2.19), mm²
  double dls_w_threshold = 200.0;  ///< w_t of (2.19), |det J_p| in mm²
  double epsilon_p_mm = 1.0;       ///< ε_p of Alg 3.4
  double epsilon_q = 0.02;         ///< ε_q of Alg 3.4 (rad or mm, per joint)
  double step_mm = 2.0;            ///< straight-line planner step of the thesis
  double max_tip_speed_mm_s = 20.0;
  /// The time-parameterized planner's tip acceleration (TrapezoidalPathPlanner: p_d(t) for a
  /// streaming motion controller). A VXM program is ramped by the stages' A setting instead,
  /// which no controller here changes (navigation.md, "Trajectory planning").
  double max_tip_accel_mm_s2 = 60.0;
  int filter_window = 15;          ///< moving-average window of §5.1
  std::string filter = "moving_average";  ///< moving_average | butterworth | notch
  double heart_rate_bpm = 80.0;    ///< notch centre when filter = notch
  double workspace_radius_mm = 60.0;  ///< no target farther than this from O1 is accepted
  double brute_force_step_deg = 0.5;
  double rls_forgetting = 0.98;
  // Navigator shell (both controllers).
  double dls_d1_weight_mm = 1.0;   ///< DLS joint weight of d1 (1 = (2.18) as printed)
  int max_inner_iterations = 3;    ///< cap of Alg 3.4's joint-space loop
  int stall_window_moves = 3;      ///< moves without progress that make a stall (§5.5)
  double stall_min_progress_ratio = 0.25;  ///< measured/expected progress below this: none
  double tracker_fault_after_s = 1.0;      ///< stale tracking this long → Fault
  double move_timeout_s = 30.0;    ///< a move not completed this long after its expected duration → Fault
  double assisted_sensitivity_mm = 5.0;    ///< δp_d for a full-scale 3D input
  double jog_chunk_s = 0.25;       ///< one jog program lasts this long

  /// Nominal handle maps (§2.4.3, bench-identified): the start of online identification.
  struct Actuation {
    double knob_slope = 2.7;          ///< a of (2.23), deflection ° per knob °
    double knob_dead_zone_deg = 10.0; ///< θ0
    double knob_k3 = 0.85;            ///< backlash factor of (2.24)
    double twist_slope = 0.85;        ///< k2 of (2.25)
    double twist_backlash_deg = 6.0;  ///< reversal dead band at the handle (B2 fwd/back difference / k2)
    double travel_slope = 0.95;       ///< k1 of (2.26)
    double travel_backlash_mm = 1.0;  ///< reversal dead band at the handle
  } actuation;

  /// The `cathnav` controller (the thesis's is the section above).
  struct CathNav {
    double task_gain = 1.0;
    double joint_gain = 1.0;
    double joint_integral_gain = 0.0;
    double dls_d1_weight_mm = 50.0;
    double arrival_tolerance_mm = 0.8;   ///< heart-cycle mean distance that counts as arrived
    double hold_tolerance_mm = 1.6;      ///< drift beyond this while holding → correct
    double reference_standoff_mm = 0.8;  ///< on-tissue targets: stop short of the coil by this
    double precontact_mm = 0.0;          ///< on tissue: line up this far in front of the target first
    double stage_tolerance_mm = 1.2;     ///< … to within this, then approach until touching
    double contact_tolerance_mm = 1.6;   ///< on tissue: stopped by contact this close = arrived
    bool touch_by_band = false;          ///< on tissue: touch by the band of the beat (control::NavigatorParams)
    double touch_band_mm = 0.7;          ///< a band narrower than this at the touch level: on the wall all beat
    double touch_margin_mm = 0.3;        ///< the lowest point of the beat is put this far past the touch level
    double touch_push_cap_mm = 1.7;      ///< … and its highest point no farther than this
    double touch_side_tolerance_mm = 1.6;  ///< touching this close sideways has arrived
    double touch_lift_mm = 0.5;          ///< sliding on the wall, the tip is lifted off it this much
    double coarse_zone_mm = 4.0;         ///< farther than this: a short look is enough
    double coarse_settle_s = 0.2;        ///< that short look
    double fine_task_gain = 0.75;        ///< K_T of the corrections inside the coarse zone
    int max_fine_moves = 4;              ///< then a tip within contact_tolerance_mm has arrived
    double straight_shaft_deg = 3.0;     ///< below this deflection θ2 follows the twist map
    double stall_min_expected_mm = 2.0;  ///< moves planned shorter than this are not judged for stalls
    double max_move_mm = 40.0;           ///< longest tip displacement planned for one move
    std::string knob_hysteresis = "play";  ///< "play" or "reversal_lines" (control::KnobHysteresis)
    double knob_cam_ratio = 0.5;          ///< r_cam of (2.24) for the play model
    bool identify_online = false;        ///< RLS identification of the handle maps
    bool identify_knob_play = false;     ///< k3 of the play knob model identified while navigating
    double knob_dead_zone_search_deg = 0.0;  ///< ... and θ0 within ± this of the nominal (0: θ0 known)
    bool identify_bending_length = false;  ///< L identified from the chord |O1O4| while navigating
    bool identify_travel = false;        ///< k1 and B1 of (2.26) identified from d1 against the reference coil
    int stall_max_recoveries = 2;        ///< back-off + re-approach attempts
    double stall_backoff_mm = 5.0;       ///< travel pulled back per recovery
  } cathnav;
};

/// Watchdogs, quality reactions and cross-checks of the application threads (R1, R4–R10, R14);
/// each figure and why it was chosen: docs/architecture.md, "Safety figures".
struct SafetyConfig {
  double slow_speed_fraction = 0.3;             ///< speed scale while tracking quality is degraded
  double degraded_stop_after_s = 1.0;           ///< degraded (partially out, disturbed) this long → stop
  double sensor_lost_after_s = 0.1;             ///< a required sensor without a pose this long → pause
  double vxm_completion_margin_s = 0.3;         ///< VXM silent this long past the expected end → kill, Fault
  double vxm_completion_margin_fraction = 0.25; ///< … plus this fraction of the expected duration
  double kill_reply_timeout_s = 0.2;            ///< the `^` after a kill must arrive within this
  double following_error_travel_mm = 1.0;       ///< |register − encoder| per axis (R8)
  double following_error_twist_deg = 2.0;
  double following_error_knob_deg = 0.5;
  double following_error_latency_s = 0.1;       ///< … for longer than this → Fault
  double tip_disagreement_mm = 20.0;            ///< |tracker tip − model tip| → hold (R9)
  double tip_disagreement_fault_s = 0.5;        ///< … for longer than this → Fault
  double device_error_repeat_window_s = 30.0;   ///< a second device error within this stays down (R14)
  double homing_deadline_margin_s = 2.0;        ///< homing deadline = travel/speed + this (R10)
  double timing_fault_factor = 2.0;             ///< R13: control cycles on average this × the frame period apart → Fault
  double timing_window_s = 1.0;                 ///< … averaged over this much nominal time
};

/// The OpenIGTLink server (docs/interop.md). The table is optional so that older files still
/// load (then the server is off); when present every key is required and range-checked.
struct IgtlConfig {
  bool enabled = false;                    ///< off unless the operator turns it on
  int port = 18944;                        ///< OpenIGTLink's registered port
  std::string bind_address = "127.0.0.1";  ///< an IPv4/IPv6 literal; loopback unless configured otherwise
  bool accept_targets = false;             ///< start with "targets from network" enabled (GUI toggle at run time)
};

/// The hardware's serial ports (`cathnav --hardware`, `cathnav-cli navigate`). Optional as a
/// table; when present every key is required. An empty string means "not set here": the
/// command line or, in the console, the connection dialog names it. A set port must be an
/// absolute device path (e.g. /dev/ttyUSB0 or /dev/serial/by-id/usb-…).
struct DevicesConfig {
  std::string aurora_port;   ///< the Aurora's System Control Unit
  std::string vxm_port;      ///< the VXM pair (master unit)
  std::string encoder_port;  ///< the encoder interface (optional hardware)
};

/// What is wrong with a set of serial ports: `key` names the port at fault ("aurora_port",
/// "vxm_port", "encoder_port"), `message` says why in words that do not repeat the key.
struct PortProblem {
  std::string key;
  std::string message;
};
/// The one set of rules for serial ports, for the [devices] table and the connection dialog
/// alike: a port named must be an absolute device path and no two named may be the same
/// device; with `require_aurora_and_vxm` (connecting now) those two must be named.
std::optional<PortProblem> devicePortsProblem(const DevicesConfig& ports, bool require_aurora_and_vxm);

struct AppConfig {
  std::string source_file;
  model::CatheterParams catheter;
  model::RobotParams robot;
  TrackerConfig tracker;
  CalibrationConfig calibration;
  ControllerConfig controller;
  SafetyConfig safety;
  IgtlConfig igtl;
  DevicesConfig devices;
};

/// Loads and validates everything; throws ConfigError naming file, key and line.
AppConfig loadAppConfig(const std::string& path);
AppConfig appConfigFromToml(TomlReader& reader);
/// The default file shipped in config/ (resolved relative to the source tree or install).
std::string defaultConfigPath();

}  // namespace cathnav::config
