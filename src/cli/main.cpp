// cathnav-cli: the headless face of CathNav (model queries, navigation, benchmarks, replay).
#include <iostream>

#include "args.hpp"
#include "cathnav/config/toml_reader.hpp"
#include "commands.hpp"

namespace cathnav::cli {

const std::vector<CommandInfo>& allCommands() {
  static const std::vector<CommandInfo> commands = {
      {"fk", "forward kinematics: tip and O4 position for given joint values", runFk},
      {"jacobian", "position and orientation Jacobians and det(J_p)", runJacobian},
      {"ik", "damped-least-squares inverse kinematics to a tip position", runIk},
      {"workspace", "reachable-workspace envelope summary", runWorkspace},
      {"bench", "benchmarks: navigation (baseline vs cathnav), model (tables 5.1/5.2)", runBench},
      {"navigate", "real-time headless navigation: --sim | --aurora DEV --vxm DEV [--target ...] [--record FILE]", runNavigate},
      {"demo", "thesis navigation protocol with the cathnav controller (scripts/run.sh)", runDemo},
      {"replay", "re-run a recorded session through the navigator and compare its decisions", runReplay},
      {"scenario", "chapter-4 manipulation scenario on the simulated lab, recorded as a session", runScenario},
      {"analyze", "HTML report with the thesis's statistics from session files", runAnalyze},
      {"export", "session file to CSV, one file per stream", runExport},
      {"characterize", "chapter-4 tables 4.1-4.9 and section 4.2 fits on the simulated bench", runCharacterize},
      {"chamber-mesh", "the simulated chamber wall as an STL/PLY anatomy mesh, with its landmarks: --out FILE [--plant FILE]", runChamberMesh},
  };
  return commands;
}

}  // namespace cathnav::cli

int main(int argc, char** argv) {
  using namespace cathnav::cli;
  const std::vector<std::string> all(argv + 1, argv + argc);
  auto usage = [](std::ostream& os) {
    os << "usage: cathnav-cli <command> [options]   (see docs/cli.md)\n";
    for (const auto& c : allCommands()) {
      const std::string name = c.name;
      os << "  " << name << std::string(name.size() < 14 ? 14 - name.size() : 2, ' ') << c.summary << '\n';
    }
  };
  if (all.empty()) {
    std::cerr << "cathnav-cli: no command given (try --help)\n";
    return 2;
  }
  if (all[0] == "--help" || all[0] == "-h" || all[0] == "help") {
    usage(std::cout);
    return 0;
  }
  for (const auto& c : allCommands()) {
    if (all[0] != c.name) continue;
    try {
      return c.run(std::vector<std::string>(all.begin() + 1, all.end()));
    } catch (const UsageError& e) {
      std::cerr << "cathnav-cli " << c.name << ": " << e.what() << '\n';
      return 2;
    } catch (const cathnav::config::ConfigError& e) {
      std::cerr << "cathnav-cli " << c.name << ": configuration error: " << e.what() << '\n';
      return 2;
    } catch (const std::exception& e) {
      std::cerr << "cathnav-cli " << c.name << ": error: " << e.what() << '\n';
      return 1;
    }
  }
  std::cerr << "cathnav-cli: unknown command '" << all[0] << "' (try --help)\n";
  return 2;
}
