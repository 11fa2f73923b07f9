// `intrude simulate` scenes: a general TOML description of materials, interactions, particles
// and planes for verification cases (single collisions, sliding, ...), and the trajectory
// writer (trajectory.csv: time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz).
#pragma once

#include <iosfwd>
#include <string>

#include "intrude/sim/world.hpp"

namespace intrude {

struct Scene {
  World world;
  double duration = 1e-3;         // s
  double output_interval = 1e-6;  // s
};

Scene parse_scene(const std::string& toml_text, const std::string& source);
Scene load_scene(const std::string& path);

// Steps the scene to its duration, writing the CSV header and one row per particle at t = 0 and
// at every output interval (rounded to whole steps).
void run_scene(Scene& scene, std::ostream& trajectory_csv);

void write_trajectory_header(std::ostream& out);
void write_trajectory_rows(std::ostream& out, const World& world);

}  // namespace intrude
