// `intrude sweep SWEEP.toml [--out DIR]`: every case of a sweep as a child `intrude run` in its
// own directory, several at a time within the thread budget. A case is done when its
// summary.json exists (written last and atomically), so a sweep killed at any moment and started
// again reruns only unfinished cases; beds are cached and shared, and one bed is never prepared
// by two cases at once. Then sweep.csv and sweep.json collect W, W/W*, the peak and plateau.
// Under MPI (`mpirun -np K intrude sweep ...`, a file system shared by the ranks) each rank takes
// whole cases: first the beds are prepared, each by one rank, then the remaining cases are dealt
// out round-robin; rank 0 collects the results. The child processes are run by case_pool.hpp,
// the statistics and tables are sweep/results.hpp.
#include <fmt/format.h>
#include <omp.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>

#ifdef INTRUDE_HAVE_MPI
#include <mpi.h>
#endif

#include "case_pool.hpp"
#include "commands.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/sweep/results.hpp"
#include "intrude/sweep/sweep.hpp"

namespace intrude::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json read_json(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

// Copies a finished case of another sweep whose simulation is the same as this case's (same
// resolved config, outputs included), so that two sweeps sharing cases run each only once.
// The copy is made beside the target and renamed into place: a kill leaves no half case.
bool reuse_case(CaseState& c, const std::vector<std::string>& others, bool quiet) {
  for (const std::string& other : others) {
    const fs::path cases = fs::path(other) / "cases";
    if (!fs::exists(cases)) continue;
    for (const auto& e : fs::directory_iterator(cases)) {
      CaseState there = c;  // the same simulation, finished in the other sweep
      there.dir = e.path();
      if (!summary_problem(there).empty()) continue;
      // Per process: MPI ranks may reuse the same case at the same time.
      const fs::path tmp = c.dir.string() + ".reuse." + std::to_string(getpid());
      fs::remove_all(tmp);
      fs::copy(e.path(), tmp, fs::copy_options::recursive);
      fs::remove(tmp / "intrusion.checkpoint");
      std::error_code ec;
      if (!fs::exists(c.dir / "summary.json")) {
        fs::remove_all(c.dir, ec);
        fs::rename(tmp, c.dir, ec);
      }
      fs::remove_all(tmp, ec);  // another rank was first
      if (!fs::exists(c.dir / "summary.json")) return false;
      if (!quiet) fmt::print(stderr, "sweep: {} reused from {}\n", c.spec.name, e.path().string());
      return true;
    }
  }
  return false;
}

// Every case of the sweep with its directory, bed and resolved config; finished cases (or
// cases copied from --reuse directories) are marked done.
std::vector<CaseState> plan_cases(const SweepSpec& spec, const fs::path& out,
                                  const SweepOptions& o) {
  std::ifstream base_in(spec.base);
  std::stringstream base_text;
  base_text << base_in.rdbuf();
  std::vector<CaseState> cases;
  for (const SweepCase& sc : expand_sweep(spec)) {
    CaseState c;
    c.spec = sc;
    c.dir = out / "cases" / sc.name;
    const RunConfig cfg = parse_run_config(base_text.str(), spec.base, sc.overrides);
    c.bed_key = bed_cache_key(cfg);
    c.bed_file = bed_cache_directory(cfg.bed.cache_dir) / (c.bed_key + ".bed");
    c.simulated = without_run_environment(config_to_json(cfg));
    c.done = finished(c);
    if (!c.done && !o.reuse.empty() && !o.collect_only) c.done = reuse_case(c, o.reuse, o.quiet);
    cases.push_back(c);
  }
  return cases;
}

// This process's share of the sweep.
struct Ranks {
  int rank = 0, size = 1;
  bool mpi = false;  // MPI was initialised (and must be finalised)
};

bool under_mpi_launcher() {
  return std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK");
}

// MPI only under a launcher: a plain `intrude sweep` must not depend on an MPI runtime.
Ranks start_ranks() {
  Ranks r;
#ifdef INTRUDE_HAVE_MPI
  if (under_mpi_launcher()) {
    r.mpi = true;
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &r.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &r.size);
  }
#endif
  return r;
}

bool run_here(std::vector<CaseState>& cases, const Pool& pool) {
  std::vector<CaseState*> todo;
  for (auto& c : cases) todo.push_back(&c);
  return run_cases(todo, pool, pool.quiet, cases.size());
}

#ifdef INTRUDE_HAVE_MPI
// Phase 1: every bed not yet cached is prepared by one rank (with the first case using it).
bool prepare_beds_across_ranks(std::vector<CaseState>& cases, const Pool& pool, const Ranks& r) {
  std::vector<CaseState*> beds;
  std::set<std::string> seen;
  for (auto& c : cases)
    if (!c.done && !fs::exists(c.bed_file) && seen.insert(c.bed_key).second) beds.push_back(&c);
  std::vector<CaseState*> mine;
  for (std::size_t k = 0; k < beds.size(); ++k)
    if (static_cast<int>(k % r.size) == r.rank) mine.push_back(beds[k]);
  return run_cases(mine, pool, true, cases.size());
}

// Phase 2: the unfinished cases, dealt out round-robin.
bool run_rest_across_ranks(std::vector<CaseState>& cases, const Pool& pool, const Ranks& r) {
  std::vector<CaseState*> mine;
  std::size_t k = 0;
  for (auto& c : cases) {
    if (finished(c)) continue;
    if (static_cast<int>(k++ % r.size) == r.rank) mine.push_back(&c);
  }
  return run_cases(mine, pool, pool.quiet || r.rank != 0, cases.size());
}

// Both phases, with a barrier between them; true if no rank was interrupted.
bool run_across_ranks(std::vector<CaseState>& cases, const Pool& pool, const Ranks& r) {
  bool completed = prepare_beds_across_ranks(cases, pool, r);
  MPI_Barrier(MPI_COMM_WORLD);
  if (completed) completed = run_rest_across_ranks(cases, pool, r);
  int ok = completed ? 1 : 0, all_ok = 0;
  MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
  return all_ok == 1;
}
#endif

// Ends MPI. Rank 0 goes on to collect (with every case not finished by some rank counted as
// failed); the other ranks get the exit code they end with.
std::optional<int> finish_ranks(const Ranks& r, std::vector<CaseState>& cases, bool completed) {
#ifdef INTRUDE_HAVE_MPI
  if (r.size > 1) {
    int failed_here = 0, failed_all = 0;
    for (const auto& c : cases) failed_here += c.failed;
    MPI_Reduce(&failed_here, &failed_all, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
    MPI_Finalize();
    if (r.rank != 0) return completed ? (failed_here ? 1 : 0) : 130;
    for (auto& c : cases) c.failed = !c.done;
  } else if (r.mpi) {
    MPI_Finalize();
  }
#else
  (void)r, (void)cases, (void)completed;
#endif
  return std::nullopt;
}

// sweep.csv and sweep.json from the finished cases, and a line per curve on stdout. Returns
// the number of failed cases.
std::size_t collect(const SweepOptions& o, const SweepSpec& spec,
                    const std::vector<CaseState>& cases, const fs::path& out) {
  std::vector<CaseResult> rows;
  for (const auto& c : cases) {
    if (!c.done) continue;
    try {  // validated by finished(); read again here
      rows.push_back(case_result(c.spec, read_json(c.dir / "summary.json")));
    } catch (const std::exception& e) {
      fmt::print(stderr, "sweep: case {} left out: {}: {}\n", c.spec.name,
                 (c.dir / "summary.json").string(), e.what());
    }
  }
  const std::map<std::string, CurveResult> curves = analyze_curves(rows);
  write_text_atomically(out / "sweep.csv", sweep_csv(spec.keys, rows, curves));
  const json sj = {
      {"sweep", o.sweep},      {"base", spec.base},       {"mode", spec.zip ? "zip" : "product"},
      {"cases", cases.size()}, {"finished", rows.size()}, {"curves", curves_json(curves)}};
  write_text_atomically(out / "sweep.json", sj.dump(2) + "\n");
  std::size_t failed = 0;
  for (const auto& c : cases) failed += c.failed;
  for (const auto& [name, curve] : curves) {
    const CurveSummary& cs = curve.summary;
    fmt::print("{}: W* = {:.4g} J at s/d = {} +- {:.2g}; plateau (s/d > {}) {}; peak/plateau {}\n",
               name.empty() ? "curve" : name, cs.w_star, cs.peak_gap_over_d, cs.peak_uncertainty,
               kPlateauFromGapOverD,
               cs.plateau_points ? fmt::format("{:.4g} J", cs.plateau) : "n/a",
               cs.plateau_points ? fmt::format("{:.3f}", cs.peak_over_plateau) : "n/a");
  }
  fmt::print("results in {} ({} cases{})\n", out.string(), rows.size(),
             failed ? fmt::format(", {} FAILED", failed) : "");
  return failed;
}

}  // namespace

int sweep_command(const SweepOptions& o) {
  const SweepSpec spec = load_sweep(o.sweep);  // validates every case before anything runs
  if (o.dry_run) {
    for (const SweepCase& c : expand_sweep(spec)) fmt::print("{}\n", c.name);
    return 0;
  }
  const fs::path out =
      o.out.empty() ? fs::path("runs") / fs::path(o.sweep).stem() : fs::path(o.out);
  fs::create_directories(out / "cases");
  // One sweep at a time in a directory (the ranks of one MPI sweep share it; --collect only
  // reads and writes the tables).
  FileLock lock;
  if (!o.collect_only && !under_mpi_launcher() && !lock.try_lock(out / ".lock"))
    throw ConfigError("the sweep directory '" + out.string() +
                      "' is in use by another intrude sweep (PID " + lock_holder(out / ".lock") +
                      "); wait for it to end or choose another --out");
  const int budget = spec.threads > 0 ? spec.threads : omp_get_num_procs();
  Pool pool;
  pool.base = spec.base;
  pool.per_case = std::min(spec.threads_per_case, budget);
  pool.slots = std::max(1, budget / pool.per_case);
  pool.quiet = o.quiet;

  std::vector<CaseState> cases = plan_cases(spec, out, o);
  const auto done =
      std::count_if(cases.begin(), cases.end(), [](const CaseState& c) { return c.done; });
  fmt::print(stderr, "sweep: {} cases ({} already done), {} at a time with {} thread(s) each\n",
             cases.size(), done, pool.slots, pool.per_case);

  install_stop_handlers();
  const Ranks ranks = start_ranks();
  bool completed = true;
  if (o.collect_only) {
    // Nothing runs: the results of the finished cases only.
  } else if (ranks.size == 1) {
    completed = run_here(cases, pool);
  } else {
#ifdef INTRUDE_HAVE_MPI
    completed = run_across_ranks(cases, pool, ranks);
#endif
  }
  for (auto& c : cases) c.done = finished(c);
  if (const std::optional<int> code = finish_ranks(ranks, cases, completed)) return *code;
  if (!completed) {
    fmt::print(stderr, "sweep: interrupted; run the same command again to resume\n");
    return 130;
  }
  return collect(o, spec, cases, out) ? 1 : 0;
}

}  // namespace intrude::app
