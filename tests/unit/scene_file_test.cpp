// `intrude simulate` scenes: every value that is not finite, a density beyond any solid, two
// particles at one point, a plane's normal that is no direction, a value where a table
// belongs and a scene that would take more than 1e9 steps are errors naming the key.
#include "intrude/io/scene_file.hpp"

#include <gtest/gtest.h>

#include <string>

#include "intrude/io/config.hpp"

namespace intrude {
namespace {

const std::string kScene = R"([simulation]
duration = 5e-4
timestep = 1e-7
gravity = [0.0, 0.0, -9.81]
output_interval = 2.5e-6

[materials.grain]
density = 1100.0
youngs_modulus = 5e6
poisson_ratio = 0.3

[[interactions]]
materials = ["grain", "grain"]
restitution = 0.2
friction = 0.5

[[planes]]
material = "grain"
point = [0.0, 0.0, -0.01]
normal = [0.0, 0.0, 1.0]
velocity = [0.0, 0.0, 0.0]

[[particles]]
material = "grain"
radius = 0.001
position = [-0.00105, 0.0, 0.0]
velocity = [0.5, 0.0, 0.0]
angular_velocity = [0.0, 0.0, 0.0]

[[particles]]
material = "grain"
radius = 0.001
position = [0.00105, 0.0, 0.0]
velocity = [-0.5, 0.0, 0.0]
)";

struct BadScene {
  const char* from;  // replaced (first occurrence) ...
  const char* to;    // ... by this
  const char* key;   // the message names it
};

class SceneFile : public ::testing::TestWithParam<BadScene> {};

TEST_P(SceneFile, BadValueIsAnErrorNamingTheKey) {
  const BadScene& b = GetParam();
  std::string text = kScene;
  const auto at = text.find(b.from);
  ASSERT_NE(at, std::string::npos) << b.from;
  text.replace(at, std::string(b.from).size(), b.to);
  try {
    parse_scene(text, "s.toml");
    FAIL() << "accepted: " << b.to;
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find(b.key), std::string::npos) << e.what();
  }
}

INSTANTIATE_TEST_SUITE_P(
    Cases, SceneFile,
    ::testing::Values(
        BadScene{"gravity = [0.0, 0.0, -9.81]", "gravity = [nan, 0.0, -9.81]",
                 "simulation.gravity"},
        BadScene{"gravity = [0.0, 0.0, -9.81]", "gravity = [0.0, 0.0, -inf]", "simulation.gravity"},
        BadScene{"position = [-0.00105, 0.0, 0.0]", "position = [nan, 0.0, 0.0]",
                 "particles[0].position"},
        BadScene{"velocity = [0.5, 0.0, 0.0]", "velocity = [inf, 0.0, 0.0]",
                 "particles[0].velocity"},
        BadScene{"angular_velocity = [0.0, 0.0, 0.0]", "angular_velocity = [0.0, nan, 0.0]",
                 "particles[0].angular_velocity"},
        BadScene{"normal = [0.0, 0.0, 1.0]", "normal = [nan, 0.0, 1.0]", "planes[0].normal"},
        BadScene{"normal = [0.0, 0.0, 1.0]", "normal = [0.0, 0.0, 0.0]", "planes[0].normal"},
        BadScene{"velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, nan, 0.0]", "planes[0].velocity"},
        BadScene{"velocity = [0.0, 0.0, 0.0]", "velocity = [0.0, 0.0, 1e4]", "plane0"},
        BadScene{"density = 1100.0", "density = 1e308", "materials.grain.density"},
        BadScene{"position = [0.00105, 0.0, 0.0]", "position = [-0.00105, 0.0, 0.0]",
                 "particles[1].position"},
        BadScene{"timestep = 1e-7", "timestep = 1e-300", "simulation.timestep"},
        BadScene{"[simulation]\nduration = 5e-4\ntimestep = 1e-7\ngravity = [0.0, 0.0, -9.81]\n"
                 "output_interval = 2.5e-6\n",
                 "simulation = 3\n", "simulation"},
        BadScene{"[materials.grain]", "materials = 3\n[materials.grain]", "materials"}),
    [](const ::testing::TestParamInfo<BadScene>& param_info) {
      return "case" + std::to_string(param_info.index);
    });

TEST(SceneFileLimits, ManyStepsNeedAllowLarge) {
  std::string text = kScene;
  text.replace(text.find("duration = 5e-4"), 15, "duration = 200\nallow_large = true");
  const Scene sc = parse_scene(text, "s.toml");
  EXPECT_EQ(sc.duration, 200.0);
}

TEST(SceneFileLimits, TheExampleScenesAreValid) {
  EXPECT_NO_THROW(load_scene(INTRUDE_SOURCE_DIR "/examples/verify/head_on_particles.toml"));
  EXPECT_THROW(load_scene(INTRUDE_SOURCE_DIR "/examples/verify"), ConfigError);
}

}  // namespace
}  // namespace intrude
