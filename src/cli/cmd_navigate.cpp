// `cathnav-cli navigate`: the whole application headless, in real time — the Aurora, VXM and
// control threads with their watchdogs over the real drivers, on the simulated cath lab's
// pseudo-terminals (--sim) or on hardware — with a live status line. Ctrl-C is STOP.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <memory>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "args.hpp"
#include "cathnav/app/live_setup.hpp"
#include "cathnav/app/nav_bench.hpp"
#include "cathnav/app/navigation_stack.hpp"
#include "cathnav/app/session_cycle.hpp"
#include "cathnav/app/virtual_session.hpp"
#include "cathnav/config/app_config.hpp"
#include "cathnav/igtl/igtl_server.hpp"
#include "cathnav/session/recorder.hpp"
#include "commands.hpp"

namespace cathnav::cli {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void onSigint(int) { g_interrupted = true; }

struct Target {
  bool landmark = true;
  std::string name = "high_ra";  ///< plant landmark (simulation) or a label (hardware)
  Eigen::Vector3d point_mm = Eigen::Vector3d::Zero();
};

Target parseTarget(const std::string& text) {
  Target t;
  if (text.rfind("landmark:", 0) == 0) {
    t.name = text.substr(9);
    for (char& c : t.name) c = c == '-' ? '_' : c;
    if (t.name.empty()) throw UsageError("--target landmark: needs a name (high-ra, low-ra, tricuspid-annulus)");
    return t;
  }
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) v.push_back(parseNumber("--target", item));
  if (v.size() != 3) throw UsageError("--target must be landmark:NAME or x,y,z (tracker frame, mm)");
  t.landmark = false;
  t.point_mm = {v[0], v[1], v[2]};
  return t;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string statusLine(const app::AppSnapshot& s, double t_s, double truth_mm) {
  char buf[320];
  std::snprintf(buf, sizeof buf, "t %6.1f s | %-12s | dist %6.2f mm%s | %-15s | frames %6llu missed %llu | p99 %.2f ms",
                t_s, s.control.nav_state.c_str(), s.control.nav.distance_mm,
                std::isfinite(truth_mm) ? (" (truth " + std::to_string(truth_mm).substr(0, 5) + ")").c_str() : "",
                app::safetyStateName(s.control.safety), static_cast<unsigned long long>(s.control.frames_processed),
                static_cast<unsigned long long>(s.control.frames_missed), s.latency.p99_s * 1e3);
  return buf;
}

}  // namespace

int runNavigate(const std::vector<std::string>& argv) {
  const Args a(argv, {"sim", "quiet", "home", "igtl"},
               {"aurora", "vxm", "encoder", "target", "record", "config", "plant", "seed", "controller", "duration"});
  const bool sim = a.flag("sim");
  if (sim && (a.has("aurora") || a.has("vxm") || a.has("encoder"))) {
    throw UsageError("--sim runs the simulated cath lab's own devices: no --aurora, --vxm or --encoder with it");
  }
  const std::string config_path = a.str("config", config::defaultConfigPath());
  const config::AppConfig cfg = config::loadAppConfig(config_path);
  // Hardware ports: the command line, else the configuration's [devices] table.
  const std::string aurora_port = a.str("aurora", cfg.devices.aurora_port);
  const std::string vxm_port = a.str("vxm", cfg.devices.vxm_port);
  const std::string encoder_port = a.str("encoder", cfg.devices.encoder_port);
  if (!sim && (aurora_port.empty() || vxm_port.empty())) {
    throw UsageError("give --sim, or the hardware's ports: --aurora DEV and --vxm DEV, or [devices] in " + config_path);
  }
  const Target target = parseTarget(a.str("target", "landmark:high-ra"));
  const double duration_s = a.number("duration", 120.0);
  if (!(duration_s > 0.0 && duration_s <= 3600.0)) throw UsageError("--duration must be in (0, 3600] s");
  const std::string controller = a.str("controller", "cathnav");
  if (controller != "cathnav" && controller != "baseline") throw UsageError("--controller must be cathnav or baseline");
  const bool quiet = a.flag("quiet");

  app::LiveOptions lo;
  lo.sim = sim;
  lo.plant_file = a.str("plant", "");
  lo.seed = static_cast<std::uint64_t>(a.integer("seed", 1, 0, 1L << 40));
  lo.aurora_device = sim ? std::string() : aurora_port;
  lo.vxm_device = sim ? std::string() : vxm_port;
  lo.encoder_device = sim ? std::string() : encoder_port;
  app::LiveSetup live(cfg, lo);
  if (sim && target.landmark && !live.lab()->plant().landmark(target.name)) {
    std::string names;
    for (const auto& n : live.lab()->landmarkNames()) names += " " + n;
    throw UsageError("unknown landmark '" + target.name + "'; the simulated right atrium has:" + names);
  }

  const auto kind = controller == "baseline" ? control::ControllerKind::Baseline : control::ControllerKind::CathNav;
  // The navigator with its per-frame record: a recorded session gets the control_cycles rows the
  // replay is driven by (session_cycle.hpp), as the virtual-time sessions do.
  app::NavigationCycle core(cfg, kind, live.calibration());

  std::unique_ptr<session::SessionRecorder> recorder;
  if (a.has("record")) {
    session::SessionInfo info;
    info.software_version = app::kCathNavVersion;
    info.config_text = readFile(config_path);
    info.calibration_text = app::calibrationText(live.calibration());
    info.extra["session.kind"] = "navigation";
    info.extra["session.recorded_by"] = "cathnav-cli navigate";
    info.extra["navigator.controller"] = controller;
    info.extra["navigation.target"] = target.landmark ? "landmark:" + target.name : a.str("target", "");
    info.extra["devices"] = sim ? "simulated cath lab (pseudo-terminals)" : lo.aurora_device + ", " + lo.vxm_device;
    recorder = std::make_unique<session::SessionRecorder>(a.str("record", ""), info);
  }

  app::StackOptions so = app::StackOptions::fromConfig(cfg);
  app::NavigationStack stack(live.tracker(), live.robot(), live.encoder(), core, live.clock(), so, recorder.get());
  // OpenIGTLink (docs/interop.md): --igtl or [igtl] enabled; port, address and target
  // acceptance from the configuration.
  std::unique_ptr<igtl::IgtlServer> igtl_server;
  if (a.flag("igtl") || cfg.igtl.enabled) {
    igtl_server = std::make_unique<igtl::IgtlServer>(stack, live.calibration(), live.clock(),
                                                     igtl::IgtlServerOptions::fromConfig(cfg.igtl));
  }
  std::signal(SIGINT, onSigint);
  const bool tty = isatty(STDOUT_FILENO) != 0;
  auto say = [&](const std::string& line) {
    if (!quiet) std::cout << (tty ? "\r\033[K" : "") << line << '\n' << std::flush;
  };
  say(std::string("CathNav navigate: ") + (sim ? "simulated cath lab on " + live.lab()->auroraPath() + " (Aurora), " +
                                                     live.lab()->vxmPath() + " (VXM)"
                                               : lo.aurora_device + " (Aurora), " + lo.vxm_device + " (VXM)") +
      ", controller " + controller);
  stack.start();
  if (igtl_server) {
    try {
      igtl_server->start();
    } catch (const std::exception& e) {
      stack.shutdown();
      std::cerr << "cathnav-cli navigate: " << e.what() << "\n";
      return 1;
    }
    say("OpenIGTLink server on " + cfg.igtl.bind_address + ":" + std::to_string(igtl_server->port()) +
        (igtl_server->acceptTargets() ? " (targets from network accepted)" : " (streaming only)"));
  }

  const SteadyClock& clock = live.clock();
  const double t0 = clock.now_s();
  std::uint64_t shown_events = 0;
  auto showEvents = [&] {
    for (const auto& e : stack.log().since(shown_events)) {
      shown_events = e.sequence;
      if (e.severity == app::EventSeverity::Info && e.code != app::EventCode::NavigatorMessage &&
          e.code != app::EventCode::HomingDone && e.code != app::EventCode::TrackerStarted && e.code != app::EventCode::RobotStarted) {
        continue;
      }
      char head[64];
      std::snprintf(head, sizeof head, "[%6.2f s] %-7s ", e.time_s - t0, app::eventSeverityName(e.severity));
      say(head + std::string(app::eventCodeName(e.code)) + ": " + e.message);
    }
  };
  auto sleepBrief = [] { std::this_thread::sleep_for(std::chrono::milliseconds(50)); };

  // Start-up: both devices active, the robot referenced, frames flowing.
  while (!g_interrupted) {
    const auto s = stack.snapshot();
    showEvents();
    if (s.robot.homed && s.tracker.device == devices::DeviceState::Active && s.control.frames_processed > 10) break;
    if (s.tracker.down || s.robot.device == devices::DeviceState::Error || clock.now_s() - t0 > 30.0) {
      if (igtl_server) igtl_server->stop();
      stack.shutdown();
      showEvents();
      std::cerr << "cathnav-cli navigate: the devices did not start (" << (s.tracker.down ? "tracker down" : "") << " "
                << s.robot.last_error << ")\n";
      return 1;
    }
    sleepBrief();
  }
  // A few heart cycles of tracking first: the navigator measures the period and fills its filters.
  const double preroll_end = clock.now_s() + 2.0;
  while (!g_interrupted && clock.now_s() < preroll_end) sleepBrief();

  if (sim && target.landmark) live.lab()->plant().setTargetLandmark(target.name);
  stack.submit(app::NavRequest::setMode(control::NavMode::Automatic));
  control::AutomaticGoal goal;
  if (target.landmark) {
    goal.source = control::TargetSource::ReferenceSensor;  // the reference coil sits on the landmark
    goal.on_tissue = true;
  } else {
    goal.source = control::TargetSource::TypedPoint;
    goal.target_tracker_mm = target.point_mm;
  }
  stack.submit(app::NavRequest::automaticGoal(goal));
  const double t_nav = clock.now_s();
  if (recorder) recorder->tryPush(session::UserActionRecord{t_nav, app::SessionAction::kNavRequest, "automatic goal"});

  std::string outcome = "timeout";
  double held_since = -1.0, last_line = 0.0;
  while (true) {
    if (g_interrupted) {
      stack.stop("Ctrl-C");
      outcome = "stopped";
      break;
    }
    const auto s = stack.snapshot();
    const double now = clock.now_s();
    showEvents();
    const double truth = sim && target.landmark ? (live.lab()->truth().o6_mm - live.lab()->truth().target_touch_mm).norm() : NAN;
    if (!quiet && now - last_line >= 0.25) {
      last_line = now;
      const std::string line = statusLine(s, now - t_nav, truth);
      if (tty) {
        std::cout << "\r\033[K" << line << std::flush;
      } else if (static_cast<int>((now - t_nav) * 4) % 4 == 0) {
        std::cout << line << '\n';
      }
    }
    if (s.control.safety == app::SafetyState::Fault) {
      outcome = "fault: " + s.control.safety_reason;
      break;
    }
    if (s.control.nav.state == control::NavState::Holding) {
      if (held_since < 0) held_since = now;
      if (now - held_since >= 2.0) {
        outcome = "arrived";
        break;
      }
    } else {
      held_since = -1.0;
    }
    if (now - t_nav > duration_s) break;
    sleepBrief();
  }
  const auto final_snap = stack.snapshot();
  if (igtl_server) igtl_server->stop();
  stack.shutdown();
  showEvents();
  if (recorder) recorder->close();
  std::signal(SIGINT, SIG_DFL);

  const double truth =
      sim && target.landmark ? (live.lab()->truth().o6_mm - live.lab()->truth().target_touch_mm).norm() : NAN;
  std::cout << (tty ? "\r\033[K" : "") << "outcome " << outcome << " after " << std::fixed << std::setprecision(1)
            << (clock.now_s() - t_nav) << " s; navigator distance " << std::setprecision(2) << final_snap.control.nav.distance_mm
            << " mm";
  if (std::isfinite(truth)) std::cout << ", true distance " << truth << " mm";
  std::cout << "\nframes " << final_snap.control.frames_processed << " (control thread missed "
            << final_snap.control.frames_missed << "), replies rejected " << final_snap.tracker.health.replies_rejected
            << ", timeouts " << final_snap.tracker.health.reply_timeouts << ", moves " << final_snap.robot.moves_completed
            << ", frame→command latency p50 " << std::setprecision(3) << final_snap.latency.p50_s * 1e3 << " ms p99 "
            << final_snap.latency.p99_s * 1e3 << " ms (n " << final_snap.latency.count << "), control cycle max "
            << final_snap.control.max_compute_s * 1e3 << " ms (" << final_snap.control.overruns << " over a frame period)\n";
  if (recorder) std::cout << "recorded " << a.str("record", "") << "\n";
  if (outcome == "arrived") return 0;
  return outcome.rfind("fault", 0) == 0 ? 1 : 3;
}

}  // namespace cathnav::cli
