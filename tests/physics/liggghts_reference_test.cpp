// Replays the single-collision scenes of examples/verify/ and compares every quantity of every
// output row with the trajectories LIGGGHTS 3.8 computed for the same scenes
// (bench/vs-liggghts/collisions/reference/, made by bench/vs-liggghts/collisions/compare.py).
// Same inputs must give the same trajectories to round-off over the whole collision.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "intrude/io/scene_file.hpp"

namespace intrude {
namespace {

namespace fs = std::filesystem;

std::vector<std::vector<double>> read_csv(std::istream& in) {
  std::vector<std::vector<double>> rows;
  std::string line;
  std::getline(in, line);  // header
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string cell;
    while (std::getline(s, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

class LiggghtsReference : public ::testing::TestWithParam<std::string> {};

TEST_P(LiggghtsReference, TrajectoryMatchesToRoundOff) {
  const fs::path root = INTRUDE_SOURCE_DIR;
  const fs::path scene_path = root / "examples/verify" / (GetParam() + ".toml");
  const fs::path ref_path = root / "bench/vs-liggghts/collisions/reference" / (GetParam() + ".csv");
  ASSERT_TRUE(fs::exists(ref_path)) << ref_path;
  Scene scene = load_scene(scene_path.string());
  std::stringstream out;
  run_scene(scene, out);
  std::ifstream ref_in(ref_path);
  const auto ours = read_csv(out), ref = read_csv(ref_in);
  ASSERT_EQ(ours.size(), ref.size());
  ASSERT_GT(ref.size(), 10u);
  // Deviation of each column relative to that column's largest magnitude over the run.
  const std::size_t ncol = ref[0].size();
  std::vector<double> scale(ncol, 0.0), dev(ncol, 0.0);
  for (const auto& row : ref)
    for (std::size_t c = 0; c < ncol; ++c) scale[c] = std::max(scale[c], std::fabs(row[c]));
  for (std::size_t r = 0; r < ref.size(); ++r)
    for (std::size_t c = 0; c < ncol; ++c)
      dev[c] = std::max(dev[c], std::fabs(ours[r][c] - ref[r][c]));
  const char* names[] = {"time", "id", "x",  "y",  "z",  "vx", "vy", "vz", "wx",
                         "wy",   "wz", "fx", "fy", "fz", "tx", "ty", "tz"};
  for (std::size_t c = 0; c < ncol; ++c)
    if (scale[c] > 0) {
      EXPECT_LT(dev[c] / scale[c], 1e-9) << names[c];
    }
}

INSTANTIATE_TEST_SUITE_P(Scenes, LiggghtsReference,
                         ::testing::Values("head_on_particles", "head_on_wall", "oblique_wall",
                                           "oblique_particles", "sliding_to_rolling",
                                           "sliding_overlap_start"));

}  // namespace
}  // namespace intrude
