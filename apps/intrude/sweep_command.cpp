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

#include <chrono>
#include <cstdlib>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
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

// Runs the given cases, `slots` at a time; a case whose bed is not cached waits while another
// case of the same bed is preparing it. Returns false if interrupted.
bool run_cases(std::vector<CaseState*>& todo, const std::string& base, int slots, int per_case,
               bool quiet, std::size_t total) {
  const std::string exe = fs::read_symlink("/proc/self/exe").string();
  const auto t0 = std::chrono::steady_clock::now();
  std::size_t finished_now = 0;
  auto last_report = t0;
  for (;;) {
    std::set<std::string> preparing;
    int running = 0;
    for (const CaseState* c : todo)
      if (c->pid > 0) {
        ++running;
        if (!fs::exists(c->bed_file)) preparing.insert(c->bed_key);
      }
    // Start what can start: its bed is cached, or nobody is preparing that bed yet.
    for (CaseState* c : todo) {
      if (g_stop || running >= slots) break;
      if (c->done || c->failed || c->pid > 0) continue;
      const bool cached = fs::exists(c->bed_file);
      if (!cached && preparing.count(c->bed_key)) continue;
      if (!cached) preparing.insert(c->bed_key);
      c->pid = launch(exe, base, *c, per_case);
      ++running;
    }
    if (running == 0) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) {
      if (errno == EINTR) {
        if (g_stop)
          for (CaseState* c : todo)
            if (c->pid > 0) kill(c->pid, SIGTERM);
        continue;
      }
      break;
    }
    for (CaseState* c : todo)
      if (c->pid == pid) {
        c->pid = 0;
        const bool ok =
            WIFEXITED(status) && WEXITSTATUS(status) == 0 && fs::exists(c->dir / "summary.json");
        if (ok) {
          c->done = true;
          ++finished_now;
        } else if (!g_stop) {
          c->failed = true;
          fmt::print(stderr, "sweep: case {} failed (see {})\n", c->spec.name,
                     (c->dir / "log.txt").string());
        }
      }
    if (g_stop) {
      for (CaseState* c : todo)
        if (c->pid > 0) kill(c->pid, SIGTERM);
      continue;
    }
    const auto now = std::chrono::steady_clock::now();
    if (!quiet && now - last_report > std::chrono::seconds(1)) {
      last_report = now;
      std::size_t done = 0, run_now = 0, mine = 0;
      for (const CaseState* c : todo) done += c->done, run_now += c->pid > 0, ++mine;
      const double elapsed = std::chrono::duration<double>(now - t0).count();
      const double eta = finished_now ? elapsed / finished_now * (mine - done) : 0.0;
      fmt::print(stderr, "sweep: {}/{} done here ({} cases in all), {} running, ETA {:.0f} s\n",
                 done, mine, total, run_now, eta);
    }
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
  const int per_case = std::min(spec.threads_per_case, budget);
  const int slots = std::max(1, budget / per_case);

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
    c.done = fs::exists(c.dir / "summary.json");
    if (!c.done && !o.reuse.empty() && !o.collect_only && !o.dry_run) c.done = reuse_case(c, o.reuse, o.quiet);
    cases.push_back(c);
  }
  const std::size_t reused =
      static_cast<std::size_t>(std::count_if(cases.begin(), cases.end(), [](auto& c) { return c.done; }));
  fmt::print(stderr, "sweep: {} cases ({} already done), {} at a time with {} thread(s) each\n",
             cases.size(), reused, slots, per_case);

  // Without SA_RESTART, so that waitpid returns EINTR and the running cases are stopped at once
  // (std::signal restarts waitpid, and a SIGTERM would wait for the running cases to finish).
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  int rank = 0, ranks = 1;
  bool mpi_on = false;
#ifdef INTRUDE_HAVE_MPI
  // Only under a launcher: a plain `intrude sweep` must not depend on an MPI runtime.
  const bool use_mpi = std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") ||
                       std::getenv("PMIX_RANK");
  if (use_mpi) {
    mpi_on = true;
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  }
#endif
  bool completed = true;
  if (o.collect_only) {
    // Nothing runs: the results of the finished cases only.
  } else if (ranks == 1) {
    std::vector<CaseState*> todo;
    for (auto& c : cases) todo.push_back(&c);
    completed = run_cases(todo, spec.base, slots, per_case, o.quiet, cases.size());
  } else {
#ifdef INTRUDE_HAVE_MPI
    // Phase 1: every bed not yet cached is prepared by one rank (with the first case using it).
    std::vector<CaseState*> beds;
    std::set<std::string> seen;
    for (auto& c : cases)
      if (!c.done && !fs::exists(c.bed_file) && seen.insert(c.bed_key).second) beds.push_back(&c);
    std::vector<CaseState*> mine;
    for (std::size_t k = 0; k < beds.size(); ++k)
      if (static_cast<int>(k % ranks) == rank) mine.push_back(beds[k]);
    completed = run_cases(mine, spec.base, slots, per_case, true, cases.size());
    MPI_Barrier(MPI_COMM_WORLD);
    // Phase 2: the rest, round-robin.
    mine.clear();
    std::size_t k = 0;
    for (auto& c : cases) {
      if (fs::exists(c.dir / "summary.json")) continue;
      if (static_cast<int>(k++ % ranks) == rank) mine.push_back(&c);
    }
    if (completed) completed = run_cases(mine, spec.base, slots, per_case, o.quiet || rank != 0, cases.size());
    int ok = completed ? 1 : 0, all_ok = 0;
    MPI_Allreduce(&ok, &all_ok, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    completed = all_ok == 1;
#endif
  }
  for (auto& c : cases) c.done = fs::exists(c.dir / "summary.json");
  (void)mpi_on;
#ifdef INTRUDE_HAVE_MPI
  if (ranks > 1) {
    int failed_here = 0, failed_all = 0;
    for (const auto& c : cases) failed_here += c.failed;
    MPI_Reduce(&failed_here, &failed_all, 1, MPI_INT, MPI_SUM, 0, MPI_COMM_WORLD);
    const bool collector = rank == 0;
    MPI_Finalize();
    if (!collector) return completed ? (failed_here ? 1 : 0) : 130;
    for (auto& c : cases) c.failed = !c.done;
  } else if (mpi_on) {
    MPI_Finalize();
  }
#endif
  if (!completed) {
    fmt::print(stderr, "sweep: interrupted; run the same command again to resume\n");
    return 130;
  }

  // Collect.
  const std::set<std::string> gap_keys{"intruders.gap_over_d", "intruders.gap"};
  struct Row {
    const CaseState* c;
    json s;
    double gap_over_d, work, area;
    std::string curve;
    std::string seed;
  };
  std::vector<Row> rows;
  for (const auto& c : cases) {
    if (!c.done) continue;
    Row r{&c, read_json(c.dir / "summary.json"), 0, 0, 0, "", ""};
    const json& cfg = r.s["config"];
    r.gap_over_d = config_from_json(cfg).intruders.gap_over_d;
    r.work = r.s["work_J"].get<double>();
    r.area = rod_reference_area(cfg["intruders"]["shape"] == "square",
                                cfg["intruders"]["width"].get<double>(),
                                cfg["intruders"]["length"].get<double>());
    for (const auto& [k, v] : c.spec.varied) {
      if (gap_keys.count(k)) continue;
      if (k == "bed.seed") {
        r.seed = v;
        continue;
      }
      r.curve += (r.curve.empty() ? "" : ",") + k + "=" + v;
    }
    rows.push_back(r);
  }
  json curves = json::object();
  std::map<std::string, CurveSummary> summaries;
  std::map<std::string, std::vector<const Row*>> by_curve;
  for (const auto& r : rows) by_curve[r.curve].push_back(&r);
  for (const auto& [name, members] : by_curve) {
    std::map<double, std::vector<double>> at_gap;
    std::map<std::string, std::vector<std::pair<double, double>>> by_seed;
    for (const Row* r : members) {
      at_gap[std::round(r->gap_over_d * 1e9) / 1e9].push_back(r->work);
      by_seed[r->seed].push_back({r->gap_over_d, r->work});
    }
    std::vector<CurvePoint> pts;
    for (const auto& [g, ws] : at_gap) {
      double m = 0, v = 0;
      for (double w : ws) m += w;
      m /= ws.size();
      for (double w : ws) v += (w - m) * (w - m);
      pts.push_back({g, m, ws.size() > 1 ? std::sqrt(v / (ws.size() - 1)) : 0.0, int(ws.size())});
    }
    std::vector<double> seed_peaks;
    if (by_seed.size() > 1)
      for (const auto& [seed, gw] : by_seed)
        seed_peaks.push_back(std::max_element(gw.begin(), gw.end(), [](auto& a, auto& b) {
                               return a.second < b.second;
                             })->first);
    const CurveSummary cs = summarize_curve(pts, 11.0, seed_peaks);
    summaries[name] = cs;
    json points = json::array();
    for (const auto& p : pts)
      points.push_back({{"gap_over_d", p.gap_over_d}, {"work_J", p.work}, {"work_std_J", p.spread},
                        {"seeds", p.seeds}, {"W_over_Wstar", p.work / cs.w_star},
                        {"W_over_A_J_per_m2", p.work / members.front()->area}});
    curves[name.empty() ? "all" : name] = {
        {"W_star_J", cs.w_star},
        {"peak_gap_over_d", cs.peak_gap_over_d},
        {"peak_gap_over_d_uncertainty", cs.peak_uncertainty},
        {"plateau_J", cs.plateau},
        {"plateau_points", cs.plateau_points},
        {"plateau_from_gap_over_d", 11.0},
        {"peak_over_plateau", cs.peak_over_plateau},
        {"W_star_over_A_J_per_m2", cs.w_star / members.front()->area},
        {"reference_area_m2", members.front()->area},
        {"seed_peaks_gap_over_d", seed_peaks},
        {"points", points}};
  }
  std::string csv = "case";
  for (const auto& k : spec.keys) csv += "," + k;
  csv += ",gap_over_d,work_J,W_over_Wstar,is_peak,W_over_A_J_per_m2,particles,wall_time_s\n";
  for (const auto& r : rows) {
    const CurveSummary& cs = summaries[r.curve];
    csv += r.c->spec.name;
    for (const auto& k : spec.keys) csv += "," + r.c->spec.varied.at(k);
    const bool peak = std::fabs(r.gap_over_d - cs.peak_gap_over_d) < 1e-9;
    csv += fmt::format(",{:.6g},{:.9g},{:.6g},{},{:.6g},{},{:.4g}\n", r.gap_over_d, r.work,
                       r.work / cs.w_star, peak ? 1 : 0, r.work / r.area,
                       r.s["particles"].get<std::size_t>(), r.s["wall_time_s"].get<double>());
  }
  write_text_atomically(out / "sweep.csv", csv);
  const json sj = {{"sweep", o.sweep}, {"base", spec.base}, {"mode", spec.zip ? "zip" : "product"},
                   {"cases", cases.size()}, {"finished", rows.size()}, {"curves", curves}};
  write_text_atomically(out / "sweep.json", sj.dump(2) + "\n");
  std::size_t failed = 0;
  for (const auto& c : cases) failed += c.failed;
  for (const auto& [name, cs] : summaries)
    fmt::print("{}: W* = {:.4g} J at s/d = {} +- {:.2g}; plateau (s/d > 11) {}; peak/plateau {}\n",
               name.empty() ? "curve" : name, cs.w_star, cs.peak_gap_over_d, cs.peak_uncertainty,
               cs.plateau_points ? fmt::format("{:.4g} J", cs.plateau) : "n/a",
               cs.plateau_points ? fmt::format("{:.3f}", cs.peak_over_plateau) : "n/a");
  fmt::print("results in {} ({} cases{})\n", out.string(), rows.size(),
             failed ? fmt::format(", {} FAILED", failed) : "");
  return failed ? 1 : 0;
}

}  // namespace intrude::app
