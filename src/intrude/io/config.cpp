// Config reading and validation for `intrude run`.
#include "intrude/io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <toml++/toml.h>
#include <utility>

#include "intrude/io/toml_reader.hpp"
#include "intrude/scene/bed.hpp"

#include "intrude/core/version.hpp"

namespace intrude {

namespace {

auto positive = [](double v) { return v > 0.0; };
auto non_negative = [](double v) { return v >= 0.0; };
auto unit_restitution = [](double v) { return v > 0.0 && v <= 1.0; };
auto poisson = [](double v) { return v > -1.0 && v < 0.5; };
const char* kPositive = "must be > 0";
const char* kNonNegative = "must be >= 0";
const char* kRestitution = "must be in (0, 1]";
const char* kPoisson = "must be in (-1, 0.5)";

// A key that is one of two words, the first the default.
template <class E>
E read_choice(Reader& r, const char* key, std::pair<const char*, E> first,
              std::pair<const char*, E> second) {
  std::string word = first.first;
  r.string(key, word);
  if (word == first.first) return first.second;
  if (word == second.first) return second.second;
  fail(key, "\"" + word + "\"", fmt::format("must be \"{}\" or \"{}\"", first.first, second.first));
}

void read_surface_material(Reader& r, const std::string& section, SurfaceMaterialSpec& m) {
  r.number(section + ".youngs_modulus", m.youngs_modulus, positive, kPositive);
  r.number(section + ".poisson_ratio", m.poisson_ratio, poisson, kPoisson);
  r.number(section + ".restitution", m.restitution, unit_restitution, kRestitution);
  r.number(section + ".friction", m.friction, non_negative, kNonNegative);
}

void apply_override(toml::table& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw ConfigError("config error: --set " + assignment + ": expected key=value, e.g. --set intruders.gap_over_d=3");
  const std::string key = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  toml::table* t = &root;
  std::size_t start = 0;
  for (;;) {
    const auto dot = key.find('.', start);
    if (dot == std::string::npos) break;
    const std::string part = key.substr(start, dot - start);
    if (!t->contains(part)) t->insert(part, toml::table{});
    toml::table* next = (*t)[part].as_table();
    if (!next) throw ConfigError("config error: --set " + assignment + ": '" + part + "' is not a table");
    t = next;
    start = dot + 1;
  }
  const std::string leaf = key.substr(start);
  try {
    toml::table parsed = toml::parse("v = " + text);
    t->insert_or_assign(leaf, *parsed["v"].node());
  } catch (const toml::parse_error&) {
    t->insert_or_assign(leaf, text);  // a bare word, e.g. intruders.shape=cylinder
  }
}

}  // namespace

RunConfig parse_run_config(const std::string& toml_text, const std::string& source,
                           const std::vector<std::string>& overrides) {
  toml::table root = parse_toml(toml_text, source, "config");
  for (const auto& o : overrides) apply_override(root, o);

  RunConfig c;
  Reader r(root);
  ParticleSpec& p = c.particles;
  r.number("particles.diameter", p.diameter, positive, kPositive);
  r.number("particles.diameter_min", p.diameter_min, positive, kPositive);
  r.number("particles.diameter_max", p.diameter_max, positive, kPositive);
  if ((p.diameter_min > 0.0) != (p.diameter_max > 0.0))
    fail(p.diameter_min > 0.0 ? "particles.diameter_max" : "particles.diameter_min", "missing",
         "particles.diameter_min and particles.diameter_max go together");
  if (p.polydisperse() && p.diameter_min > p.diameter_max)
    fail("particles.diameter_min", fmt::format("{}", p.diameter_min),
         fmt::format("must be <= particles.diameter_max = {}", p.diameter_max));
  if (p.polydisperse() && root.at_path("particles.diameter").node())
    fail("particles.diameter", fmt::format("{}", p.diameter),
         "give either particles.diameter or particles.diameter_min/diameter_max, not both");
  r.number("particles.density", p.density, positive, kPositive);
  r.number("particles.youngs_modulus", p.youngs_modulus, positive, kPositive);
  r.number("particles.poisson_ratio", p.poisson_ratio, poisson, kPoisson);
  r.number("particles.restitution", p.restitution, unit_restitution, kRestitution);
  r.number("particles.friction", p.friction, non_negative, kNonNegative);

  ContainerSpec& box = c.container;
  if (const toml::node* n = r.get("container.size")) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != 2 || !(*a)[0].is_number() || !(*a)[1].is_number())
      fail("container.size", describe(*n), "must be an array of two numbers [x, y] in metres");
    box.size_x = (*a)[0].value<double>().value();
    box.size_y = (*a)[1].value<double>().value();
    if (!(box.size_x > 0.0 && box.size_y > 0.0)) fail("container.size", describe(*n), "both sizes must be > 0");
  }
  r.number("container.fill_height", box.fill_height, positive, kPositive);
  const double d = p.mean_diameter(), dmax = p.largest_diameter();
  if (box.size_x < 4 * dmax || box.size_y < 4 * dmax)
    fail("container.size", fmt::format("[{}, {}]", box.size_x, box.size_y),
         fmt::format("each side must be at least 4 particle diameters ({} m)", 4 * dmax));

  c.walls = {p.youngs_modulus, p.poisson_ratio, p.restitution, p.friction};
  read_surface_material(r, "walls", c.walls);

  IntruderSpec& in = c.intruders;
  in.material = {p.youngs_modulus, p.poisson_ratio, p.restitution, p.friction};
  read_surface_material(r, "intruders", in.material);
  in.shape = read_choice(r, "intruders.shape", std::pair{"square", IntruderShape::kSquare},
                         std::pair{"cylinder", IntruderShape::kCylinder});
  r.number("intruders.width", in.width, positive, kPositive);
  r.number("intruders.length", in.length, positive, kPositive);
  r.number("intruders.speed", in.speed, positive, kPositive);
  r.number("intruders.depth", in.depth, positive, kPositive);
  r.number("intruders.start_clearance", in.start_clearance, non_negative, kNonNegative);
  const bool has_gap = r.has("intruders.gap"), has_gap_d = r.has("intruders.gap_over_d");
  if (has_gap && has_gap_d)
    fail("intruders.gap", describe(*root.at_path("intruders.gap").node()),
         "give either intruders.gap (m) or intruders.gap_over_d, not both");
  double gap_over_d = 3.0;
  if (has_gap) {
    r.number("intruders.gap", in.gap, non_negative, kNonNegative);
  } else {
    r.number("intruders.gap_over_d", gap_over_d, non_negative, kNonNegative);
    in.gap = gap_over_d * d;
  }
  if (in.length >= box.size_x)
    fail("intruders.length", fmt::format("{}", in.length),
         fmt::format("must be shorter than the container along x ({} m)", box.size_x));
  if (in.gap + 2.0 * in.width >= box.size_y)
    fail(has_gap ? "intruders.gap" : "intruders.gap_over_d",
         has_gap ? fmt::format("{}", in.gap) : fmt::format("{}", gap_over_d),
         fmt::format("puts a rod outside the container: gap + 2 * width = {} m must be < "
                     "container.size[1] = {} m",
                     in.gap + 2.0 * in.width, box.size_y));
  if (in.depth >= box.fill_height - 2.0 * dmax)
    fail("intruders.depth", fmt::format("{}", in.depth),
         fmt::format("must leave at least two particle diameters above the floor: < {} m "
                     "(container.fill_height - 2 d)",
                     box.fill_height - 2.0 * dmax));

  BedSpec& bed = c.bed;
  std::int64_t seed = static_cast<std::int64_t>(bed.seed);
  r.integer("bed.seed", seed, 0, INT64_MAX, "must be an integer >= 0");
  bed.seed = static_cast<std::uint64_t>(seed);
  r.number("bed.packing_fraction", bed.packing_fraction,
           [](double v) { return v == 0.0 || (v >= 0.3 && v <= 0.66); },
           "must be 0 (plain pour) or a target in [0.3, 0.66]");
  r.number("bed.pour_packing_fraction", bed.pour_packing_fraction,
           [](double v) { return v >= 0.3 && v <= 0.66; }, "must be in [0.3, 0.66]");
  bed.method = read_choice(r, "bed.method", std::pair{"pour", BedMethod::kPour},
                           std::pair{"deposit", BedMethod::kDeposit});
  std::int64_t count = static_cast<std::int64_t>(bed.particle_count);
  r.integer("bed.particle_count", count, 0, 100000000, "must be 0 (from the fill height) or 1..1e8");
  bed.particle_count = static_cast<std::uint64_t>(count);
  r.number("bed.insertion_packing_fraction", bed.insertion_packing_fraction,
           [](double v) { return v > 0.0 && v <= 0.35; }, "must be in (0, 0.35] (random insertion)");
  const double ins = bed.insertion_packing_fraction;
  r.number("bed.compact_packing_fraction", bed.compact_packing_fraction,
           [ins](double v) { return v == 0.0 || (v > ins && v <= 0.58); },
           fmt::format("must be 0 (fall from the insertion column) or in "
                       "(bed.insertion_packing_fraction = {}, 0.58]", ins).c_str());
  if (bed.method == BedMethod::kDeposit && bed.compact_packing_fraction > 0.0)
    fail("bed.compact_packing_fraction", fmt::format("{}", bed.compact_packing_fraction),
         "must be 0 with bed.method = \"deposit\" (deposited grains start in place)");
  if (bed.method == BedMethod::kDeposit && bed.packing_fraction > 0.0)
    fail("bed.packing_fraction", fmt::format("{}", bed.packing_fraction),
         "must be 0 with bed.method = \"deposit\" (densifying is a pour with reduced friction)");
  if (const toml::node* n = r.get("bed.replicate")) {
    const toml::array* a = n->as_array();
    const auto whole = [](const toml::node& v) {
      return v.is_integer() && v.value<std::int64_t>().value() >= 1 &&
             v.value<std::int64_t>().value() <= 64;
    };
    if (!a || a->size() != 2 || !whole((*a)[0]) || !whole((*a)[1]))
      fail("bed.replicate", describe(*n),
           "must be two whole numbers [x, y] in 1..64 (tiles per side; [1, 1]: no replication)");
    bed.replicate_x = static_cast<int>((*a)[0].value<std::int64_t>().value());
    bed.replicate_y = static_cast<int>((*a)[1].value<std::int64_t>().value());
    // A period must exceed twice the interaction range (~2.5 d); 5 d also keeps the patch
    // wider than the correlations of a random packing.
    if ((bed.replicate_x > 1 && box.size_x / bed.replicate_x < 5 * dmax) ||
        (bed.replicate_y > 1 && box.size_y / bed.replicate_y < 5 * dmax))
      fail("bed.replicate", describe(*n),
           fmt::format("makes a patch narrower than 5 particle diameters ({} m): container.size "
                       "[{}, {}] over the tiles must be at least that",
                       5 * dmax, box.size_x, box.size_y));
    if (bed.method == BedMethod::kDeposit && bed.replicate_x * bed.replicate_y > 1)
      fail("bed.replicate", describe(*n),
           "must be [1, 1] with bed.method = \"deposit\" (a deposit needs no pour to save)");
  }
  r.number("bed.replicate_settle_time", bed.replicate_settle_time, non_negative, kNonNegative);
  r.number("bed.settle_energy_ratio", bed.settle_energy_ratio, positive, kPositive);
  r.number("bed.settle_check_interval", bed.settle_check_interval, positive, kPositive);
  r.number("bed.max_settle_time", bed.max_settle_time, positive, kPositive);
  if (r.has("bed.densify_friction")) {
    r.number("bed.densify_friction", bed.densify_friction, non_negative, kNonNegative);
  } else if (bed.packing_fraction > 0.0) {
    bed.densify_friction = densify_friction_for(bed.packing_fraction);
  }
  r.number("bed.wall_margin_over_d", bed.wall_margin_over_d, non_negative, kNonNegative);
  r.boolean("bed.cache", bed.cache);
  r.string("bed.cache_dir", bed.cache_dir);

  RunSpec& run = c.run;
  r.number("run.max_timestep_fraction", run.max_timestep_fraction,
           [](double v) { return v > 0.0 && v <= 1.0; }, "must be in (0, 1]");
  r.number("run.timestep", run.timestep, positive, kPositive);
  const double tr = rayleigh_time(p);
  if (run.timestep > run.max_timestep_fraction * tr)
    fail("run.timestep", fmt::format("{}", run.timestep),
         fmt::format("must be <= {} of the Rayleigh time of the smallest particle ({:.4g} s), "
                     "i.e. <= {:.4g} s (raise run.max_timestep_fraction to override)",
                     run.max_timestep_fraction, tr, run.max_timestep_fraction * tr));
  std::int64_t threads = run.threads;
  r.integer("run.threads", threads, 0, 1024, "must be 0 (all cores) or 1..1024");
  run.threads = static_cast<int>(threads);
  std::int64_t every = run.output_every;
  r.integer("run.output_every", every, 1, 100000000, "must be >= 1 (steps)");
  run.output_every = static_cast<int>(every);
  r.number("run.checkpoint_interval", run.checkpoint_interval, non_negative,
           "must be >= 0 (s of wall time; 0 disables checkpoints)");
  r.number("run.skin_over_d", run.skin_over_d, [](double v) { return v > 0.0 && v <= 2.0; },
           "must be in (0, 2]");

  r.boolean("output.snapshots", c.output.snapshots);
  if (const toml::node* n = r.get("output.snapshot_depths")) {
    const toml::array* a = n->as_array();
    if (!a) fail("output.snapshot_depths", describe(*n), "must be a list of depths in metres");
    c.output.snapshot_depths.clear();
    for (const auto& v : *a) {
      if (!v.is_number() || v.value<double>().value() < 0.0)
        fail("output.snapshot_depths", describe(*n), "must be a list of depths >= 0 in metres");
      c.output.snapshot_depths.push_back(v.value<double>().value());
    }
    std::sort(c.output.snapshot_depths.begin(), c.output.snapshot_depths.end());
  }

  r.reject_unknown();
  return c;
}

RunConfig load_run_config(const std::string& path, const std::vector<std::string>& overrides) {
  std::ifstream in(path);
  if (!in) throw ConfigError("config error: cannot read config file '" + path + "'");
  std::stringstream s;
  s << in.rdbuf();
  return parse_run_config(s.str(), path, overrides);
}

namespace {
nlohmann::json surface_json(const SurfaceMaterialSpec& m) {
  return {{"youngs_modulus", m.youngs_modulus},
          {"poisson_ratio", m.poisson_ratio},
          {"restitution", m.restitution},
          {"friction", m.friction}};
}
}  // namespace

nlohmann::json config_to_json(const RunConfig& c) {
  nlohmann::json j;
  const ParticleSpec& p = c.particles;
  auto& pj = j["particles"];
  if (p.polydisperse()) {
    pj["diameter_min"] = p.diameter_min;
    pj["diameter_max"] = p.diameter_max;
  } else {
    pj["diameter"] = p.diameter;
  }
  pj["density"] = p.density;
  pj["youngs_modulus"] = p.youngs_modulus;
  pj["poisson_ratio"] = p.poisson_ratio;
  pj["restitution"] = p.restitution;
  pj["friction"] = p.friction;
  j["container"] = {{"size", {c.container.size_x, c.container.size_y}},
                    {"fill_height", c.container.fill_height}};
  j["walls"] = surface_json(c.walls);
  auto in = surface_json(c.intruders.material);
  in["shape"] = c.intruders.shape == IntruderShape::kSquare ? "square" : "cylinder";
  in["width"] = c.intruders.width;
  in["length"] = c.intruders.length;
  in["gap"] = c.intruders.gap;
  in["speed"] = c.intruders.speed;
  in["depth"] = c.intruders.depth;
  in["start_clearance"] = c.intruders.start_clearance;
  j["intruders"] = in;
  const BedSpec& b = c.bed;
  j["bed"] = {{"seed", b.seed},
              {"packing_fraction", b.packing_fraction},
              {"pour_packing_fraction", b.pour_packing_fraction},
              {"particle_count", b.particle_count},
              {"insertion_packing_fraction", b.insertion_packing_fraction},
              {"settle_energy_ratio", b.settle_energy_ratio},
              {"settle_check_interval", b.settle_check_interval},
              {"max_settle_time", b.max_settle_time},
              {"densify_friction", b.densify_friction},
              {"wall_margin_over_d", b.wall_margin_over_d},
              {"cache", b.cache},
              {"cache_dir", b.cache_dir}};
  // Written only when set, so that configs, bed-cache keys and sweep fingerprints from before
  // the key existed stay the same.
  if (b.compact_packing_fraction > 0.0)
    j["bed"]["compact_packing_fraction"] = b.compact_packing_fraction;
  if (b.method == BedMethod::kDeposit) j["bed"]["method"] = "deposit";
  if (b.replicate_x * b.replicate_y > 1) {
    j["bed"]["replicate"] = {b.replicate_x, b.replicate_y};
    j["bed"]["replicate_settle_time"] = b.replicate_settle_time;
  }
  j["output"] = {{"snapshots", c.output.snapshots}, {"snapshot_depths", c.output.snapshot_depths}};
  j["run"] = {{"timestep", c.run.timestep},
              {"threads", c.run.threads},
              {"output_every", c.run.output_every},
              {"skin_over_d", c.run.skin_over_d},
              {"checkpoint_interval", c.run.checkpoint_interval},
              {"max_timestep_fraction", c.run.max_timestep_fraction}};
  return j;
}

std::string config_to_toml(const RunConfig& c) {
  const nlohmann::json j = config_to_json(c);
  std::ostringstream out;
  out << "# intrude " << kVersion << ": resolved config (every key, defaults included)\n";
  out << "# intruders.gap is in metres (= " << c.intruders.gap / c.particles.mean_diameter()
      << " mean particle diameters)\n";
  for (const auto& [section, table] : j.items()) {
    out << "\n[" << section << "]\n";
    for (const auto& [k, v] : table.items()) {
      out << k << " = ";
      if (v.is_string())
        out << v.dump();
      else if (v.is_array()) {
        out << "[";
        for (std::size_t e = 0; e < v.size(); ++e)
          out << (e ? ", " : "") << fmt::format("{}", v[e].get<double>());
        out << "]";
      }
      else if (v.is_number_float())
        out << fmt::format("{}", v.get<double>());  // shortest round-trip representation
      else
        out << v.dump();
      out << "\n";
    }
  }
  return out.str();
}

nlohmann::json without_run_environment(nlohmann::json j) {
  j["run"].erase("threads");  // results are identical for any thread count
  j["run"].erase("checkpoint_interval");
  j["bed"].erase("cache");
  j["bed"].erase("cache_dir");
  return j;
}

nlohmann::json bed_key_json(const RunConfig& c) {
  nlohmann::json j = config_to_json(c);
  nlohmann::json key;
  key["particles"] = j["particles"];
  key["container"] = j["container"];
  key["walls"] = j["walls"];
  key["bed"] = j["bed"];
  key["bed"].erase("cache");
  key["bed"].erase("cache_dir");
  key["bed"].erase("wall_margin_over_d");  // measurement only
  key["run"] = {{"timestep", c.run.timestep}, {"skin_over_d", c.run.skin_over_d}};
  key["format"] = 3;  // bump when the bed checkpoint format or preparation changes
  return key;
}

std::string bed_cache_key(const RunConfig& c) {
  const std::string s = bed_key_json(c).dump();
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : s) {
    h ^= ch;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

}  // namespace intrude
