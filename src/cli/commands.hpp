#pragma once
// The subcommands of cathnav-cli. Each takes its own arguments (after the subcommand name),
// prints to stdout, and returns the process exit code; UsageError means exit code 2.
#include <functional>
#include <string>
#include <vector>

namespace cathnav::cli {

using Command = std::function<int(const std::vector<std::string>& args)>;

struct CommandInfo {
  const char* name;
  const char* summary;
  Command run;
};

/// Every subcommand, in the order `cathnav-cli --help` lists them.
const std::vector<CommandInfo>& allCommands();

// Registered by the files that implement them.
int runFk(const std::vector<std::string>& args);
int runJacobian(const std::vector<std::string>& args);
int runIk(const std::vector<std::string>& args);
int runWorkspace(const std::vector<std::string>& args);
int runDemo(const std::vector<std::string>& args);
/// `bench navigation` and `bench model` (cmd_bench.cpp dispatches on the first argument).
int runBench(const std::vector<std::string>& args);
/// `navigate`: the whole application headless in real time (cmd_navigate.cpp).
int runNavigate(const std::vector<std::string>& args);
/// `bench latency`: frame → command latency of the threaded application (cmd_latency.cpp).
int benchLatency(const std::vector<std::string>& args);
/// Sessions (cmd_session.cpp): replay, scenario, analyze, export, and `bench replay`.
int runReplay(const std::vector<std::string>& args);
int runScenario(const std::vector<std::string>& args);
int runAnalyze(const std::vector<std::string>& args);
int runExport(const std::vector<std::string>& args);
int runBenchReplay(const std::vector<std::string>& args);
/// Chapter-4 characterization on the simulated bench (cmd_characterize.cpp).
int runCharacterize(const std::vector<std::string>& args);
/// The simulated chamber as an anatomy mesh file with its landmarks (cmd_anatomy.cpp).
int runChamberMesh(const std::vector<std::string>& args);

}  // namespace cathnav::cli
