// `intrude sweep SWEEP.toml [--out DIR]`: every case of a sweep as a child `intrude run` in its
// own directory, several at a time within the thread budget. A case is done when its
// summary.json exists (written last and atomically), so a sweep killed at any moment and started
// again reruns only unfinished cases; beds are cached and shared, and one bed is never prepared
// by two cases at once. Then sweep.csv and sweep.json collect W, W/W*, the peak and plateau.
// Under MPI (`mpirun -np K intrude sweep ...`, a file system shared by the ranks) each rank takes
// whole cases: first the beds are prepared, each by one rank, then the remaining cases are dealt
// out round-robin; rank 0 collects the results.
#include <fmt/format.h>
#include <omp.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#ifdef INTRUDE_HAVE_MPI
#include <mpi.h>
#endif

#include "commands.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/sweep/results.hpp"
#include "intrude/sweep/sweep.hpp"

namespace intrude::app {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int sig) { g_stop = sig; }

struct CaseState {
  SweepCase spec;
  fs::path dir;
  fs::path bed_file;  // the cached bed this case needs
  std::string bed_key;
  json simulated;  // without_run_environment(resolved config): equal means the same run
  pid_t pid = 0;
  bool done = false, failed = false;
};

// A case is finished when its summary.json exists (written last and atomically).
bool finished(const CaseState& c) { return fs::exists(c.dir / "summary.json"); }

pid_t launch(const std::string& exe, const std::string& base,
             const CaseState& c, int threads) {
  std::vector<std::string> args{exe, "run", base};
  for (const auto& o : c.spec.overrides) {
    args.push_back("--set");
    args.push_back(o);
  }
  args.push_back("--set");
  args.push_back("run.threads=" + std::to_string(threads));
  args.push_back("--out");
  args.push_back(c.dir.string());
  args.push_back("--quiet");
  fs::create_directories(c.dir);
  const std::string log = (c.dir / "log.txt").string();
  const pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);  // a killed sweep takes its cases with it
    FILE* f = std::freopen(log.c_str(), "w", stdout);
    if (f) dup2(fileno(stdout), fileno(stderr));
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  return pid;
}

// How the cases are run: `slots` child runs at a time with `per_case` threads each.
struct Pool {
  std::string base;
  int slots = 1, per_case = 1;
  bool quiet = false;  // no progress lines
};

// Starts what can start, up to `slots` running: a case whose bed is cached, or whose bed
// nobody is preparing yet (one bed is never prepared by two cases at once).
void start_ready(std::vector<CaseState*>& todo, const std::string& exe, const Pool& pool) {
  std::set<std::string> preparing;
  int running = 0;
  for (const CaseState* c : todo)
    if (c->pid > 0) {
      ++running;
      if (!fs::exists(c->bed_file)) preparing.insert(c->bed_key);
    }
  for (CaseState* c : todo) {
    if (g_stop || running >= pool.slots) break;
    if (c->done || c->failed || c->pid > 0) continue;
    const bool cached = fs::exists(c->bed_file);
    if (!cached && preparing.count(c->bed_key)) continue;
    if (!cached) preparing.insert(c->bed_key);
    c->pid = launch(exe, pool.base, *c, pool.per_case);
    ++running;
  }
}

std::size_t count_running(const std::vector<CaseState*>& todo) {
  return static_cast<std::size_t>(
      std::count_if(todo.begin(), todo.end(), [](const CaseState* c) { return c->pid > 0; }));
}

void stop_running(const std::vector<CaseState*>& todo) {
  for (const CaseState* c : todo)
    if (c->pid > 0) kill(c->pid, SIGTERM);
}

// Records the exit of child `pid`: done if it exited 0 with its summary.json, else failed
// (unless the sweep is being stopped). Returns whether it finished.
bool reap(std::vector<CaseState*>& todo, pid_t pid, int status) {
  for (CaseState* c : todo) {
    if (c->pid != pid) continue;
    c->pid = 0;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0 && finished(*c)) {
      c->done = true;
      return true;
    }
    if (!g_stop) {
      c->failed = true;
      fmt::print(stderr, "sweep: case {} failed (see {})\n", c->spec.name, (c->dir / "log.txt").string());
    }
  }
  return false;
}

// A progress line at most once a second, with an ETA from the cases finished by this process.
class PoolReport {
 public:
  PoolReport(bool quiet, std::size_t total) : quiet_(quiet), total_(total) {}
  void finished_one() { ++finished_now_; }
  void operator()(const std::vector<CaseState*>& todo) {
    const auto now = std::chrono::steady_clock::now();
    if (quiet_ || now - last_ <= std::chrono::seconds(1)) return;
    last_ = now;
    std::size_t done = 0;
    for (const CaseState* c : todo) done += c->done;
    const std::size_t mine = todo.size();
    const double elapsed = std::chrono::duration<double>(now - t0_).count();
    const double eta = finished_now_ ? elapsed / finished_now_ * (mine - done) : 0.0;
    fmt::print(stderr, "sweep: {}/{} done here ({} cases in all), {} running, ETA {:.0f} s\n",
               done, mine, total_, count_running(todo), eta);
  }

 private:
  bool quiet_;
  std::size_t total_;
  std::size_t finished_now_ = 0;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now(), last_ = t0_;
};

// Runs the given cases as child `intrude run`s, pool.slots at a time; `total` is the sweep's
// size for the progress line. Returns false if interrupted (SIGINT/SIGTERM: the running cases
// are stopped).
bool run_cases(std::vector<CaseState*>& todo, const Pool& pool, bool quiet, std::size_t total) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  PoolReport report(quiet, total);
  for (;;) {
    start_ready(todo, exe, pool);
    if (count_running(todo) == 0) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno != EINTR) break;
      if (g_stop) stop_running(todo);
      continue;
    }
    if (reap(todo, pid, status)) report.finished_one();
    if (g_stop) {
      stop_running(todo);
      continue;
    }
    report(todo);
  }
  return !g_stop;
}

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
      const fs::path summary = e.path() / "summary.json";
      if (!fs::exists(summary)) continue;
      json s;
      try {
        s = read_json(summary);
      } catch (const std::exception&) {
        continue;
      }
      if (!s.contains("config") || without_run_environment(s["config"]) != c.simulated) continue;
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
std::vector<CaseState> plan_cases(const SweepSpec& spec, const fs::path& out, const SweepOptions& o) {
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

// SIGINT and SIGTERM set g_stop. Without SA_RESTART, so that waitpid returns EINTR and the
// running cases are stopped at once (std::signal restarts waitpid, and a SIGTERM would wait
// for the running cases to finish).
void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

// This process's share of the sweep.
struct Ranks {
  int rank = 0, size = 1;
  bool mpi = false;  // MPI was initialised (and must be finalised)
};

// MPI only under a launcher: a plain `intrude sweep` must not depend on an MPI runtime.
Ranks start_ranks() {
  Ranks r;
#ifdef INTRUDE_HAVE_MPI
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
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
std::size_t collect(const SweepOptions& o, const SweepSpec& spec, const std::vector<CaseState>& cases,
                    const fs::path& out) {
  std::vector<CaseResult> rows;
  for (const auto& c : cases)
    if (c.done) rows.push_back(case_result(c.spec, read_json(c.dir / "summary.json")));
  const std::map<std::string, CurveResult> curves = analyze_curves(rows);
  write_text_atomically(out / "sweep.csv", sweep_csv(spec.keys, rows, curves));
  const json sj = {{"sweep", o.sweep}, {"base", spec.base}, {"mode", spec.zip ? "zip" : "product"},
                   {"cases", cases.size()}, {"finished", rows.size()}, {"curves", curves_json(curves)}};
  write_text_atomically(out / "sweep.json", sj.dump(2) + "\n");
  std::size_t failed = 0;
  for (const auto& c : cases) failed += c.failed;
  for (const auto& [name, curve] : curves) {
    const CurveSummary& cs = curve.summary;
    fmt::print("{}: W* = {:.4g} J at s/d = {} +- {:.2g}; plateau (s/d > {}) {}; peak/plateau {}\n",
               name.empty() ? "curve" : name, cs.w_star, cs.peak_gap_over_d, cs.peak_uncertainty,
               kPlateauFromGapOverD, cs.plateau_points ? fmt::format("{:.4g} J", cs.plateau) : "n/a",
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
  const fs::path out = o.out.empty() ? fs::path("runs") / fs::path(o.sweep).stem() : fs::path(o.out);
  fs::create_directories(out / "cases");
  const int budget = spec.threads > 0 ? spec.threads : omp_get_num_procs();
  Pool pool;
  pool.base = spec.base;
  pool.per_case = std::min(spec.threads_per_case, budget);
  pool.slots = std::max(1, budget / pool.per_case);
  pool.quiet = o.quiet;

  std::vector<CaseState> cases = plan_cases(spec, out, o);
  const auto done = std::count_if(cases.begin(), cases.end(), [](const CaseState& c) { return c.done; });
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
