#include "cathnav/config/app_config.hpp"

#include <cstdlib>

#include <arpa/inet.h>

namespace cathnav::config {
namespace {

void readAxis(TomlReader& r, const std::string& name, model::AxisParams& a, double hard_min, double hard_max) {
  const std::string p = "robot." + name + ".";
  a.vxm_unit = static_cast<int>(r.integer(p + "vxm_unit", 0, 1));
  a.vxm_motor = static_cast<int>(r.integer(p + "vxm_motor", 1, 4));
  if ((a.vxm_unit == 0) != (a.vxm_motor <= 2)) {
    throw ConfigError(r.fileName() + ": key '" + p + "vxm_motor': motors 1-2 are on the master (unit 0), 3-4 on the slave (unit 1)");
  }
  a.steps_per_rev = r.number(p + "steps_per_rev", 1, 100000);
  a.units_per_rev = r.number(p + "units_per_rev", 1e-6, 3600);
  a.min_units = r.number(p + "min", hard_min, hard_max);
  a.max_units = r.number(p + "max", hard_min, hard_max);
  if (a.max_units <= a.min_units) {
    throw ConfigError(r.fileName() + ": key '" + p + "max': must be greater than " + p + "min");
  }
  a.max_speed_units_s = r.number(p + "max_speed", 1e-6, 1e6);
  // VXM speeds are 1…6000 steps/s: a limit the controller cannot command is a config error.
  if (a.max_speed_units_s / a.unitsPerStep() > 6000.0 + 1e-9) {
    throw ConfigError(r.fileName() + ": key '" + p + "max_speed': exceeds the VXM's 6000 steps/s");
  }
  a.acceleration = static_cast<int>(r.integer(p + "acceleration", 1, 127));
  a.encoder_counts_per_rev = r.number(p + "encoder_counts_per_rev", 1, 1e7);
  a.sign_inverted = r.boolean(p + "sign_inverted");
}

bool isIpLiteral(const std::string& text) {
  unsigned char buf[16];
  return inet_pton(AF_INET, text.c_str(), buf) == 1 || inet_pton(AF_INET6, text.c_str(), buf) == 1;
}

Eigen::Vector3d vec3(TomlReader& r, const std::string& key, double lim) {
  const auto v = r.numbers(key, 3, -lim, lim);
  return {v[0], v[1], v[2]};
}

}  // namespace

AppConfig appConfigFromToml(TomlReader& r) {
  AppConfig c;
  c.source_file = r.fileName();
  const auto version = r.integer("schema_version", 1, 1000);
  if (version != kConfigSchemaVersion) {
    throw ConfigError(r.fileName() + ": key 'schema_version': this CathNav reads version " +
                      std::to_string(kConfigSchemaVersion) + ", the file is version " + std::to_string(version));
  }
  c.catheter.bending_length_mm = r.number("catheter.bending_length_mm", 5, 200);
  c.catheter.tip_length_mm = r.number("catheter.tip_length_mm", 0.5, 50);
  c.catheter.tip_radius_mm = r.number("catheter.tip_radius_mm", 0.1, 5);

  // Hard bounds are the manufacturer's: the twist may never exceed ±540°, the knob ±45°.
  readAxis(r, "travel", c.robot.axis(model::Axis::Travel), -1000, 1000);
  readAxis(r, "twist", c.robot.axis(model::Axis::Twist), -540, 540);
  readAxis(r, "knob", c.robot.axis(model::Axis::Knob), -45, 45);
  c.robot.vxm_baud = static_cast<int>(r.integer("robot.vxm_baud", 9600, 38400));
  if (c.robot.vxm_baud != 9600 && c.robot.vxm_baud != 19200 && c.robot.vxm_baud != 38400) {
    throw ConfigError(r.fileName() + ": key 'robot.vxm_baud': the VXM runs at 9600, 19200 or 38400");
  }

  c.tracker.reply_format = r.string("tracker.reply_format", {"TX", "BX"});
  c.tracker.fast_baud = static_cast<int>(r.integer("tracker.fast_baud", 9600, 1228739));
  c.tracker.frame_rate_hz = r.number("tracker.frame_rate_hz", 1, 100);
  c.tracker.stale_after_s = r.number("tracker.stale_after_s", 0.01, 2);
  c.tracker.rms_slow_threshold = r.number("tracker.rms_slow_threshold", 0, 10);
  c.tracker.rms_stop_threshold = r.number("tracker.rms_stop_threshold", 0, 10);
  if (c.tracker.rms_stop_threshold < c.tracker.rms_slow_threshold) {
    throw ConfigError(r.fileName() + ": key 'tracker.rms_stop_threshold': must be ≥ tracker.rms_slow_threshold");
  }

  c.calibration.v1_mm = vec3(r, "calibration.v1_mm", 100);
  c.calibration.v4_mm = vec3(r, "calibration.v4_mm", 100);
  c.calibration.v6_mm = vec3(r, "calibration.v6_mm", 100);
  c.calibration.stop_precision_mm = r.number("calibration.stop_precision_mm", 1e-4, 10);

  auto& k = c.controller;
  k.task_gain = r.number("controller.task_gain", 0, 10);
  k.joint_gain = r.number("controller.joint_gain", 0, 10);
  k.joint_integral_gain = r.number("controller.joint_integral_gain", 0, 10);
  k.dls_lambda0 = r.number("controller.dls_lambda0", 0, 1e6);
  k.dls_w_threshold = r.number("controller.dls_w_threshold", 0, 1e6);
  k.epsilon_p_mm = r.number("controller.epsilon_p_mm", 0.01, 20);
  k.epsilon_q = r.number("controller.epsilon_q", 1e-5, 1);
  k.step_mm = r.number("controller.step_mm", 0.01, 50);
  k.max_tip_speed_mm_s = r.number("controller.max_tip_speed_mm_s", 0.1, 200);
  k.max_tip_accel_mm_s2 = r.number("controller.max_tip_accel_mm_s2", 0.1, 5000);
  k.filter_window = static_cast<int>(r.integer("controller.filter_window", 1, 400));
  k.filter = r.string("controller.filter", {"moving_average", "butterworth", "notch"});
  k.heart_rate_bpm = r.number("controller.heart_rate_bpm", 30, 240);
  k.workspace_radius_mm = r.number("controller.workspace_radius_mm", 1, 500);
  k.brute_force_step_deg = r.number("controller.brute_force_step_deg", 0.05, 10);
  k.rls_forgetting = r.number("controller.rls_forgetting", 0.5, 1);
  k.dls_d1_weight_mm = r.number("controller.dls_d1_weight_mm", 0.01, 1000);
  k.max_inner_iterations = static_cast<int>(r.integer("controller.max_inner_iterations", 1, 100));
  k.stall_window_moves = static_cast<int>(r.integer("controller.stall_window_moves", 1, 50));
  k.stall_min_progress_ratio = r.number("controller.stall_min_progress_ratio", 0, 1);
  k.tracker_fault_after_s = r.number("controller.tracker_fault_after_s", 0.01, 60);
  if (k.tracker_fault_after_s < c.tracker.stale_after_s) {
    throw ConfigError(r.fileName() + ": key 'controller.tracker_fault_after_s': must be ≥ tracker.stale_after_s");
  }
  k.move_timeout_s = r.number("controller.move_timeout_s", 0.1, 600);
  k.assisted_sensitivity_mm = r.number("controller.assisted_sensitivity_mm", 0.01, 50);
  k.jog_chunk_s = r.number("controller.jog_chunk_s", 0.01, 10);
  auto& ka = k.actuation;
  ka.knob_slope = r.number("controller.actuation.knob_slope", 0.1, 20);
  ka.knob_dead_zone_deg = r.number("controller.actuation.knob_dead_zone_deg", 0, 40);
  ka.knob_k3 = r.number("controller.actuation.knob_k3", 0, 1);
  ka.twist_slope = r.number("controller.actuation.twist_slope", 0.05, 2);
  ka.twist_backlash_deg = r.number("controller.actuation.twist_backlash_deg", 0, 90);
  ka.travel_slope = r.number("controller.actuation.travel_slope", 0.05, 1);
  ka.travel_backlash_mm = r.number("controller.actuation.travel_backlash_mm", 0, 50);
  auto& kc = k.cathnav;
  kc.task_gain = r.number("controller.cathnav.task_gain", 0.01, 2);
  kc.joint_gain = r.number("controller.cathnav.joint_gain", 0.01, 2);
  kc.joint_integral_gain = r.number("controller.cathnav.joint_integral_gain", 0, 2);
  kc.dls_d1_weight_mm = r.number("controller.cathnav.dls_d1_weight_mm", 0.01, 1000);
  kc.arrival_tolerance_mm = r.number("controller.cathnav.arrival_tolerance_mm", 0.05, 20);
  kc.hold_tolerance_mm = r.number("controller.cathnav.hold_tolerance_mm", 0.05, 50);
  if (kc.hold_tolerance_mm < kc.arrival_tolerance_mm) {
    throw ConfigError(r.fileName() + ": key 'controller.cathnav.hold_tolerance_mm': must be ≥ arrival_tolerance_mm");
  }
  kc.reference_standoff_mm = r.number("controller.cathnav.reference_standoff_mm", 0, 10);
  kc.precontact_mm = r.number("controller.cathnav.precontact_mm", 0, 20);
  kc.stage_tolerance_mm = r.number("controller.cathnav.stage_tolerance_mm", 0.05, 20);
  kc.contact_tolerance_mm = r.number("controller.cathnav.contact_tolerance_mm", 0.05, 20);
  if (kc.contact_tolerance_mm < kc.arrival_tolerance_mm) {
    throw ConfigError(r.fileName() + ": key 'controller.cathnav.contact_tolerance_mm': must be ≥ arrival_tolerance_mm");
  }
  kc.touch_by_band = r.boolean("controller.cathnav.touch_by_band");
  kc.touch_band_mm = r.number("controller.cathnav.touch_band_mm", 0.05, 10);
  kc.touch_margin_mm = r.number("controller.cathnav.touch_margin_mm", 0, 5);
  kc.touch_push_cap_mm = r.number("controller.cathnav.touch_push_cap_mm", 0, 10);
  kc.touch_side_tolerance_mm = r.number("controller.cathnav.touch_side_tolerance_mm", 0.05, 20);
  kc.touch_lift_mm = r.number("controller.cathnav.touch_lift_mm", 0, 5);
  kc.coarse_zone_mm = r.number("controller.cathnav.coarse_zone_mm", 0.1, 100);
  kc.coarse_settle_s = r.number("controller.cathnav.coarse_settle_s", 0.025, 5);
  kc.fine_task_gain = r.number("controller.cathnav.fine_task_gain", 0.05, 1);
  kc.max_fine_moves = static_cast<int>(r.integer("controller.cathnav.max_fine_moves", 1, 100));
  kc.straight_shaft_deg = r.number("controller.cathnav.straight_shaft_deg", 0.0, 44.0);
  kc.stall_min_expected_mm = r.number("controller.cathnav.stall_min_expected_mm", 0, 50);
  kc.max_move_mm = r.number("controller.cathnav.max_move_mm", 0.5, 200);
  kc.knob_hysteresis = r.string("controller.cathnav.knob_hysteresis", {"reversal_lines", "play"});
  kc.knob_cam_ratio = r.number("controller.cathnav.knob_cam_ratio", 0, 10);
  if (kc.knob_hysteresis == "play" && 0.5 * kc.knob_cam_ratio * (1.0 - ka.knob_k3) >= 1.0) {
    throw ConfigError(r.fileName() + ": key 'controller.cathnav.knob_cam_ratio': r_cam(1 − knob_k3)/2 must be < 1 for the play model");
  }
  kc.identify_online = r.boolean("controller.cathnav.identify_online");
  if (kc.identify_online && kc.knob_hysteresis == "play") {
    throw ConfigError(r.fileName() + ": key 'controller.cathnav.identify_online': the online identification fits the "
                      "reversal-line knob model; set knob_hysteresis = \"reversal_lines\" to use it");
  }
  kc.identify_knob_play = r.boolean("controller.cathnav.identify_knob_play");
  if (kc.identify_knob_play && kc.knob_hysteresis != "play") {
    throw ConfigError(r.fileName() + ": key 'controller.cathnav.identify_knob_play': identifies the play knob model's k3; "
                      "set knob_hysteresis = \"play\" to use it");
  }
  kc.knob_dead_zone_search_deg = r.number("controller.cathnav.knob_dead_zone_search_deg", 0.0, 20.0);
  if (kc.knob_dead_zone_search_deg > 0.0 && !kc.identify_knob_play) {
    throw ConfigError(r.fileName() + ": key 'controller.cathnav.knob_dead_zone_search_deg': the dead zone is searched "
                      "by the play identifier; set identify_knob_play = true or the search to 0");
  }
  kc.identify_bending_length = r.boolean("controller.cathnav.identify_bending_length");
  kc.identify_travel = r.boolean("controller.cathnav.identify_travel");
  kc.stall_max_recoveries = static_cast<int>(r.integer("controller.cathnav.stall_max_recoveries", 0, 10));
  kc.stall_backoff_mm = r.number("controller.cathnav.stall_backoff_mm", 0, 50);

  auto& s = c.safety;
  s.slow_speed_fraction = r.number("safety.slow_speed_fraction", 0.05, 1);
  s.degraded_stop_after_s = r.number("safety.degraded_stop_after_s", 0.05, 30);
  s.sensor_lost_after_s = r.number("safety.sensor_lost_after_s", 0, 2);
  s.vxm_completion_margin_s = r.number("safety.vxm_completion_margin_s", 0.01, 5);
  s.vxm_completion_margin_fraction = r.number("safety.vxm_completion_margin_fraction", 0, 2);
  s.kill_reply_timeout_s = r.number("safety.kill_reply_timeout_s", 0.01, 2);
  s.following_error_travel_mm = r.number("safety.following_error_travel_mm", 0.01, 20);
  s.following_error_twist_deg = r.number("safety.following_error_twist_deg", 0.01, 90);
  s.following_error_knob_deg = r.number("safety.following_error_knob_deg", 0.01, 20);
  s.following_error_latency_s = r.number("safety.following_error_latency_s", 0.01, 2);
  s.tip_disagreement_mm = r.number("safety.tip_disagreement_mm", 0.5, 100);
  s.tip_disagreement_fault_s = r.number("safety.tip_disagreement_fault_s", 0.01, 10);
  s.device_error_repeat_window_s = r.number("safety.device_error_repeat_window_s", 0, 3600);
  s.homing_deadline_margin_s = r.number("safety.homing_deadline_margin_s", 0.1, 60);
  s.timing_fault_factor = r.number("safety.timing_fault_factor", 1.2, 10);
  s.timing_window_s = r.number("safety.timing_window_s", 0.1, 10);

  // [igtl] is optional as a whole (a file written before the server existed still loads);
  // a table that is there must be complete.
  if (r.has("igtl")) {
    auto& g = c.igtl;
    g.enabled = r.boolean("igtl.enabled");
    // Port 0 would mean "any free port", which no client could be told about: 1..65535.
    g.port = static_cast<int>(r.integer("igtl.port", 1, 65535));
    g.bind_address = r.string("igtl.bind_address");
    if (!isIpLiteral(g.bind_address)) {
      throw ConfigError(r.fileName() + ": key 'igtl.bind_address': '" + g.bind_address +
                        "' is not an IPv4 or IPv6 address (host names are not resolved; use 127.0.0.1 or ::1 for this machine only)");
    }
    g.accept_targets = r.boolean("igtl.accept_targets");
  }
  // [devices] is optional too: without it every port comes from the command line or the dialog.
  if (r.has("devices")) {
    c.devices.aurora_port = r.string("devices.aurora_port");
    c.devices.vxm_port = r.string("devices.vxm_port");
    c.devices.encoder_port = r.string("devices.encoder_port");
    if (const auto problem = devicePortsProblem(c.devices, false)) {
      throw ConfigError(r.fileName() + ": key 'devices." + problem->key + "': " + problem->message +
                        " (\"\" leaves the port to the command line)");
    }
  }
  r.finish();
  return c;
}

std::optional<PortProblem> devicePortsProblem(const DevicesConfig& p, bool require_aurora_and_vxm) {
  if (require_aurora_and_vxm && p.aurora_port.empty()) return PortProblem{"aurora_port", "the Aurora's port is not chosen"};
  if (require_aurora_and_vxm && p.vxm_port.empty()) return PortProblem{"vxm_port", "the VXM's port is not chosen"};
  const std::pair<const char*, const std::string*> ports[] = {
      {"aurora_port", &p.aurora_port}, {"vxm_port", &p.vxm_port}, {"encoder_port", &p.encoder_port}};
  for (const auto& [key, port] : ports) {
    if (!port->empty() && port->front() != '/') {
      return PortProblem{key, "'" + *port + "' is not an absolute device path (e.g. /dev/ttyUSB0)"};
    }
  }
  if (!p.aurora_port.empty() && p.aurora_port == p.vxm_port) {
    return PortProblem{"vxm_port", "the Aurora and the VXM cannot share a port: both name the same device " + p.vxm_port};
  }
  if (!p.encoder_port.empty() && (p.encoder_port == p.aurora_port || p.encoder_port == p.vxm_port)) {
    return PortProblem{"encoder_port", "the encoder interface cannot share a port with the Aurora or the VXM (" + p.encoder_port + ")"};
  }
  return std::nullopt;
}

AppConfig loadAppConfig(const std::string& path) {
  TomlReader r = TomlReader::fromFile(path);
  return appConfigFromToml(r);
}

std::string defaultConfigPath() {
  if (const char* dir = std::getenv("CATHNAV_CONFIG_DIR")) return std::string(dir) + "/cathnav.toml";
  return std::string(CATHNAV_CONFIG_DIR) + "/cathnav.toml";
}

}  // namespace cathnav::config
