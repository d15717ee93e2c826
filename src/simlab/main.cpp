// cathnav-sim: the simulated cath lab in real time on pseudo-terminals.
//
//   cathnav-sim [--json] [--plant FILE] [--seed N] [--pressure MMHG] [--heart-rate BPM] [faults]
//
// Prints where each device is (aurora=/dev/pts/N, vxm=…, encoder=…, input3d=…, or one JSON
// object), then runs until SIGINT/SIGTERM and exits 0. SIGUSR1 is the Aurora's serial break
// (a break cannot cross a pseudo-terminal), SIGUSR2 power-cycles the VXM pair.
// Bad options: one line on stderr, exit 2.
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include <pthread.h>

#include "cathnav/common/clock.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/sim/plant.hpp"
#include "cathnav/sim/plant_params.hpp"
#include "cathnav/sim/aurora_emulator.hpp"
#include "cathnav/sim/encoder_line_emulator.hpp"
#include "cathnav/sim/encoder_source.hpp"
#include "cathnav/sim/fault_plan.hpp"
#include "cathnav/sim/fault_tracker_source.hpp"
#include "cathnav/sim/input3d_line_emulator.hpp"
#include "cathnav/sim/input3d_source.hpp"
#include "cathnav/sim/pty_port.hpp"
#include "cathnav/sim/vxm_emulator.hpp"

namespace {

using namespace cathnav;

struct LabOptions {
  bool json = false;
  std::string plant_file;  // empty: built-in defaults
  std::string robot_config = config::defaultConfigPath();
  std::uint64_t seed = 1;
  double pressure_mmHg = std::nan("");   // NaN: the plant file's value
  double heart_rate_bpm = std::nan("");
  bool strict_baud = false;
  bool vxm_lockup = false;
  std::string input3d_script = "0,0,0,0";
  sim::FaultPlan faults;
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

const char* kUsage =
    "usage: cathnav-sim [options]\n"
    "  --json                 print the device paths as one JSON object\n"
    "  --plant FILE           plant parameter file (TOML)\n"
    "  --robot-config FILE    stage geometry from this CathNav config (default config/cathnav.toml)\n"
    "  --seed N               seed of every random choice (default 1)\n"
    "  --pressure MMHG        chamber pressure, 0-30 (default: the plant file's)\n"
    "  --heart-rate BPM       20-250 (default: the plant file's)\n"
    "  --input3d-script S     3D input keyframes \"T,X,Y,Z[,BUTTONS];...\" (s, mm)\n"
    "  --strict-baud          garble traffic while a client's port speed differs from the device's\n"
    "  --vxm-lockup           a VXM protocol violation locks the unit up (SIGUSR2 power-cycles it)\n"
    "faults:\n";

double numberArg(const std::string& name, const std::string& v, double lo, double hi) {
  try {
    std::size_t used = 0;
    const double x = std::stod(v, &used);
    if (used != v.size()) throw std::invalid_argument(v);
    if (!(x >= lo && x <= hi)) {
      throw UsageError(name + " '" + v + "': must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    }
    return x;
  } catch (const std::logic_error&) {
    throw UsageError(name + " '" + v + "': not a number");
  }
}

LabOptions parseOptions(int argc, char** argv) {
  LabOptions o;
  for (int i = 1; i < argc; ++i) {
    std::string name = argv[i];
    std::string value;
    bool has_value = false;
    if (const auto eq = name.find('='); name.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      has_value = true;
    }
    auto take = [&]() -> std::string {
      if (has_value) return value;
      if (i + 1 >= argc) throw UsageError(name + " needs a value");
      return argv[++i];
    };
    auto flag = [&] {
      if (has_value) throw UsageError(name + " takes no value");
    };
    if (name == "--help" || name == "-h") {
      std::cout << kUsage << sim::faultOptionsHelp();
      std::exit(0);
    } else if (name == "--json") {
      flag();
      o.json = true;
    } else if (name == "--strict-baud") {
      flag();
      o.strict_baud = true;
    } else if (name == "--vxm-lockup") {
      flag();
      o.vxm_lockup = true;
    } else if (name == "--plant") {
      o.plant_file = take();
      if (!std::ifstream(o.plant_file)) throw UsageError("--plant '" + o.plant_file + "': cannot read the file");
    } else if (name == "--robot-config") {
      o.robot_config = take();
    } else if (name == "--seed") {
      const std::string v = take();
      if (v.empty() || v.find_first_not_of("0123456789") != std::string::npos || v.size() > 19) {
        throw UsageError("--seed '" + v + "': expected a non-negative integer");
      }
      o.seed = std::stoull(v);
    } else if (name == "--pressure") {
      o.pressure_mmHg = numberArg(name, take(), 0.0, 30.0);
    } else if (name == "--heart-rate") {
      o.heart_rate_bpm = numberArg(name, take(), 20.0, 250.0);
    } else if (name == "--input3d-script") {
      o.input3d_script = take();
    } else {
      const std::string v = take();
      try {
        if (!sim::applyFaultOption(name, v, o.faults)) throw UsageError("unknown option " + name + " (see --help)");
      } catch (const std::invalid_argument& e) {
        throw UsageError(e.what());
      }
    }
  }
  o.faults.seed = o.seed;
  return o;
}

/// Device time is seconds since cathnav-sim started, so fault times read "T seconds after start".
class SinceStartClock final : public Clock {
 public:
  SinceStartClock() : t0_(steady_.now_s()) {}
  double now_s() const override { return steady_.now_s() - t0_; }

 private:
  SteadyClock steady_;
  double t0_;
};

// =============================================================================================
// The tracker's coils come from the catheter-and-heart plant (config/plant/*.toml).
// The plant drives the coils: each tracker sample first moves the catheter with the stages'
// actual handle position at that instant, then measures (CathLabPlant locks internally).
class PlantDrivenTrackerSource final : public sim::TrackerSource {
 public:
  PlantDrivenTrackerSource(std::unique_ptr<sim::CathLabPlant> plant, const sim::StageMotionSource& stages)
      : plant_(std::move(plant)), stages_(stages) {}
  sim::TrackerSample sample(double t_s) override {
    plant_->advance(stages_.actualHandlePosition(t_s), t_s);
    return plant_->measure(t_s);
  }

 private:
  std::unique_ptr<sim::CathLabPlant> plant_;
  const sim::StageMotionSource& stages_;
};

std::string plantFileOf(const LabOptions& options) {
  if (!options.plant_file.empty()) return options.plant_file;
  const std::string cfg = config::defaultConfigPath();
  return cfg.substr(0, cfg.find_last_of('/')) + "/plant/default.toml";
}

std::unique_ptr<sim::TrackerSource> makeTrackerSource(const LabOptions& options, const sim::StageMotionSource& robot,
                                                      sim::PlantParams params) {
  auto plant = std::make_unique<sim::CathLabPlant>(std::move(params), options.seed);
  // Command-line values override the plant file only when given.
  if (std::isfinite(options.pressure_mmHg)) plant->setChamberPressure(options.pressure_mmHg);
  if (std::isfinite(options.heart_rate_bpm)) plant->setHeartRate(options.heart_rate_bpm, 0.0);
  return std::make_unique<PlantDrivenTrackerSource>(std::move(plant), robot);
}
// =============================================================================================

std::string jsonString(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

int runLab(const LabOptions& o) {
  config::AppConfig app;
  try {
    app = config::loadAppConfig(o.robot_config);
  } catch (const std::exception& e) {
    std::cerr << "cathnav-sim: " << e.what() << "\n";
    return 2;
  }
  const model::RobotParams& robot = app.robot;

  // Signals go to the main thread only (sigwait below); block them before any thread starts.
  sigset_t signals;
  sigemptyset(&signals);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGUSR1, SIGUSR2}) sigaddset(&signals, s);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  SinceStartClock clock;
  sim::PtyRunnerOptions pty_options;
  pty_options.check_host_baud = o.strict_baud;

  // Robot: the VXM pair and its stages (the rotaries' zero-reference switches at handle 0).
  // The stages power up where the catheter was placed by hand (the plant's start handle).
  sim::PlantParams plant_params;
  try {
    plant_params = sim::loadPlantParams(plantFileOf(o));
  } catch (const std::exception& e) {
    std::cerr << "cathnav-sim: " << e.what() << "\n";
    return 2;
  }
  const model::HandlePosition start = plant_params.start_handle;
  const std::array<sim::StageGeometry, 3> stages = sim::robotStages(robot, start);
  sim::VxmConfig vxm_config = sim::VxmConfig::forRobot(robot);
  if (o.vxm_lockup) vxm_config.policy = sim::ViolationPolicy::LockUp;
  sim::VxmPair vxm(vxm_config, robot, stages, clock.now_s());
  vxm.setFaults(o.faults);
  sim::PtyDeviceRunner vxm_runner(vxm, clock, pty_options);
  sim::LockedStageMotionSource motion(vxm_runner, vxm);

  // Tracker.
  std::unique_ptr<sim::TrackerSource> coils = makeTrackerSource(o, motion, std::move(plant_params));
  sim::FaultInjectingTrackerSource tracker(*coils, o.faults);
  sim::AuroraEmulator aurora(tracker, sim::AuroraConfig::defaults(), clock.now_s());
  aurora.setLineFaults(o.faults.aurora, o.seed ^ 0x4155'524Full);
  sim::PtyDeviceRunner aurora_runner(aurora, clock, pty_options);

  // Encoders and 3D input (line protocols of docs/emulators.md).
  sim::StageEncoderSource encoder(motion, robot);
  sim::EncoderLineEmulator encoder_line(encoder, clock.now_s());
  encoder_line.setFaults(o.faults);
  sim::PtyDeviceRunner encoder_runner(encoder_line, clock, pty_options);
  std::unique_ptr<sim::ScriptedInput3dSource> input3d;
  try {
    input3d = std::make_unique<sim::ScriptedInput3dSource>(sim::ScriptedInput3dSource::parse(o.input3d_script));
  } catch (const std::invalid_argument& e) {
    std::cerr << "cathnav-sim: --input3d-script: " << e.what() << "\n";
    return 2;
  }
  sim::Input3dLineEmulator input3d_line(*input3d, clock.now_s());
  input3d_line.setFaults(o.faults);
  sim::PtyDeviceRunner input3d_runner(input3d_line, clock, pty_options);

  vxm_runner.start();
  aurora_runner.start();
  encoder_runner.start();
  input3d_runner.start();

  if (o.json) {
    std::cout << "{\"aurora\":" << jsonString(aurora_runner.slavePath()) << ",\"vxm\":" << jsonString(vxm_runner.slavePath())
              << ",\"encoder\":" << jsonString(encoder_runner.slavePath())
              << ",\"input3d\":" << jsonString(input3d_runner.slavePath()) << "}\n";
  } else {
    std::cout << "aurora=" << aurora_runner.slavePath() << "\nvxm=" << vxm_runner.slavePath()
              << "\nencoder=" << encoder_runner.slavePath() << "\ninput3d=" << input3d_runner.slavePath() << "\n";
  }
  std::cout.flush();

  for (;;) {
    int sig = 0;
    if (sigwait(&signals, &sig) != 0) continue;
    if (sig == SIGUSR1) {
      aurora_runner.withDevice([&](sim::SerialDevice&) { aurora.reset(clock.now_s()); });
    } else if (sig == SIGUSR2) {
      vxm_runner.withDevice([&](sim::SerialDevice&) { vxm.powerCycle(clock.now_s()); });
    } else {
      break;
    }
  }

  input3d_runner.stop();
  encoder_runner.stop();
  aurora_runner.stop();
  vxm_runner.stop();
  const std::size_t violations = vxm.violations().size();
  if (violations > 0) {
    std::cerr << "cathnav-sim: " << violations << " VXM protocol violation(s); first: " << vxm.violations().front().what << "\n";
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return runLab(parseOptions(argc, argv));
  } catch (const UsageError& e) {
    std::cerr << "cathnav-sim: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "cathnav-sim: " << e.what() << "\n";
    return 1;
  }
}
