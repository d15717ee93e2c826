// Controller configuration → navigator parameters (the one mapping; the GUI, the control thread
// and the benchmarks all use it).
#include <algorithm>
#include <cmath>

#include "cathnav/app/nav_bench.hpp"
#include "cathnav/common/numbers.hpp"

namespace cathnav::app {
model::CalibrationVectors calibrationFrom(const config::AppConfig& cfg) {
  model::CalibrationVectors v;
  v.v1_sensor = cfg.calibration.v1_mm;
  v.v4_sensor = cfg.calibration.v4_mm;
  v.v6_sensor = cfg.calibration.v6_mm;
  return v;
}

control::NavigatorParams navigatorParamsFrom(const config::AppConfig& cfg, control::ControllerKind kind) {
  using namespace control;
  const auto& k = cfg.controller;
  const bool baseline = kind == ControllerKind::Baseline;
  NavigatorParams p;
  p.kind = kind;

  p.gains.task_gain = baseline ? k.task_gain : k.cathnav.task_gain;
  p.gains.joint_gain = baseline ? k.joint_gain : k.cathnav.joint_gain;
  p.gains.joint_integral_gain = baseline ? k.joint_integral_gain : k.cathnav.joint_integral_gain;
  p.gains.integral_limit = 0.5;  // rad or mm of accumulated joint error (anti-windup)
  p.gains.dls = {k.dls_lambda0, k.dls_w_threshold, baseline ? k.dls_d1_weight_mm : k.cathnav.dls_d1_weight_mm};
  p.epsilon_p_mm = k.epsilon_p_mm;
  p.epsilon_q = k.epsilon_q;
  p.max_inner_iterations = k.max_inner_iterations;
  p.step_mm = k.step_mm;
  p.max_tip_speed_mm_s = k.max_tip_speed_mm_s;
  p.workspace_radius_mm = k.workspace_radius_mm;
  p.frame_rate_hz = cfg.tracker.frame_rate_hz;
  p.filter_window = k.filter_window;
  p.heart_rate_bpm = k.heart_rate_bpm;

  // (3.8) over [−π/2, π/2]; the mirror rule of the estimator covers the other bend direction.
  p.grid = {k.brute_force_step_deg, -kPi / 2.0, kPi / 2.0};
  p.refine.max_iterations = 20;
  p.refine.min_box_half_width_rad = 2.0 * kDegToRad;
  p.refine.step_tolerance_rad = 1e-6;
  p.refine.initial_damping = 1e-3;

  // The knob's deflection range bounds θ3 for the model IK.
  const double max_deflection = std::min(kPi, k.actuation.knob_slope * (45.0 - k.actuation.knob_dead_zone_deg) * kDegToRad);
  p.ik.dls = p.gains.dls;
  p.ik.bounds = {-k.workspace_radius_mm, k.workspace_radius_mm, -20.0, 20.0, kPi / 2.0 - max_deflection,
                 kPi / 2.0 + max_deflection};
  p.ik.max_iterations = 50;
  p.ik.tolerance_mm = 0.05;
  p.ik.stall_improvement_mm = 1e-4;
  p.ik.max_restarts = 2;
  p.ik.damping_residual_scale_mm = 5.0;

  const auto& a = k.actuation;
  p.actuation.translation = {a.travel_slope, 0.0, a.travel_slope * a.travel_backlash_mm};
  p.actuation.twist = {a.twist_slope, 0.0, a.twist_slope * a.twist_backlash_deg};
  p.actuation.knob = {a.knob_slope, a.knob_dead_zone_deg, a.knob_k3};
  if (!baseline && k.cathnav.knob_hysteresis == "play") {
    p.actuation.knob.hysteresis = control::KnobHysteresis::Play;
    p.actuation.knob.cam_ratio = k.cathnav.knob_cam_ratio;
  }
  p.identify_online = !baseline && k.cathnav.identify_online;
  p.identify_knob_play = !baseline && k.cathnav.identify_knob_play;
  p.knob_dead_zone_search_deg = baseline ? 0.0 : k.cathnav.knob_dead_zone_search_deg;
  p.identify_bending_length = !baseline && k.cathnav.identify_bending_length;
  p.identify_travel = !baseline && k.cathnav.identify_travel;
  p.identification.rls = {k.rls_forgetting, 100.0, 1e5};
  p.identification.motion_threshold = 0.05;
  p.identification.engagement_threshold = 0.5;

  p.stall.window_moves = k.stall_window_moves;
  // Only moves meant to go somewhere are judged: the look-and-move controller's fine
  // corrections (play, noise) are not stalls; the thesis judges every step.
  p.stall.min_expected_mm = baseline ? 0.5 : k.cathnav.stall_min_expected_mm;
  p.stall.min_progress_ratio = k.stall_min_progress_ratio;
  p.stall.max_recoveries = baseline ? 0 : k.cathnav.stall_max_recoveries;  // the thesis just stops
  p.stall_backoff_mm = k.cathnav.stall_backoff_mm;

  p.arrival_tolerance_mm = k.cathnav.arrival_tolerance_mm;
  p.hold_tolerance_mm = k.cathnav.hold_tolerance_mm;
  p.reference_standoff_mm = k.cathnav.reference_standoff_mm;
  p.precontact_mm = k.cathnav.precontact_mm;
  p.stage_tolerance_mm = k.cathnav.stage_tolerance_mm;
  p.contact_tolerance_mm = k.cathnav.contact_tolerance_mm;
  p.touch_by_band = !baseline && k.cathnav.touch_by_band;
  p.touch_band_mm = k.cathnav.touch_band_mm;
  p.touch_margin_mm = k.cathnav.touch_margin_mm;
  p.touch_push_cap_mm = k.cathnav.touch_push_cap_mm;
  p.touch_side_tolerance_mm = k.cathnav.touch_side_tolerance_mm;
  p.touch_lift_mm = k.cathnav.touch_lift_mm;
  p.coarse_zone_mm = k.cathnav.coarse_zone_mm;
  p.coarse_settle_s = k.cathnav.coarse_settle_s;
  p.fine_task_gain = k.cathnav.fine_task_gain;
  p.max_fine_moves = k.cathnav.max_fine_moves;
  p.straight_shaft_deg = k.cathnav.straight_shaft_deg;
  p.max_move_mm = k.cathnav.max_move_mm;

  p.stale_after_s = cfg.tracker.stale_after_s;
  p.tracker_fault_after_s = k.tracker_fault_after_s;
  p.max_rms_error = cfg.tracker.rms_stop_threshold;
  p.move_timeout_s = k.move_timeout_s;
  p.assisted.sensitivity_mm = k.assisted_sensitivity_mm;
  p.jog_chunk_s = k.jog_chunk_s;
  return p;
}

}  // namespace cathnav::app
