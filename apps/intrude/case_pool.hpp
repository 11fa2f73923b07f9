// The process pool of `intrude sweep`: the cases of a sweep run as child `intrude run`s, a
// number at a time, each in its own directory with its log; SIGINT/SIGTERM stop them all.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "intrude/sweep/sweep.hpp"

namespace intrude::app {

struct CaseState {
  SweepCase spec;
  std::filesystem::path dir;
  std::filesystem::path bed_file;  // the cached bed this case needs
  std::string bed_key;
  nlohmann::json simulated;  // without_run_environment(resolved config): equal means the same run
  pid_t pid = 0;
  bool done = false, failed = false;
};

// Empty when the case's summary.json holds what the collection needs: it parses, has the
// fields of its sweep.csv row, all finite, and belongs to the case's config; else what is wrong
// ("missing" when there is none).
std::string summary_problem(const CaseState& c);
// A case is finished when its summary.json (written last and atomically) validates. One that
// exists and does not is reported by path and reason and set aside (renamed), so that the case
// runs again.
bool finished(const CaseState& c);

// How the cases are run: `slots` child runs at a time with `per_case` threads each.
struct Pool {
  std::string base;  // the base run config
  int slots = 1, per_case = 1;
  bool quiet = false;  // no progress lines
};

// SIGINT and SIGTERM stop the pool (run_cases returns false).
void install_stop_handlers();

// Runs the given cases, pool.slots at a time; a case whose bed is not cached waits while
// another case of the same bed prepares it. `total` is the sweep's size for the progress line.
// Returns false if interrupted (the running cases are stopped).
bool run_cases(std::vector<CaseState*>& todo, const Pool& pool, bool quiet, std::size_t total);

}  // namespace intrude::app
