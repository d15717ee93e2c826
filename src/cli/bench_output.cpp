#include "bench_output.hpp"

#include <cmath>
#include <iomanip>
#include <ostream>
#include <sstream>

#include "args.hpp"

namespace cathnav::cli {
namespace {

std::string num(double v, int precision = 2) {
  if (!std::isfinite(v)) return "-";
  std::ostringstream os;
  os << std::fixed << std::setprecision(precision) << v;
  return os.str();
}

const char* landmarkLabel(const std::string& n) {
  if (n == "tricuspid_annulus") return "Tricuspid Valve Annulus";
  if (n == "low_ra") return "Low RA";
  if (n == "high_ra") return "High RA";
  return n.c_str();
}

}  // namespace

std::vector<control::ControllerKind> parseControllers(const std::string& list) {
  std::vector<control::ControllerKind> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "baseline") {
      out.push_back(control::ControllerKind::Baseline);
    } else if (item == "cathnav") {
      out.push_back(control::ControllerKind::CathNav);
    } else {
      throw UsageError("--controllers: '" + item + "' is neither baseline nor cathnav");
    }
  }
  if (out.empty()) throw UsageError("--controllers needs at least one controller");
  return out;
}

void printTrialLine(std::ostream& os, const app::NavTrial& r) {
  os << std::left << std::setw(9) << control::controllerKindName(r.controller) << std::right << " trial "
     << std::setw(3) << r.index << "  " << std::left << std::setw(18) << r.target << std::right << std::setw(8)
     << r.outcome << "  initial " << std::setw(6) << num(r.initial_distance_mm, 1) << " mm  final " << std::setw(5)
     << num(r.final_distance_mm) << " mm (tracker " << std::setw(5) << num(r.final_distance_tracker_mm) << "; offset "
     << num(r.final_offset_mm) << ", motion " << num(r.motion_floor_mm) << ")  "
     << std::setw(6) << num(r.duration_s, 1) << " s  bound " << num(r.lower_bound_s, 2) << " s  push "
     << num(r.max_wall_push_mm) << " mm (until the last move ended " << num(r.push_until_last_move_mm) << "; held beat " << num(r.held_push_min_mm) << "-" << num(r.held_push_max_mm) << ")  tip " << num(r.max_robot_tip_speed_mm_s, 1) << " mm/s " << num(r.max_robot_tip_accel_mm_s2, 0) << " mm/s^2  moves " << r.moves << "  "
     << (r.success ? "success" : "FAIL") << '\n';
}

void printNavigationReport(std::ostream& os, const app::NavBenchReport& rep) {
  os << "\nNavigation benchmark, protocol " << (rep.protocol == app::BenchProtocol::Thesis ? "thesis" : "random")
     << ", plant '" << rep.plant_name << "', seed " << rep.seed << "\n";
  os << "Distances from the tip centre O6 to the target point (a wall landmark: its touch point), filtered over\n"
        "the heart cycle, from the plant's truth; 'tracker' = tip to the reference coil as the tracker sees it.\n";
  for (const auto& s : rep.summaries) {
    os << "\n[" << control::controllerKindName(s.controller) << "]\n";
    if (!s.landmarks.empty()) {
      os << std::left << std::setw(26) << "Landmark" << std::right << std::setw(8) << "mu_i" << std::setw(8) << "sd_i"
         << std::setw(8) << "mu_f" << std::setw(8) << "sd_f" << std::setw(9) << "mu_t" << std::setw(8) << "sd_t"
         << std::setw(11) << "mu_f(trk)" << std::setw(9) << "success\n";
      for (const auto& row : s.landmarks) {
        os << std::left << std::setw(26) << landmarkLabel(row.landmark) << std::right << std::setw(8)
           << num(row.initial_distance_mm.mean) << std::setw(8) << num(row.initial_distance_mm.sd) << std::setw(8)
           << num(row.final_distance_mm.mean) << std::setw(8) << num(row.final_distance_mm.sd) << std::setw(9)
           << num(row.duration_s.mean) << std::setw(8) << num(row.duration_s.sd) << std::setw(11)
           << num(row.final_distance_tracker_mm.mean) << std::setw(6) << row.successes << "/" << row.trials << '\n';
      }
    }
    os << "  trials " << s.trials << ", successes " << s.successes << " (" << num(100.0 * s.successes / std::max(1, s.trials), 0)
       << " %; tracker " << s.successes_tracker << ")\n";
    os << "  final distance mm: mean " << num(s.final_distance_mm.mean) << "  sd " << num(s.final_distance_mm.sd)
       << "  median " << num(s.final_distance_mm.median) << "  p95 " << num(s.final_distance_mm.p95)
       << "   (tracker median " << num(s.final_distance_tracker_mm.median) << ")\n";
    os << "    of which, medians: static offset " << num(s.final_offset_mm.median) << ", heart/breathing motion of tip vs target "
       << num(s.motion_floor_mm.median) << " (the distance left with the cycle mean on target)\n";
    if (s.interior_trials > 0) {
      // What taking the floor away would ask of the robot at the interior targets: the tip would
      // have to move with the beat, faster than the tip-speed limit allows and with more
      // acceleration than the VXM's ramps gave it in the same run.
      os << "    following the beat at the " << s.interior_trials << " interior targets would take tip speeds of median "
         << num(s.follow_speed_mm_s.median, 1) << " mm/s (p95 " << num(s.follow_speed_mm_s.p95, 1) << ") and accelerations of median "
         << num(s.follow_accel_mm_s2.median, 0) << " mm/s^2 (p95 " << num(s.follow_accel_mm_s2.p95, 0) << "); the tip-speed limit is "
         << num(rep.max_tip_speed_mm_s, 0) << " mm/s, and the robot moved the tip at up to " << num(s.max_robot_tip_accel_mm_s2, 0)
         << " mm/s^2\n";
    }
    os << "  duration s:        mean " << num(s.duration_s.mean) << "  sd " << num(s.duration_s.sd) << "  median "
       << num(s.duration_s.median) << "  p95 " << num(s.duration_s.p95) << "\n";
    os << "  limit violations " << s.limit_violations << ", max wall push " << num(s.max_wall_push_mm)
       << " mm, duration / lower bound (median) " << num(s.duration_over_bound_median, 1) << "\n";
    if (s.wall_trials > 0) {
      os << "  wall push of the " << s.wall_trials << " wall targets: median " << num(s.wall_push_median_mm) << " mm, over 2 mm on "
         << s.wall_trials_over_2mm << "\n";
    }
    os << "  fastest robot-driven tip motion " << num(s.max_robot_tip_speed_mm_s) << " mm/s (over "
       << num(app::VirtualCathLab::kTipSpeedWindow_s * 1000.0, 0) << " ms, the plant's shape; limit "
       << num(rep.max_tip_speed_mm_s, 0) << " mm/s), largest acceleration " << num(s.max_robot_tip_accel_mm_s2, 0)
       << " mm/s^2 (over two such windows; the VXM ramps set it)\n";
  }
  const app::NavControllerSummary* b = nullptr;
  const app::NavControllerSummary* c = nullptr;
  for (const auto& s : rep.summaries) {
    if (s.controller == control::ControllerKind::Baseline) b = &s;
    if (s.controller == control::ControllerKind::CathNav) c = &s;
  }
  if (b && c) {
    os << "\nbaseline / cathnav: median duration " << num(b->duration_s.median / c->duration_s.median, 1)
       << "x, median final distance " << num(b->final_distance_mm.median / c->final_distance_mm.median, 1) << "x\n";
  }
  os << "thesis Table 5.3 (in vivo): durations 36.95-46.16 s (sd 15-18 s), final distances 5.02-9.34 mm\n";
}

}  // namespace cathnav::cli
