// End to end through the `intrude` binary: a small bed is poured, two rods are pushed in, the
// force grows with depth; the bed is reused from the cache on the second run; bad input fails
// with exit code 2 and leaves nothing behind.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {

namespace fs = std::filesystem;

const char* kTiny =
    " --set particles.diameter=0.006 --set container.size=[0.06,0.05]"
    " --set container.fill_height=0.045 --set intruders.depth=0.025 --set intruders.gap_over_d=1"
    " --set run.output_every=20 --set run.threads=1 --quiet";

int run(const std::string& args) {
  const std::string cmd = std::string(INTRUDE_BINARY) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WEXITSTATUS(status);
}

struct Rows {
  std::vector<double> depth, fz;
};
Rows read_force(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(
      line,
      "time_s,depth_m,fz_total_N,fx_rod0_N,fy_rod0_N,fz_rod0_N,fx_rod1_N,fy_rod1_N,fz_rod1_N");
  Rows r;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string c;
    std::vector<double> v;
    while (std::getline(s, c, ',')) v.push_back(std::stod(c));
    r.depth.push_back(v[1]);
    r.fz.push_back(v[2]);
  }
  return r;
}

class EndToEnd : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("intrude_e2e_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    config_ = dir_ / "tiny.toml";
    std::ofstream(config_) << "[bed]\ncache_dir = \"" << (dir_ / "beds").string() << "\"\n";
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_, config_;
};

TEST_F(EndToEnd, ForceGrowsWithDepthAndBedIsReused) {
  const fs::path out = dir_ / "run1";
  ASSERT_EQ(run("run " + config_.string() + kTiny + " --out " + out.string()), 0);
  for (const char* f : {"force.csv", "summary.json", "config.toml", "bed.csv"})
    EXPECT_TRUE(fs::exists(out / f)) << f;
  const Rows r = read_force(out / "force.csv");
  ASSERT_GT(r.depth.size(), 50u);
  EXPECT_LT(r.depth.front(), 0.0);  // starts above the free surface
  EXPECT_NEAR(r.depth.back(), 0.025, 1e-4);
  // Mean force over the deepest third exceeds that over the shallowest third below the surface.
  double shallow = 0, deep = 0;
  int ns = 0, nd = 0;
  for (std::size_t i = 0; i < r.depth.size(); ++i) {
    if (r.depth[i] > 0 && r.depth[i] < 0.025 / 3) shallow += r.fz[i], ++ns;
    if (r.depth[i] > 2 * 0.025 / 3) deep += r.fz[i], ++nd;
  }
  ASSERT_GT(ns, 5);
  ASSERT_GT(nd, 5);
  EXPECT_GT(deep / nd, 1.5 * shallow / ns);
  std::ifstream sj(out / "summary.json");
  const auto s = nlohmann::json::parse(sj);
  EXPECT_GT(s["work_J"].get<double>(), 0.0);
  EXPECT_FALSE(s["bed"]["cached"].get<bool>());
  EXPECT_GT(s["packing_fraction"].get<double>(), 0.5);
  EXPECT_LT(s["packing_fraction"].get<double>(), 0.66);

  // The second run reuses the cached bed and gives the same work (deterministic).
  const fs::path out2 = dir_ / "run2";
  ASSERT_EQ(run("run " + config_.string() + kTiny + " --out " + out2.string()), 0);
  std::ifstream sj2(out2 / "summary.json");
  const auto s2 = nlohmann::json::parse(sj2);
  EXPECT_TRUE(s2["bed"]["cached"].get<bool>());
  EXPECT_EQ(s2["work_J"].get<double>(), s["work_J"].get<double>());
}

TEST_F(EndToEnd, BadInputFailsCleanly) {
  const fs::path out = dir_ / "bad";
  EXPECT_EQ(run("run " + config_.string() + kTiny + " --set particles.restitution=0 --out " +
                out.string()),
            2);
  EXPECT_EQ(run("run " + config_.string() + kTiny + " --set bed.nonsense=1 --out " + out.string()),
            2);
  EXPECT_EQ(run("run " + (dir_ / "missing.toml").string() + " --out " + out.string()), 2);
  // A directory is no config, scene or sweep file.
  for (const char* command : {"run", "simulate", "sweep"})
    EXPECT_EQ(run(std::string(command) + " " + dir_.string() + " --out " + out.string()), 2)
        << command;
  // Past the limits of the estimate made before anything runs.
  EXPECT_EQ(
      run("run " + config_.string() + kTiny + " --set run.timestep=1e-300 --out " + out.string()),
      2);
  EXPECT_FALSE(fs::exists(out));
}

TEST_F(EndToEnd, UsageErrorsExitTwo) {
  EXPECT_EQ(run("run"), 2);                                               // the config is missing
  EXPECT_EQ(run("run " + config_.string() + " --bogus"), 2);              // an unknown option
  EXPECT_EQ(run("nonsense"), 2);                                          // an unknown subcommand
  EXPECT_EQ(run("sweep x.toml --reuse " + (dir_ / "none").string()), 2);  // a failed check
  EXPECT_EQ(run("--version"), 0);
  EXPECT_EQ(run("run --help"), 0);
  // What a command says on stderr, with its exit code.
  const auto stderr_of = [&](const std::string& args, int& code) {
    const fs::path log = dir_ / "usage.log";
    const std::string cmd = std::string(INTRUDE_BINARY) + " " + args + " 2> " + log.string();
    code = WEXITSTATUS(std::system(cmd.c_str()));
    std::ifstream in(log);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  // An unknown subcommand is named, with the known ones (CLI11 alone says only that a
  // subcommand is required).
  int code = 0;
  std::string text = stderr_of("nonsense x.toml", code);
  EXPECT_EQ(code, 2);
  EXPECT_NE(text.find("unknown subcommand 'nonsense': one of run, rft, simulate, sweep, analyze"),
            std::string::npos)
      << text;
  // intrude analyze of what is not a run or sweep directory: missing, empty, a file.
  fs::create_directories(dir_ / "empty");
  for (const auto& [what, why] : {std::pair{dir_ / "none", "it does not exist"},
                                  std::pair{dir_ / "empty", "no summary.json and no cases/"},
                                  std::pair{config_, "it is a file"}}) {
    text = stderr_of("analyze " + what.string(), code);
    EXPECT_EQ(code, 2) << what;
    EXPECT_NE(text.find(what.string() + "' is neither a run directory nor a sweep directory"),
              std::string::npos)
        << text;
    EXPECT_NE(text.find(why), std::string::npos) << text;
  }
}

}  // namespace
