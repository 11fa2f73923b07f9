// intrude: granular intrusion DEM. `intrude run CONFIG.toml` prepares (or reuses) a settled bed
// and pushes two rods into it; `intrude simulate SCENE.toml` runs a general verification scene.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <functional>
#include <string>

#include "commands.hpp"
#include "intrude/core/version.hpp"
#include "intrude/io/config.hpp"

int main(int argc, char** argv) {
  CLI::App app{"intrude: DEM of rigid intruders pushed into granular beds"};
  app.set_version_flag("--version", intrude::kVersion);
  app.require_subcommand(1);

  intrude::app::RunOptions run;
  auto* run_cmd =
      app.add_subcommand("run", "prepare or reuse a settled bed and push two rods into it");
  run_cmd->add_option("config", run.config, "TOML config (see examples/)")->required();
  run_cmd->add_option("--set", run.overrides, "override a config key: --set intruders.gap_over_d=3")
      ->take_all();
  run_cmd->add_option("--out", run.out, "output directory (default: runs/<config name>)");
  run_cmd->add_flag("--quiet", run.quiet, "no progress line on stderr");

  intrude::app::RunOptions rft;
  auto* rft_cmd = app.add_subcommand(
      "rft", "resistive force theory: the force on a run config's bodies along their motion");
  rft_cmd->add_option("config", rft.config, "TOML config with an [rft] table (docs/rft.md)")
      ->required();
  rft_cmd->add_option("--set", rft.overrides, "override a config key: --set rft.zeta=2e5")
      ->take_all();
  rft_cmd->add_option("--out", rft.out, "output directory (default: runs/<config name>-rft)");
  rft_cmd->add_flag("--quiet", rft.quiet, "print nothing");

  intrude::app::SimulateOptions sim;
  auto* sim_cmd = app.add_subcommand("simulate", "run a general scene, write trajectory.csv");
  sim_cmd->add_option("scene", sim.scene, "scene TOML (see examples/verify/)")->required();
  sim_cmd->add_option("--out", sim.out, "output directory (default: runs/<scene name>)");

  intrude::app::SweepOptions sweep;
  auto* sweep_cmd =
      app.add_subcommand("sweep", "run every case of a sweep (resumable), collect W(s/d)");
  sweep_cmd->add_option("sweep", sweep.sweep, "sweep TOML (see examples/paper/)")->required();
  sweep_cmd->add_option("--out", sweep.out, "output directory (default: runs/<sweep name>)");
  sweep_cmd->add_flag("--quiet", sweep.quiet, "no progress lines on stderr");
  sweep_cmd->add_flag("--dry-run", sweep.dry_run,
                      "validate the sweep and list its cases, run nothing");
  sweep_cmd->add_flag("--collect", sweep.collect_only,
                      "run nothing: write sweep.csv/sweep.json from the cases finished so far");
  sweep_cmd
      ->add_option("--reuse", sweep.reuse,
                   "another sweep directory: its finished cases with an identical config are "
                   "copied, not rerun")
      ->check(CLI::ExistingDirectory);

  intrude::app::AnalyzeOptions analyze;
  auto* analyze_cmd = app.add_subcommand(
      "analyze", "velocity profiles, strain rate, force statistics of a run or sweep");
  analyze_cmd->add_option("dir", analyze.dir, "run directory or sweep directory")->required();
  analyze_cmd->add_flag("--quiet", analyze.quiet, "print nothing");

  // A first argument that is neither an option nor a subcommand: CLI11 would only say that a
  // subcommand is required, without naming what was given.
  if (argc > 1 && argv[1][0] != '-') {
    const CLI::App& top = app;
    std::string names;
    bool known = false;
    for (const CLI::App* sub : top.get_subcommands(std::function<bool(const CLI::App*)>{})) {
      names += (names.empty() ? "" : ", ") + sub->get_name();
      known |= sub->get_name() == argv[1];
    }
    if (!known) {
      std::fprintf(stderr, "intrude: unknown subcommand '%.80s': one of %s (see intrude --help)\n",
                   argv[1], names.c_str());
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version exit 0; every usage error exits 2, as a config error does (not
    // CLI11's own codes).
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (*run_cmd) return intrude::app::run_command(run);
    if (*rft_cmd) return intrude::app::rft_command(rft);
    if (*sim_cmd) return intrude::app::simulate_command(sim);
    if (*sweep_cmd) return intrude::app::sweep_command(sweep);
    if (*analyze_cmd) return intrude::app::analyze_command(analyze);
  } catch (const intrude::ConfigError& e) {
    std::fprintf(stderr, "intrude: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "intrude: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
