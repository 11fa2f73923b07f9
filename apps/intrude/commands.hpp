// The subcommands of the `intrude` tool.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace intrude {
class FileLock;
}

namespace intrude::app {

struct RunOptions {
  std::string config;
  std::vector<std::string> overrides;
  std::string out;
  bool quiet = false;
};
int run_command(const RunOptions& o);
// `out` checked for writing, made and locked for this process (a second run on it is refused,
// a ConfigError), with the leftovers of killed writers removed.
std::filesystem::path locked_output_directory(const std::filesystem::path& out, FileLock& lock);
// `intrude rft`: RFT predictions of a run config's bodies (same options as run).
int rft_command(const RunOptions& o);

struct SimulateOptions {
  std::string scene;
  std::string out;
};
int simulate_command(const SimulateOptions& o);

struct SweepOptions {
  std::string sweep;
  std::string out;
  bool quiet = false;
  bool dry_run = false;
  bool collect_only = false;
  std::vector<std::string>
      reuse;  // other sweep directories whose identical finished cases are copied
};
int sweep_command(const SweepOptions& o);

struct AnalyzeOptions {
  std::string dir;
  bool quiet = false;
};
int analyze_command(const AnalyzeOptions& o);

}  // namespace intrude::app
