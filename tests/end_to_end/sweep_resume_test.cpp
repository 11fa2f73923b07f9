// A sweep killed (SIGKILL) after its first case and started again gives the same sweep.csv
// as an uninterrupted sweep, reusing the finished case and the prepared bed. A case whose
// summary.json is damaged is named, set aside and run again, and the others are collected.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include "../support/scratch_dir.hpp"
#include "intrude/io/files.hpp"

namespace {

namespace fs = std::filesystem;

std::string read_csv_without_timing(const fs::path& p) {
  // Drop the last column (wall_time_s): everything else must be identical.
  std::ifstream in(p);
  std::string line, out;
  while (std::getline(in, line)) out += line.substr(0, line.rfind(',')) + "\n";
  return out;
}

void write_sweep(const fs::path& dir, const std::string& name, const fs::path& beds) {
  std::ofstream(dir / name) << "base = \"tiny.toml\"\nthreads = 1\n[vary]\n"
                            << "\"intruders.gap_over_d\" = [0, 1, 3]\n[set]\n\"bed.cache_dir\" = \""
                            << beds.string() << "\"\n";
}

int run_sweep(const fs::path& sweep, const fs::path& out) {
  const std::string cmd = std::string(INTRUDE_BINARY) + " sweep " + sweep.string() + " --out " +
                          out.string() + " --quiet > /dev/null 2>&1";
  return WEXITSTATUS(std::system(cmd.c_str()));
}

TEST(Sweep, ResumeAfterKillEqualsUninterrupted) {
  const fs::path dir =
      fs::temp_directory_path() / ("intrude_sweep_e2e_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tiny.toml")
      << "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.045\n"
         "[intruders]\ndepth = 0.02\n[run]\noutput_every = 20\n";
  write_sweep(dir, "a.toml", dir / "beds_a");
  write_sweep(dir, "b.toml", dir / "beds_b");
  ASSERT_EQ(run_sweep(dir / "a.toml", dir / "a"), 0);

  // Start b, kill it hard as soon as its first case has finished.
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    const std::string sweep = (dir / "b.toml").string(), out = (dir / "b").string();
    execl(INTRUDE_BINARY, INTRUDE_BINARY, "sweep", sweep.c_str(), "--out", out.c_str(), "--quiet",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  bool first_done = false;
  for (int i = 0; i < 1200 && !first_done; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    if (fs::exists(dir / "b" / "cases"))
      for (const auto& e : fs::directory_iterator(dir / "b" / "cases"))
        first_done |= fs::exists(e.path() / "summary.json");
  }
  kill(pid, SIGKILL);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(first_done);
  EXPECT_FALSE(fs::exists(dir / "b" / "sweep.csv"));            // killed before the end
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // children die with the parent

  ASSERT_EQ(run_sweep(dir / "b.toml", dir / "b"), 0);
  EXPECT_EQ(read_csv_without_timing(dir / "a" / "sweep.csv"),
            read_csv_without_timing(dir / "b" / "sweep.csv"));
  // One bed per distinct set of bed parameters, prepared once.
  int beds = 0;
  for (const auto& e : fs::directory_iterator(dir / "beds_b"))
    beds += e.path().extension() == ".bed";
  EXPECT_EQ(beds, 1);
  fs::remove_all(dir);
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// `--reuse OTHER`: cases whose resolved config equals a finished case of OTHER are copied (the
// same summary.json, bytes and all), the others run; a case differing in one simulated key is
// not reused.
TEST(Sweep, ReuseCopiesIdenticalCasesOnly) {
  const fs::path dir =
      fs::temp_directory_path() / ("intrude_sweep_reuse_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string tiny =
      "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.045\n"
      "[intruders]\ndepth = 0.02\n[run]\noutput_every = 20\n";
  std::ofstream(dir / "tiny.toml") << tiny;
  std::ofstream(dir / "a.toml")
      << "base = \"tiny.toml\"\nthreads = 1\n[vary]\n"
      << "\"intruders.gap_over_d\" = [0, 2]\n[set]\n\"bed.cache_dir\" = \""
      << (dir / "beds_a").string() << "\"\n";
  // c shares gap 2 with a (another bed cache directory, which does not change the simulation),
  // and gap 2 at another speed, which does.
  std::ofstream(dir / "c.toml")
      << "base = \"tiny.toml\"\nthreads = 1\nmode = \"zip\"\n[vary]\n"
      << "\"intruders.gap_over_d\" = [2, 2]\n\"intruders.speed\" = [1.0, 0.9]\n"
      << "[set]\n\"bed.cache_dir\" = \"" << (dir / "beds_c").string() << "\"\n";
  ASSERT_EQ(run_sweep(dir / "a.toml", dir / "a"), 0);
  const std::string cmd = std::string(INTRUDE_BINARY) + " sweep " + (dir / "c.toml").string() +
                          " --out " + (dir / "c").string() + " --reuse " + (dir / "a").string() +
                          " > " + (dir / "c.log").string() + " 2>&1";
  ASSERT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 0) << slurp(dir / "c.log");
  int reused = 0, ran = 0;
  for (const auto& e : fs::directory_iterator(dir / "c" / "cases")) {
    const std::string mine = slurp(e.path() / "summary.json");
    ASSERT_FALSE(mine.empty()) << e.path();
    if (mine == slurp(dir / "a" / "cases" / "gap_over_d=2" / "summary.json"))
      ++reused;
    else
      ++ran;
  }
  EXPECT_EQ(reused, 1);
  EXPECT_EQ(ran, 1);
  EXPECT_NE(slurp(dir / "c.log").find("reused from"), std::string::npos);
  fs::remove_all(dir);
}

// Seven kinds of damaged summary.json of one case: `--collect` names it, sets it aside and
// writes sweep.csv of the good case; the next sweep runs the case again, to the same table.
TEST(Sweep, DamagedSummaryIsSetAsideAndRunAgain) {
  const fs::path dir = intrude::testing::scratch_dir("sweep_damaged");
  std::ofstream(dir / "tiny.toml")
      << "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.03\n"
         "[intruders]\ndepth = 0.01\n[run]\noutput_every = 20\n[output]\nsnapshots = false\n";
  std::ofstream(dir / "s.toml")
      << "base = \"tiny.toml\"\nthreads = 1\n[vary]\n"
      << "\"intruders.gap_over_d\" = [0, 2]\n[set]\n\"bed.cache_dir\" = \""
      << (dir / "beds").string() << "\"\n";
  ASSERT_EQ(run_sweep(dir / "s.toml", dir / "out"), 0);
  const std::string table = read_csv_without_timing(dir / "out" / "sweep.csv");
  const fs::path summary = dir / "out" / "cases" / "gap_over_d=2" / "summary.json";
  const std::string good = slurp(summary);
  nlohmann::json null_work = nlohmann::json::parse(good), other_config = null_work;
  null_work["work_J"] = nullptr;
  other_config["config"]["intruders"]["speed"] = 0.5;
  const std::vector<std::string> damaged{good.substr(0, good.size() / 2),
                                         "",
                                         "{}",
                                         std::string("\x00\x01\xff\xfe binary", 11),
                                         "null",
                                         null_work.dump(),
                                         other_config.dump()};
  const std::string collect = std::string(INTRUDE_BINARY) + " sweep " + (dir / "s.toml").string() +
                              " --out " + (dir / "out").string() + " --collect > " +
                              (dir / "log").string() + " 2>&1";
  for (std::size_t k = 0; k < damaged.size(); ++k) {
    std::ofstream(summary, std::ios::binary | std::ios::trunc) << damaged[k];
    EXPECT_EQ(WEXITSTATUS(std::system(collect.c_str())), 0) << k << ": " << slurp(dir / "log");
    EXPECT_NE(slurp(dir / "log").find(summary.string() + " is unusable"), std::string::npos)
        << k << ": " << slurp(dir / "log");
    EXPECT_FALSE(fs::exists(summary)) << k;  // set aside
    const std::string rows = read_csv_without_timing(dir / "out" / "sweep.csv");
    EXPECT_EQ(std::count(rows.begin(), rows.end(), '\n'), 2) << k << ": " << rows;  // header, gap 0
    EXPECT_NE(rows.find("gap_over_d=0"), std::string::npos) << k;
    std::ofstream(summary, std::ios::binary | std::ios::trunc) << good;
  }
  int aside = 0;
  for (const auto& e : fs::directory_iterator(summary.parent_path()))
    aside += e.path().filename().string().starts_with("summary.json.bad-");
  EXPECT_EQ(aside, static_cast<int>(damaged.size()));
  std::ofstream(summary, std::ios::trunc) << "{}";
  ASSERT_EQ(run_sweep(dir / "s.toml", dir / "out"), 0);
  EXPECT_EQ(read_csv_without_timing(dir / "out" / "sweep.csv"), table);
  fs::remove_all(dir);
}

// A second sweep on a sweep directory in use is refused (exit 2), naming it and the holder.
TEST(Sweep, SecondSweepOnTheSameDirectoryIsRefused) {
  const fs::path dir = intrude::testing::scratch_dir("sweep_busy");
  fs::create_directories(dir / "out");
  std::ofstream(dir / "tiny.toml")  // small, should the sweep run after all
      << "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.03\n"
         "[intruders]\ndepth = 0.005\n[output]\nsnapshots = false\n";
  write_sweep(dir, "s.toml", dir / "beds");
  intrude::FileLock held;
  ASSERT_TRUE(held.try_lock(dir / "out" / ".lock"));
  const std::string cmd = std::string(INTRUDE_BINARY) + " sweep " + (dir / "s.toml").string() +
                          " --out " + (dir / "out").string() + " > " + (dir / "log").string() +
                          " 2>&1";
  EXPECT_EQ(WEXITSTATUS(std::system(cmd.c_str())), 2);
  const std::string expected = (dir / "out").string() +
                               "' is in use by another intrude sweep (PID " +
                               std::to_string(getpid()) + ")";
  EXPECT_NE(slurp(dir / "log").find(expected), std::string::npos) << slurp(dir / "log");
  EXPECT_FALSE(fs::exists(dir / "out" / "cases" / "gap_over_d=0"));
  fs::remove_all(dir);
}

// The same sweep under `mpirun -np 2`: ranks take whole cases, rank 0 collects; the results
// equal the single-process sweep.
TEST(Sweep, TwoMpiRanksEqualOneProcess) {
  if (std::system("command -v mpirun > /dev/null 2>&1") != 0) GTEST_SKIP() << "no mpirun";
  const fs::path dir =
      fs::temp_directory_path() / ("intrude_sweep_mpi_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tiny.toml")
      << "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.045\n"
         "[intruders]\ndepth = 0.02\n[run]\noutput_every = 20\n";
  for (const char* which : {"one", "two"})
    std::ofstream(dir / (std::string(which) + ".toml"))
        << "base = \"tiny.toml\"\nthreads = 1\n[vary]\n\"intruders.gap_over_d\" = [0, 2]\n"
        << "\"bed.seed\" = [1, 2]\n[set]\n\"bed.cache_dir\" = \"" << (dir / which).string()
        << "-beds\"\n";
  const std::string one = std::string(INTRUDE_BINARY) + " sweep " + (dir / "one.toml").string() +
                          " --out " + (dir / "one").string() + " --quiet > /dev/null 2>&1";
  ASSERT_EQ(WEXITSTATUS(std::system(one.c_str())), 0);
  const std::string two =
      "OMPI_MCA_mpi_warn_on_fork=0 mpirun --allow-run-as-root --oversubscribe -np 2 " +
      std::string(INTRUDE_BINARY) + " sweep " + (dir / "two.toml").string() + " --out " +
      (dir / "two").string() + " --quiet > " + (dir / "mpi.log").string() + " 2>&1";
  ASSERT_EQ(WEXITSTATUS(std::system(two.c_str())), 0) << std::ifstream(dir / "mpi.log").rdbuf();
  EXPECT_EQ(read_csv_without_timing(dir / "one" / "sweep.csv"),
            read_csv_without_timing(dir / "two" / "sweep.csv"));
  fs::remove_all(dir);
}

}  // namespace
