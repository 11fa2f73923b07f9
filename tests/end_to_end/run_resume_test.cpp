// A single run killed (SIGKILL) during bed preparation and again during the intrusion, and
// started again each time, resumes from its last checkpoints and ends with exactly the results
// of an uninterrupted run (same thread count). The files a run reads back and writes: a
// damaged checkpoint or cached bed is set aside and rebuilt, to the same results; a second run
// waits for a bed being prepared and is refused an output directory in use; unwritable output
// locations are found before the first step; a failed checkpoint write is a warning.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "../support/scratch_dir.hpp"
#include "intrude/io/config.hpp"
#include "intrude/io/files.hpp"
#include "intrude/run/outputs.hpp"

namespace {

namespace fs = std::filesystem;

std::vector<std::string> args_for(const fs::path& config, const fs::path& out) {
  return {INTRUDE_BINARY, "run", config.string(), "--out", out.string(), "--quiet"};
}

// Starts `args` with stdout and stderr to `log`; `file_size_limit` > 0 limits the size of
// every file the run writes (RLIMIT_FSIZE, SIGXFSZ ignored: writes beyond fail as on a full disk).
pid_t spawn(const std::vector<std::string>& args, const std::string& log = "/dev/null",
            rlim_t file_size_limit = 0) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    if (!freopen(log.c_str(), "w", stdout)) _exit(126);
    dup2(fileno(stdout), fileno(stderr));
    if (file_size_limit > 0) {
      signal(SIGXFSZ, SIG_IGN);
      const rlimit limit{file_size_limit, file_size_limit};
      setrlimit(RLIMIT_FSIZE, &limit);
    }
    execv(INTRUDE_BINARY, argv.data());
    _exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Starts a run and SIGKILLs it once `marker` exists; true if it was killed that way.
bool kill_when(const std::vector<std::string>& args, const fs::path& marker) {
  const pid_t pid = spawn(args);
  for (int i = 0; i < 60000; ++i) {  // up to 10 minutes on a loaded machine
    if (fs::exists(marker)) {
      kill(pid, SIGKILL);
      wait_exit(pid);
      return true;
    }
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) return false;  // finished first
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  wait_exit(pid);
  return false;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double work_of(const fs::path& summary) {
  const std::string s = slurp(summary);
  const auto k = s.find("\"work_J\":");
  return std::stod(s.substr(k + 9));
}

TEST(RunResume, KilledTwiceEqualsUninterrupted) {
  const fs::path dir = fs::temp_directory_path() / ("intrude_resume_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "tiny.toml")
      << "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.045\n"
         "[intruders]\ndepth = 0.025\n[run]\nthreads = 1\noutput_every = 20\n"
         "checkpoint_interval = 1e-9\n[bed]\ncache = false\n";
  ASSERT_EQ(wait_exit(spawn(args_for(dir / "tiny.toml", dir / "whole"))), 0);

  const auto args = args_for(dir / "tiny.toml", dir / "split");
  ASSERT_TRUE(kill_when(args, dir / "split" / "bed.partial")) << "not killed during the bed";
  ASSERT_TRUE(kill_when(args, dir / "split" / "intrusion.checkpoint"))
      << "not killed during the intrusion";
  EXPECT_FALSE(fs::exists(dir / "split" / "summary.json"));
  ASSERT_EQ(wait_exit(spawn(args)), 0);

  EXPECT_EQ(work_of(dir / "whole" / "summary.json"), work_of(dir / "split" / "summary.json"));
  EXPECT_EQ(slurp(dir / "whole" / "force.csv"), slurp(dir / "split" / "force.csv"));
  EXPECT_EQ(slurp(dir / "whole" / "bed.csv"), slurp(dir / "split" / "bed.csv"));
  EXPECT_FALSE(fs::exists(dir / "split" / "intrusion.checkpoint"));  // removed when finished
  fs::remove_all(dir);
}

// A run of [[intruders]] (a free ball dropped in, a box turning about a pivot on a
// segment, then sinking) killed during the bodies' motion resumes to the same bodies/NAME.csv,
// here on another thread count.
TEST(RunResume, BodiesKilledEqualsUninterrupted) {
  const fs::path dir = fs::temp_directory_path() / ("intrude_bodies_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "bodies.toml")
      << "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.045\n"
         "[run]\nthreads = 1\noutput_every = 20\nduration = 0.03\ncheckpoint_interval = 1e-9\n"
         "[output]\nsnapshots = false\n[bed]\ncache_dir = \""
      << (dir / "cache").string()
      << "\"\n"
         "[[intruders]]\nname = \"ball\"\nshape = \"sphere\"\nradius = 0.006\n"
         "position = [0.02, 0.025, 0.001]\nmotion = \"free\"\ndensity = 7800\n"
         "velocity = [0, 0, -1]\n"
         "[[intruders]]\nname = \"paddle\"\nshape = \"box\"\nsize = [0.004, 0.03, 0.012]\n"
         "position = [0.045, 0.025, 0.001]\n"
         "[[intruders.segments]]\nduration = 0.01\nvelocity = [0, 0, -0.5]\n"
         "[[intruders.segments]]\nangular_velocity = [0, 20, 0]\n"
         "pivot = [0.045, 0.025, 0.02]\n";
  ASSERT_EQ(wait_exit(spawn(args_for(dir / "bodies.toml", dir / "whole"))), 0);
  auto args = args_for(dir / "bodies.toml", dir / "split");
  args.push_back("--set");
  args.push_back("run.threads=2");
  ASSERT_TRUE(kill_when(args, dir / "split" / "bodies.checkpoint")) << "not killed while moving";
  EXPECT_FALSE(fs::exists(dir / "split" / "summary.json"));
  ASSERT_EQ(wait_exit(spawn(args)), 0);
  for (const char* body : {"ball", "paddle"}) {
    const fs::path name = fs::path("bodies") / (std::string(body) + ".csv");
    const std::string whole = slurp(dir / "whole" / name);
    EXPECT_GT(whole.size(), 1000u);
    EXPECT_EQ(whole, slurp(dir / "split" / name)) << body;
  }
  EXPECT_FALSE(fs::exists(dir / "split" / "bodies.checkpoint"));
  fs::remove_all(dir);
}

// Smaller than the tests above: about 470 grains, 1.5 cm of intrusion.
const char* kTiny =
    "[particles]\ndiameter = 0.006\n[container]\nsize = [0.06, 0.05]\nfill_height = 0.03\n"
    "[intruders]\ndepth = 0.015\n[run]\nthreads = 1\noutput_every = 20\n"
    "checkpoint_interval = 1e-9\n[output]\nsnapshots = false\n";

// The files in `dir` whose name starts with `prefix`.
int count_files(const fs::path& dir, const std::string& prefix) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    n += e.path().filename().string().starts_with(prefix);
  return n;
}

void flip_middle_byte(const fs::path& file) {
  std::fstream f(file, std::ios::in | std::ios::out | std::ios::binary);
  const auto at = static_cast<std::streamoff>(fs::file_size(file) / 2);
  f.seekg(at);
  const char c = static_cast<char>(f.get() ^ 0x40);
  f.seekp(at);
  f.put(c);
}

// A damaged intrusion checkpoint is set aside and the run starts over; a damaged cached bed is
// set aside and prepared anew, by a run that first waits for the bed's lock; both end with the
// results of the undamaged run.
TEST(RunFiles, DamagedCheckpointAndCachedBedAreSetAsideAndRebuilt) {
  const fs::path dir = intrude::testing::scratch_dir("damaged");
  std::ofstream(dir / "tiny.toml")
      << kTiny << "[bed]\ncache_dir = \"" << (dir / "beds").string() << "\"\n";
  ASSERT_EQ(wait_exit(spawn(args_for(dir / "tiny.toml", dir / "whole"))), 0);
  const std::string force = slurp(dir / "whole" / "force.csv");

  const auto args = args_for(dir / "tiny.toml", dir / "split");
  ASSERT_TRUE(kill_when(args, dir / "split" / "intrusion.checkpoint"));
  flip_middle_byte(dir / "split" / "intrusion.checkpoint");
  ASSERT_EQ(wait_exit(spawn(args, (dir / "split.log").string())), 0) << slurp(dir / "split.log");
  EXPECT_NE(slurp(dir / "split.log").find("intrusion.checkpoint is unusable: checksum mismatch"),
            std::string::npos)
      << slurp(dir / "split.log");
  EXPECT_EQ(count_files(dir / "split", "intrusion.checkpoint.bad-"), 1);
  EXPECT_EQ(slurp(dir / "split" / "force.csv"), force);

  const intrude::RunConfig cfg = intrude::load_run_config((dir / "tiny.toml").string());
  const intrude::BedCacheEntry entry = intrude::bed_cache_entry(cfg);
  flip_middle_byte(entry.bed);
  intrude::FileLock held;  // as a run preparing this bed would
  ASSERT_TRUE(held.try_lock(entry.lock));
  const fs::path log = dir / "third.log";
  const pid_t third = spawn(args_for(dir / "tiny.toml", dir / "third"), log.string());
  bool waits = false;
  for (int i = 0; i < 3000 && !waits; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    waits = slurp(log).find("waiting for the bed") != std::string::npos;
  }
  EXPECT_TRUE(waits) << slurp(log);
  EXPECT_EQ(count_files(dir / "beds", entry.bed.filename().string() + ".bad-"), 0);
  held.unlock();
  ASSERT_EQ(wait_exit(third), 0) << slurp(log);
  EXPECT_NE(slurp(log).find(entry.bed.string() + " is unusable: checksum mismatch"),
            std::string::npos)
      << slurp(log);
  EXPECT_EQ(count_files(dir / "beds", entry.bed.filename().string() + ".bad-"), 1);
  EXPECT_EQ(count_files(dir / "beds", entry.meta.filename().string() + ".bad-"), 1);
  EXPECT_EQ(slurp(dir / "third" / "force.csv"), force);
  fs::remove_all(dir);
}

// A second run on an output directory in use is refused (exit 2) naming it and the holder.
TEST(RunFiles, SecondRunOnTheSameOutIsRefused) {
  const fs::path dir = intrude::testing::scratch_dir("busy");
  fs::create_directories(dir / "out");
  std::ofstream(dir / "tiny.toml") << kTiny << "[bed]\ncache = false\n";
  intrude::FileLock held;
  ASSERT_TRUE(held.try_lock(dir / "out" / ".lock"));
  const fs::path log = dir / "log";
  EXPECT_EQ(wait_exit(spawn(args_for(dir / "tiny.toml", dir / "out"), log.string())), 2);
  const std::string expected = (dir / "out").string() + "' is in use by another intrude run (PID " +
                               std::to_string(getpid()) + ")";
  EXPECT_NE(slurp(log).find(expected), std::string::npos) << slurp(log);
  EXPECT_EQ(count_files(dir / "out", ""), 1);  // .lock only
  fs::remove_all(dir);
}

// One steel ball falling onto a floor: a scene of intrude simulate that takes no time.
constexpr const char* kScene = R"(
[simulation]
duration = 1e-5
timestep = 1e-7
output_interval = 1e-6
[materials.steel]
density = 7850.0
youngs_modulus = 2.08e11
poisson_ratio = 0.3
[[interactions]]
materials = ["steel", "steel"]
restitution = 0.9
friction = 0.3
[[particles]]
material = "steel"
radius = 0.01
position = [0.0, 0.0, 0.0101]
velocity = [0.0, 0.0, -1.0]
[[planes]]
material = "steel"
point = [0.0, 0.0, 0.0]
normal = [0.0, 0.0, 1.0]
)";

std::vector<std::string> simulate_args(const fs::path& scene, const fs::path& out) {
  return {INTRUDE_BINARY, "simulate", scene.string(), "--out", out.string()};
}

// intrude simulate holds the lock of its output directory as intrude run does: a second run on
// it is refused (exit 2) naming it and the holder, and writes nothing; the leftover of a killed
// writer is removed by the next run.
TEST(RunFiles, SimulateOnAnOutInUseIsRefused) {
  const fs::path dir = intrude::testing::scratch_dir("simulate-busy");
  fs::create_directories(dir / "out");
  std::ofstream(dir / "scene.toml") << kScene;
  std::ofstream(dir / "out" / "trajectory.csv.tmp.999999") << "half a file";
  const fs::path log = dir / "log";
  {
    intrude::FileLock held;
    ASSERT_TRUE(held.try_lock(dir / "out" / ".lock"));
    EXPECT_EQ(wait_exit(spawn(simulate_args(dir / "scene.toml", dir / "out"), log.string())), 2);
    const std::string expected = (dir / "out").string() +
                                 "' is in use by another intrude run (PID " +
                                 std::to_string(getpid()) + ")";
    EXPECT_NE(slurp(log).find(expected), std::string::npos) << slurp(log);
    EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.csv"));
  }
  EXPECT_EQ(wait_exit(spawn(simulate_args(dir / "scene.toml", dir / "out"), log.string())), 0)
      << slurp(log);
  EXPECT_TRUE(fs::exists(dir / "out" / "trajectory.csv"));
  EXPECT_FALSE(fs::exists(dir / "out" / "trajectory.csv.tmp.999999"));
  fs::remove_all(dir);
}

// A scene that runs away (a grain of density 1e-300: its first contact accelerates it to
// infinity) stops with exit 1 and leaves no trajectory.csv and no temporary file.
TEST(RunFiles, SimulateThatRunsAwayLeavesNoFile) {
  const fs::path dir = intrude::testing::scratch_dir("simulate-runaway");
  std::string scene = kScene;
  scene.replace(scene.find("duration = 1e-5"), 15, "duration = 3e-4");
  scene.replace(scene.find("density = 7850.0"), 16, "density = 1e-300");
  std::ofstream(dir / "scene.toml") << scene;
  const fs::path log = dir / "log";
  EXPECT_EQ(wait_exit(spawn(simulate_args(dir / "scene.toml", dir / "out"), log.string())), 1)
      << slurp(log);
  EXPECT_NE(slurp(log).find("ran away"), std::string::npos) << slurp(log);
  ASSERT_TRUE(fs::is_directory(dir / "out"));
  for (const auto& e : fs::directory_iterator(dir / "out"))
    EXPECT_EQ(e.path().filename(), ".lock") << e.path();
  fs::remove_all(dir);
}

// An output directory or bed cache that cannot be written is a config error (exit 2) before
// anything is prepared or written.
TEST(RunFiles, UnwritableLocationsAreFoundBeforeTheFirstStep) {
  const fs::path dir = intrude::testing::scratch_dir("unwritable");
  std::ofstream(dir / "file") << "x";  // a directory cannot be made under a file
  std::ofstream(dir / "tiny.toml")
      << kTiny << "[bed]\ncache_dir = \"" << (dir / "file" / "beds").string() << "\"\n";
  const fs::path log = dir / "log";
  EXPECT_EQ(wait_exit(spawn(args_for(dir / "tiny.toml", dir / "out"), log.string())), 2);
  EXPECT_NE(slurp(log).find("bed cache directory '" + (dir / "file" / "beds").string() + "'"),
            std::string::npos)
      << slurp(log);
  EXPECT_FALSE(fs::exists(dir / "out"));
  auto args = args_for(dir / "tiny.toml", dir / "file" / "out");
  args.push_back("--set");
  args.push_back("bed.cache=false");
  EXPECT_EQ(wait_exit(spawn(args, log.string())), 2);
  EXPECT_NE(slurp(log).find("output directory '" + (dir / "file" / "out").string() + "'"),
            std::string::npos)
      << slurp(log);
  fs::remove_all(dir);
}

// Checkpoints that cannot be written (here: larger than the file size limit, as on a full disk)
// are warnings: the run ends with its results and leaves no temporary file.
TEST(RunFiles, FailedCheckpointWritesAreWarnings) {
  const fs::path dir = intrude::testing::scratch_dir("full");
  std::ofstream(dir / "tiny.toml") << kTiny << "[bed]\ncache = false\n";
  const fs::path log = dir / "log";
  ASSERT_EQ(wait_exit(spawn(args_for(dir / "tiny.toml", dir / "out"), log.string(), 200000)), 0)
      << slurp(log);
  EXPECT_NE(slurp(log).find("warning: checkpoint " + (dir / "out" / "bed.partial").string() +
                            " not written"),
            std::string::npos)
      << slurp(log);
  EXPECT_NE(slurp(log).find("warning: checkpoint " +
                            (dir / "out" / "intrusion.checkpoint").string() + " not written"),
            std::string::npos)
      << slurp(log);
  EXPECT_TRUE(fs::exists(dir / "out" / "summary.json"));
  for (const auto& e : fs::recursive_directory_iterator(dir / "out"))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

}  // namespace
