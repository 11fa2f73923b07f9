// A single run killed (SIGKILL) during bed preparation and again during the intrusion, and
// started again each time, resumes from its last checkpoints and ends with exactly the results
// of an uninterrupted run (same thread count).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

namespace {

namespace fs = std::filesystem;

std::vector<std::string> args_for(const fs::path& config, const fs::path& out) {
  return {INTRUDE_BINARY, "run", config.string(), "--out", out.string(), "--quiet"};
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    freopen("/dev/null", "w", stderr);
    freopen("/dev/null", "w", stdout);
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

}  // namespace
