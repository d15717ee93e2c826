// `cathnav-cli bench navigation` and `cathnav-cli bench model` (issue 4; docs/performance.md).
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "args.hpp"
#include "bench_output.hpp"
#include "cathnav/app/nav_bench.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "commands.hpp"
#include "json.hpp"

namespace cathnav::cli {

std::string defaultPlantPath() {
  return (std::filesystem::path(config::defaultConfigPath()).parent_path() / "plant" / "default.toml").string();
}

namespace {

void writeFigures(JsonWriter& j, const std::string& key, const app::Figures& f) {
  j.key(key).beginObject().field("mean", f.mean).field("sd", f.sd).field("median", f.median).field("p95", f.p95).endObject();
}

std::string navigationJson(const app::NavBenchReport& rep) {
  JsonWriter j;
  j.beginObject();
  j.field("protocol", std::string(rep.protocol == app::BenchProtocol::Thesis ? "thesis" : "random"));
  j.field("seed", static_cast<long>(rep.seed));
  j.key("controllers").beginObject();
  for (const auto& s : rep.summaries) {
    j.key(control::controllerKindName(s.controller)).beginObject();
    j.field("trials", s.trials);
    j.field("successes", s.successes);
    writeFigures(j, "final_distance_mm", s.final_distance_mm);
    writeFigures(j, "duration_s", s.duration_s);
    writeFigures(j, "final_offset_mm", s.final_offset_mm);
    writeFigures(j, "motion_floor_mm", s.motion_floor_mm);
    if (s.interior_trials > 0) {
      j.field("interior_trials", s.interior_trials);
      writeFigures(j, "follow_beat_speed_mm_s", s.follow_speed_mm_s);
      writeFigures(j, "follow_beat_accel_mm_s2", s.follow_accel_mm_s2);
    }
    j.field("limit_violations", s.limit_violations);
    j.field("max_wall_push_mm", s.max_wall_push_mm);
    j.field("wall_push_median_mm", s.wall_push_median_mm);
    j.field("wall_trials", s.wall_trials);
    j.field("wall_trials_over_2mm", s.wall_trials_over_2mm);
    j.field("max_robot_tip_speed_mm_s", s.max_robot_tip_speed_mm_s);
    j.field("max_robot_tip_accel_mm_s2", s.max_robot_tip_accel_mm_s2);
    j.endObject();
  }
  j.endObject();
  j.field("duration_over_bound_median", rep.duration_over_bound_median);
  j.endObject();
  return j.str();
}

void writeFile(const std::string& path, const std::string& text) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  out << text << '\n';
}

int benchNavigation(const std::vector<std::string>& argv) {
  const Args a(argv, {"trace"}, {"protocol", "trials", "seed", "plant", "config", "json", "controllers", "calibration"});
  app::NavBenchOptions o;
  const std::string protocol = a.str("protocol", "thesis");
  if (protocol == "thesis") {
    o.protocol = app::BenchProtocol::Thesis;
  } else if (protocol == "random") {
    o.protocol = app::BenchProtocol::Random;
  } else {
    throw UsageError("--protocol must be thesis or random");
  }
  o.trials = static_cast<int>(a.integer("trials", 0, 1, 1000));
  o.seed = static_cast<std::uint64_t>(a.integer("seed", 1, 0, 1L << 40));
  o.controllers = parseControllers(a.str("controllers", "baseline,cathnav"));
  const std::string calibration = a.str("calibration", "plant");
  if (calibration != "plant" && calibration != "config") throw UsageError("--calibration must be plant or config");
  o.calibrate_on_plant = calibration == "plant";
  if (a.flag("trace")) o.trace = [](const std::string& line) { std::cerr << line << '\n'; };
  const config::AppConfig cfg = config::loadAppConfig(a.str("config", config::defaultConfigPath()));
  const sim::PlantParams plant = sim::loadPlantParams(a.str("plant", defaultPlantPath()));

  const auto t0 = std::chrono::steady_clock::now();
  const app::NavBenchReport rep = app::runNavigationBenchmark(o, cfg, plant, [](const app::NavTrial& r) {
    printTrialLine(std::cerr, r);
  });
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  printNavigationReport(std::cout, rep);
  std::cout << std::fixed << std::setprecision(1) << "virtual time " << rep.virtual_time_s << " s, wall time " << wall_s
            << " s\n";
  if (a.has("json")) writeFile(a.str("json", ""), navigationJson(rep));
  return 0;
}

int benchModel(const std::vector<std::string>& argv) {
  const Args a(argv, {}, {"seed", "plant", "config", "json", "cycles", "calibration"});
  app::ModelBenchOptions o;
  o.seed = static_cast<std::uint64_t>(a.integer("seed", 1, 0, 1L << 40));
  o.cycles = static_cast<int>(a.integer("cycles", 20, 1, 100));
  const std::string calibration = a.str("calibration", "plant");
  if (calibration != "plant" && calibration != "config") throw UsageError("--calibration must be plant or config");
  o.calibrate_on_plant = calibration == "plant";
  const config::AppConfig cfg = config::loadAppConfig(a.str("config", config::defaultConfigPath()));
  const sim::PlantParams plant = sim::loadPlantParams(a.str("plant", defaultPlantPath()));
  const auto t0 = std::chrono::steady_clock::now();
  const app::ModelBenchReport rep = app::runModelValidationBenchmark(o, cfg, plant);
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::cout << "Model validation (§5.2) on plant '" << rep.plant_name << "', seed " << rep.seed
            << "; error = measured − model tip, O1 frame, mm\n";
  std::cout << std::left << std::setw(32) << "experiment" << std::right << std::setw(6) << "n";
  for (const char* h : {"mu_x", "sd_x", "mu_y", "sd_y", "mu_z", "sd_z", "mu", "sd"}) std::cout << std::setw(8) << h;
  std::cout << '\n';
  for (const auto* t : {&rep.deflection, &rep.combined}) {
    std::cout << std::left << std::setw(32) << t->experiment << std::right << std::setw(6) << t->samples << std::fixed
              << std::setprecision(2);
    for (int i = 0; i < 3; ++i) std::cout << std::setw(8) << t->mean_mm(i) << std::setw(8) << t->sd_mm(i);
    std::cout << std::setw(8) << t->mean_euclidean_mm << std::setw(8) << t->sd_euclidean_mm << '\n';
  }
  std::cout << "thesis (in vivo, subjects 1-3): deflection mu 2.26-4.10 mm, combined mu 3.41-4.81 mm (tables 5.1/5.2)\n";
  std::cout << std::setprecision(1) << "virtual time " << rep.virtual_time_s << " s, wall time " << wall_s << " s\n";
  if (a.has("json")) {
    JsonWriter j;
    j.beginObject();
    j.field("seed", static_cast<long>(rep.seed));
    j.field("plant", rep.plant_name);
    for (const auto* t : {&rep.deflection, &rep.combined}) {
      j.key(t == &rep.deflection ? "deflection" : "combined").beginObject();
      j.field("samples", t->samples);
      j.field("mu_x", t->mean_mm.x()).field("sd_x", t->sd_mm.x());
      j.field("mu_y", t->mean_mm.y()).field("sd_y", t->sd_mm.y());
      j.field("mu_z", t->mean_mm.z()).field("sd_z", t->sd_mm.z());
      j.field("mu", t->mean_euclidean_mm).field("sd", t->sd_euclidean_mm);
      j.endObject();
    }
    j.endObject();
    writeFile(a.str("json", ""), j.str());
  }
  return 0;
}

struct BenchInfo {
  const char* name;
  const char* summary;
  int (*run)(const std::vector<std::string>&);
};

// More benchmarks (e.g. the control thread's latency) add a row here.
const BenchInfo kBenches[] = {
    {"navigation", "navigation benchmark: --protocol thesis|random, baseline vs cathnav", benchNavigation},
    {"model", "§5.2 in-vivo model validation: tables 5.1/5.2", benchModel},
    {"latency", "real time: Aurora reply → VXM program latency, p50/p99, missed frames", benchLatency},
    {"replay", "replay + analysis throughput of a 10-minute virtual session (goal 500x real time)", runBenchReplay},
};

}  // namespace

int runBench(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help") {
    std::ostringstream os;
    os << "usage: cathnav-cli bench <benchmark> [options]; benchmarks:";
    for (const auto& b : kBenches) os << " " << b.name;
    if (args.empty()) throw UsageError(os.str());
    std::cout << os.str() << '\n';
    for (const auto& b : kBenches) std::cout << "  " << std::left << std::setw(12) << b.name << b.summary << '\n';
    return 0;
  }
  for (const auto& b : kBenches) {
    if (args[0] == b.name) return b.run(std::vector<std::string>(args.begin() + 1, args.end()));
  }
  throw UsageError("unknown benchmark '" + args[0] + "'");
}

}  // namespace cathnav::cli
