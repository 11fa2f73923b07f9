// `intrude simulate SCENE.toml [--out DIR]`: writes DIR/trajectory.csv atomically, holding the
// lock of DIR (a second run on it is refused, as one of intrude run).
#include <fmt/format.h>

#include <filesystem>

#include "commands.hpp"
#include "intrude/io/files.hpp"
#include "intrude/io/scene_file.hpp"

namespace intrude::app {

int simulate_command(const SimulateOptions& o) {
  Scene scene = load_scene(o.scene);  // validates before anything is written
  const std::filesystem::path out =
      o.out.empty() ? std::filesystem::path("runs") / std::filesystem::path(o.scene).stem()
                    : std::filesystem::path(o.out);
  FileLock lock;  // held to the end of the run
  locked_output_directory(out, lock);
  write_atomically(out / "trajectory.csv", [&](std::ostream& s) { run_scene(scene, s); });
  fmt::print("wrote {} ({} particles, {} steps)\n", (out / "trajectory.csv").string(),
             scene.world.particles.size(), scene.world.steps_done());
  return 0;
}

}  // namespace intrude::app
