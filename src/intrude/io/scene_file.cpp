// Scene reading for `intrude simulate` and the trajectory CSV.
#include "intrude/io/scene_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <tuple>

#include "intrude/io/body_spec.hpp"
#include "intrude/io/toml_reader.hpp"
#include "intrude/scene/bodies.hpp"
#include "intrude/scene/runaway.hpp"

namespace intrude {

namespace {

Vec3 read_vec3(Reader& r, const std::string& key, Vec3 fallback, bool required = false) {
  const toml::node* n = r.get(key);
  if (!n) {
    if (required) fail(r.name(key), "missing", "is required: an array of three numbers");
    return fallback;
  }
  const toml::array* a = n->as_array();
  if (!a || a->size() != 3 || !(*a)[0].is_number() || !(*a)[1].is_number() || !(*a)[2].is_number())
    fail(r.name(key), describe(*n), "must be an array of three finite numbers");
  const Vec3 v{(*a)[0].value<double>().value(), (*a)[1].value<double>().value(),
               (*a)[2].value<double>().value()};
  if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
    fail(r.name(key), describe(*n), "must be an array of three finite numbers");
  return v;
}

// The table `key` of the root (nullptr if absent); any other value there is an error.
const toml::table* section_table(const toml::table& root, const char* key) {
  const toml::node* n = root.get(key);
  if (n && !n->is_table())
    fail(key, describe(*n), "must be a table: the section [" + std::string(key) + "]");
  return n ? n->as_table() : nullptr;
}

std::uint32_t read_material(Reader& r, const World& w) {
  std::string name;
  r.string("material", name);
  if (name.empty())
    fail(r.name("material"), "missing", "is required: the name of a [materials.NAME] table");
  if (!w.materials.contains(name)) {
    std::string names;
    for (std::uint32_t i = 0; i < w.materials.size(); ++i)
      names += (i ? ", " : "") + w.materials.material(i).name;
    fail(r.name("material"), "\"" + name + "\"", "is not defined; the materials are " + names);
  }
  return w.materials.find(name);
}

const toml::array* array_of_tables(const toml::table& root, const char* key) {
  const toml::node* n = root.get(key);
  if (!n) return nullptr;
  if (!n->is_array_of_tables())
    fail(key, describe(*n), "must be an array of tables ([[" + std::string(key) + "]])");
  return n->as_array();
}

const auto positive = [](double v) { return v > 0.0; };

// Densities beyond any solid (osmium: 22.6e3 kg/m^3) by far: masses and forces stay finite.
constexpr double kMaxDensity = 1e6;  // kg/m^3
// Steps a scene may take (its duration over its time step).
constexpr double kMaxSceneSteps = 1e9;

// Two particles at one position have no contact normal: an error naming both.
void refuse_coincident(const Particles& p) {
  std::vector<std::uint32_t> order(p.size());
  for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
  const auto key = [&](std::uint32_t i) {
    return std::tuple(p.position[i].x, p.position[i].y, p.position[i].z);
  };
  std::sort(order.begin(), order.end(),
            [&](std::uint32_t a, std::uint32_t b) { return key(a) < key(b); });
  for (std::size_t k = 1; k < order.size(); ++k)
    if (key(order[k]) == key(order[k - 1])) {
      const std::uint32_t a = std::min(order[k], order[k - 1]),
                          b = std::max(order[k], order[k - 1]);
      const Vec3& x = p.position[a];
      fail(fmt::format("particles[{}].position", b), fmt::format("[{}, {}, {}]", x.x, x.y, x.z),
           fmt::format("is the position of particles[{}]: two particles cannot start at one "
                       "point",
                       a));
    }
}

}  // namespace

Scene parse_scene(const std::string& toml_text, const std::string& source) {
  toml::table root = parse_toml(toml_text, source, "scene");
  for (const auto& [k, v] : root) {
    const std::string key(k.str());
    if (key != "simulation" && key != "materials" && key != "interactions" && key != "particles" &&
        key != "planes" && key != "intruders")
      fail(key, describe(v),
           "unknown key; a scene has [simulation], [materials.NAME], "
           "[[interactions]], [[particles]], [[planes]] and [[intruders]]");
  }
  Scene sc;
  World& w = sc.world;
  {
    const toml::table* sim = section_table(root, "simulation");
    toml::table empty;
    Reader r(sim ? *sim : empty, "simulation");
    r.number("duration", sc.duration, positive, "must be > 0");
    r.number("timestep", w.settings.timestep, positive, "must be > 0");
    r.number("output_interval", sc.output_interval, positive, "must be > 0");
    w.settings.gravity = read_vec3(r, "gravity", {0.0, 0.0, 0.0});
    r.number("skin", w.settings.skin, positive, "must be > 0 (m)");
    std::int64_t sort = w.settings.sort_every_rebuilds;
    r.integer("sort_every_rebuilds", sort, 0, 1000000, "must be >= 0");
    w.settings.sort_every_rebuilds = static_cast<int>(sort);
    bool allow_large = false;
    r.boolean("allow_large", allow_large);
    r.reject_unknown();
    const double steps = sc.duration / w.settings.timestep;
    if (!allow_large && steps > kMaxSceneSteps)
      fail("simulation.timestep", fmt::format("{}", w.settings.timestep),
           fmt::format("gives duration / timestep = {:.3g} steps, more than the limit of {:.0e} "
                       "(set simulation.allow_large = true to run it anyway)",
                       steps, kMaxSceneSteps));
  }
  if (const toml::table* mats = section_table(root, "materials")) {
    for (const auto& [k, v] : *mats) {
      const std::string name(k.str());
      if (!v.is_table()) fail("materials." + name, describe(v), "must be a table");
      Reader r(*v.as_table(), "materials." + name);
      Material m;
      m.name = name;
      r.number(
          "density", m.density, [](double rho) { return rho > 0.0 && rho <= kMaxDensity; },
          "must be in (0, 1e6] (kg/m^3)");
      r.number("youngs_modulus", m.youngs_modulus, positive, "must be > 0");
      r.number(
          "poisson_ratio", m.poisson_ratio, [](double x) { return x > -1.0 && x < 0.5; },
          "must be in (-1, 0.5)");
      r.reject_unknown();
      w.materials.add(m);
    }
  }
  if (w.materials.size() == 0)
    fail("materials", "missing", "at least one [materials.NAME] table is required");
  if (const toml::array* inter = array_of_tables(root, "interactions")) {
    for (std::size_t i = 0; i < inter->size(); ++i) {
      Reader r(*(*inter)[i].as_table(), fmt::format("interactions[{}]", i));
      const toml::node* pair = r.get("materials");
      const toml::array* a = pair ? pair->as_array() : nullptr;
      if (!a || a->size() != 2 || !(*a)[0].is_string() || !(*a)[1].is_string())
        fail(r.name("materials"), pair ? describe(*pair) : "missing",
             "must be an array of two material names");
      std::uint32_t m[2];
      for (int s = 0; s < 2; ++s) {
        const std::string name = (*a)[s].value<std::string>().value();
        if (!w.materials.contains(name))
          fail(r.name("materials"), describe(*pair), "names an undefined material '" + name + "'");
        m[s] = w.materials.find(name);
      }
      double e = 1.0, mu = 0.0;
      r.number(
          "restitution", e, [](double x) { return x > 0.0 && x <= 1.0; }, "must be in (0, 1]");
      r.number(
          "friction", mu, [](double x) { return x >= 0.0; }, "must be >= 0");
      r.reject_unknown();
      w.materials.set_interaction(m[0], m[1], e, mu);
    }
  }
  if (const toml::array* parts = array_of_tables(root, "particles")) {
    for (std::size_t i = 0; i < parts->size(); ++i) {
      Reader r(*(*parts)[i].as_table(), fmt::format("particles[{}]", i));
      const std::uint32_t mat = read_material(r, w);
      double radius = 0.0;
      r.number("radius", radius, positive, "must be > 0");
      if (radius <= 0.0) fail(r.name("radius"), "missing", "is required (m)");
      const Vec3 x = read_vec3(r, "position", {}, true);
      const Vec3 v = read_vec3(r, "velocity", {});
      const Vec3 om = read_vec3(r, "angular_velocity", {});
      r.reject_unknown();
      w.particles.add(x, v, om, radius, w.materials.material(mat).density, mat);
    }
  }
  if (const toml::array* planes = array_of_tables(root, "planes")) {
    for (std::size_t i = 0; i < planes->size(); ++i) {
      Reader r(*(*planes)[i].as_table(), fmt::format("planes[{}]", i));
      Body b;
      b.name = fmt::format("plane{}", i);
      b.material = read_material(r, w);
      const Vec3 point = read_vec3(r, "point", {}, true);
      const Vec3 normal = read_vec3(r, "normal", {}, true);
      const double len = norm(normal);
      if (!(len > 0.0) || !std::isfinite(len))
        fail(r.name("normal"), fmt::format("[{}, {}, {}]", normal.x, normal.y, normal.z),
             "must be a non-zero vector");
      b.velocity = read_vec3(r, "velocity", {});
      r.reject_unknown();
      b.shape = Plane{point, (1.0 / len) * normal};
      b.reference = point;
      w.bodies.push_back(b);
    }
  }
  // [[intruders]] as in run configs (io/body_spec.hpp), each with a material of its own that
  // meets every particle material with its restitution and friction; position is the reference
  // point's, absolute (a scene has no bed surface).
  if (const toml::array* bodies = array_of_tables(root, "intruders")) {
    const std::vector<BodySpec> specs = read_body_specs(
        *bodies, std::filesystem::path(source).parent_path().string(), ContainerSpec{});
    for (std::size_t i = 0; i < specs.size(); ++i) {
      if (!bodies->at(i).as_table()->contains("position"))
        fail(fmt::format("intruders[{}].position", i), "missing",
             "is required in a scene: the reference point [x, y, z] (m)");
      const BodySpec& spec = specs[i];
      const std::uint32_t n_particle_materials = w.materials.size();
      Material m;
      m.name = "intruder " + spec.name;
      m.youngs_modulus = spec.material.youngs_modulus;
      m.poisson_ratio = spec.material.poisson_ratio;
      const std::uint32_t mat = w.materials.add(m);
      for (std::uint32_t a = 0; a < n_particle_materials; ++a)
        w.materials.set_interaction(a, mat, spec.material.restitution, spec.material.friction);
      for (std::uint32_t a = n_particle_materials; a <= mat; ++a)
        w.materials.set_interaction(a, mat, 1.0, 0.0);  // bodies do not touch each other
      Body b = make_body(spec, mat, 0.0);
      lift_body(b, spec.position[2], 0.0);
      w.bodies.push_back(std::move(b));
    }
  }
  refuse_coincident(w.particles);
  // Every pair of materials that can meet needs restitution and friction.
  for (std::uint32_t a = 0; a < w.materials.size(); ++a)
    for (std::uint32_t b = a; b < w.materials.size(); ++b) {
      bool used_a = false, used_b = false, body_b = false;
      for (std::uint32_t m : w.particles.material) used_a |= m == a, used_b |= m == b;
      for (const Body& body : w.bodies) body_b |= body.material == b || body.material == a;
      const bool meets = (used_a && used_b) || (used_a && body_b) || (used_b && body_b);
      if (meets && !w.materials.has_interaction(a, b))
        fail("interactions", "missing",
             fmt::format("no [[interactions]] entry for materials [\"{}\", \"{}\"]",
                         w.materials.material(a).name, w.materials.material(b).name));
    }
  const double steps = sc.output_interval / w.settings.timestep;
  if (std::fabs(steps - std::round(steps)) > 1e-6 * steps)
    fail("simulation.output_interval", fmt::format("{}", sc.output_interval),
         fmt::format("must be a whole number of time steps ({} s)", w.settings.timestep));
  // What the start of a run checks (e.g. bodies moving more than half the skin per step), on a
  // copy: an error of the scene, before anything is written.
  try {
    World probe = w;
    probe.setup();
  } catch (const std::invalid_argument& e) {
    throw ConfigError(std::string("scene error: ") + e.what());
  }
  return sc;
}

Scene load_scene(const std::string& path) {
  if (std::filesystem::is_directory(path))
    throw ConfigError(
        "scene error: '" + shorten(path) +
        "' is a directory; give a scene file, e.g. examples/verify/head_on_wall.toml");
  std::ifstream in(path);
  if (!in) throw ConfigError("scene error: cannot read scene file '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return parse_scene(s.str(), path);
}

void write_trajectory_header(std::ostream& out) {
  out << "time,id,x,y,z,vx,vy,vz,wx,wy,wz,fx,fy,fz,tx,ty,tz\n";
}

void write_trajectory_rows(std::ostream& out, const World& w) {
  const Particles& p = w.particles;
  // Rows by stable id, whatever the current slot order.
  std::vector<std::uint32_t> slot(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) slot[p.id[k]] = static_cast<std::uint32_t>(k);
  std::string line;
  for (std::uint32_t id = 0; id < p.size(); ++id) {
    const std::size_t k = slot[id];
    const Vec3 &x = p.position[k], &v = p.velocity[k], &om = p.angular_velocity[k], &f = p.force[k],
               &t = p.torque[k];
    line = fmt::format(
        "{:.17g},{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},"
        "{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g}\n",
        w.time(), id, x.x, x.y, x.z, v.x, v.y, v.z, om.x, om.y, om.z, f.x, f.y, f.z, t.x, t.y, t.z);
    out << line;
  }
}

void run_scene(Scene& sc, std::ostream& out) {
  World& w = sc.world;
  w.setup();
  const auto every =
      static_cast<std::uint64_t>(std::llround(sc.output_interval / w.settings.timestep));
  const auto total = static_cast<std::uint64_t>(std::llround(sc.duration / w.settings.timestep));
  write_trajectory_header(out);
  write_trajectory_rows(out, w);
  for (std::uint64_t s = 1; s <= total; ++s) {
    w.step();
    if (s % every == 0) {
      check_runaway(w, {}, "the scene", w.time(), s,
                    "trajectory.csv is not written; lower simulation.timestep or check the "
                    "scene's values");
      write_trajectory_rows(out, w);
    }
  }
}

}  // namespace intrude
