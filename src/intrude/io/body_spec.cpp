// Reading and writing `[[intruders]]` tables (body_spec.hpp).
#include "intrude/io/body_spec.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <set>

#include "intrude/io/toml_reader.hpp"

namespace intrude {

namespace {

using nlohmann::json;

constexpr const char* kShapeWords[] = {"box", "cylinder", "sphere", "cone", "plate", "mesh"};

struct BodyKey {
  const char* key;
  const char* applies;  // shapes, or "all"
  const char* unit;
  const char* help;
};

// The keys, for the docs and for the message that lists what a shape takes.
constexpr BodyKey kBodyKeys[] = {
    {"name", "all", "", "names bodies/NAME.csv; letters, digits, - and _; default body0, body1, ..."},
    {"shape", "all", "", "\"box\", \"cylinder\", \"sphere\", \"cone\", \"plate\" or \"mesh\""},
    {"size", "box, plate", "m", "box: edges [x, y, z]; plate: edges [x, y] (normal along z)"},
    {"thickness", "plate", "m", "plate thickness (default 1e-3)"},
    {"radius", "cylinder, sphere, cone", "m", "radius (cone: of the base)"},
    {"length", "cylinder", "m", "length along the axis, flat end caps"},
    {"height", "cone", "m", "from the base to the tip"},
    {"axis", "cylinder, cone", "", "direction of the axis (cone: base to tip); default [1, 0, 0]"},
    {"mesh", "mesh", "", "STL (binary or ASCII) or OBJ file; relative to the config's folder"},
    {"scale", "mesh", "", "factor from the file's units to metres (default 1)"},
    {"orientation", "all", "[-, -, -, deg]",
     "axis and angle [ax, ay, az, degrees] turning the body about its reference point"},
    {"position", "all", "m",
     "[x, y, h]: the reference point's x and y, and the height h of the body's lowest point "
     "above the free surface (default: the container's centre, h = 0.5e-3)"},
    {"velocity", "all", "m/s", "constant velocity of the reference point (default 0)"},
    {"angular_velocity", "all", "rad/s", "constant angular velocity about the reference point"},
    {"segments", "all", "",
     "[[intruders.segments]] in order, each: duration (s; 0 in the last: for ever), velocity, "
     "angular_velocity, pivot ([x, y, h] as position: h above the free surface; the point the "
     "turn is about at the segment's start, travelling with velocity; default the reference)"},
    {"depth", "all", "m", "the run ends when the lowest point is this far below the surface"},
    {"youngs_modulus", "all", "Pa", "of the body (default 5e6)"},
    {"poisson_ratio", "all", "", "of the body (default 0.3)"},
    {"restitution", "all", "", "with the grains (default 0.2)"},
    {"friction", "all", "", "with the grains (default 0.5)"},
};

bool applies(const BodyKey& k, BodyShape shape) {
  const std::string a = k.applies;
  return a == "all" || a.find(kShapeWords[static_cast<int>(shape)]) != std::string::npos;
}

std::string keys_of(BodyShape shape) {
  std::string s;
  for (const BodyKey& k : kBodyKeys)
    if (applies(k, shape)) s += (s.empty() ? "" : ", ") + std::string(k.key);
  return s;
}

template <std::size_t N>
bool read_array(Reader& r, const std::string& key, std::array<double, N>& out, bool positive) {
  const toml::node* n = r.get(key);
  if (!n) return false;
  const toml::array* a = n->as_array();
  const std::string rule = fmt::format("must be an array of {} finite numbers{}", N,
                                       positive ? " > 0" : "");
  if (!a || a->size() != N) fail(r.name(key), describe(*n), rule);
  for (std::size_t i = 0; i < N; ++i) {
    const toml::node& e = (*a)[i];
    const double v = e.is_number() ? e.value<double>().value() : NAN;
    if (!std::isfinite(v) || (positive && v <= 0.0)) fail(r.name(key), describe(*n), rule);
    out[i] = v;
  }
  return true;
}

void read_positive(Reader& r, const std::string& key, double& out) {
  r.number(
      key, out, [](double v) { return std::isfinite(v) && v > 0.0; }, "must be a number > 0");
}

void read_material(Reader& r, SurfaceMaterialSpec& m) {
  read_positive(r, "youngs_modulus", m.youngs_modulus);
  r.number(
      "poisson_ratio", m.poisson_ratio, [](double x) { return x > -1.0 && x < 0.5; },
      "must be in (-1, 0.5)");
  r.number(
      "restitution", m.restitution, [](double x) { return x > 0.0 && x <= 1.0; },
      "must be in (0, 1]");
  r.number(
      "friction", m.friction, [](double x) { return std::isfinite(x) && x >= 0.0; },
      "must be a number >= 0");
}

void read_segments(Reader& r, const toml::node* n, BodySpec& b) {
  if (!n->is_array_of_tables())
    fail(r.name("segments"), describe(*n), "must be an array of tables ([[intruders.segments]])");
  const toml::array& a = *n->as_array();
  for (std::size_t s = 0; s < a.size(); ++s) {
    Reader sr(*a[s].as_table(), fmt::format("{}[{}]", r.name("segments"), s));
    SegmentSpec seg;
    sr.number(
        "duration", seg.duration, [](double v) { return std::isfinite(v) && v >= 0.0; },
        "must be a number >= 0 (s)");
    if (seg.duration == 0.0 && s + 1 < a.size())
      fail(sr.name("duration"), sr.has("duration") ? "0" : "missing",
           "must be > 0 (s): only the last segment may last for ever");
    read_array(sr, "velocity", seg.velocity, false);
    read_array(sr, "angular_velocity", seg.angular_velocity, false);
    seg.has_pivot = read_array(sr, "pivot", seg.pivot, false);
    sr.reject_unknown();
    b.segments.push_back(seg);
  }
  if (a.empty()) fail(r.name("segments"), "[]", "must hold at least one segment");
}

BodySpec read_body(const toml::table& t, std::size_t index, const std::string& base_dir,
                   const ContainerSpec& container) {
  Reader r(t, fmt::format("intruders[{}]", index));
  BodySpec b;
  b.name = fmt::format("body{}", index);
  r.string("name", b.name);
  if (b.name.empty() || !std::all_of(b.name.begin(), b.name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
      }))
    fail(r.name("name"), "\"" + b.name + "\"",
         "must be a non-empty name of letters, digits, - and _ (it names bodies/NAME.csv)");
  std::string shape;
  r.string("shape", shape);
  const auto* word = std::find(std::begin(kShapeWords), std::end(kShapeWords), shape);
  if (word == std::end(kShapeWords))
    fail(r.name("shape"), shape.empty() ? "missing" : "\"" + shape + "\"",
         "must be \"box\", \"cylinder\", \"sphere\", \"cone\", \"plate\" or \"mesh\"");
  b.shape = static_cast<BodyShape>(word - std::begin(kShapeWords));
  // Keys of other shapes are errors that say what this shape takes.
  for (const BodyKey& k : kBodyKeys)
    if (!applies(k, b.shape) && t.contains(k.key))
      fail(r.name(k.key), describe(*t.get(k.key)),
           fmt::format("is not a key of a {}; its keys are {}", shape, keys_of(b.shape)));
  switch (b.shape) {
    case BodyShape::kBox:
      read_array(r, "size", b.size, true);
      break;
    case BodyShape::kPlate: {
      std::array<double, 2> edges{b.size[0], b.size[1]};
      read_array(r, "size", edges, true);
      b.size = {edges[0], edges[1], 0.0};
      read_positive(r, "thickness", b.thickness);
      b.size[2] = b.thickness;
      break;
    }
    case BodyShape::kCylinder:
      read_positive(r, "radius", b.radius);
      read_positive(r, "length", b.length);
      break;
    case BodyShape::kSphere:
      read_positive(r, "radius", b.radius);
      break;
    case BodyShape::kCone:
      read_positive(r, "radius", b.radius);
      read_positive(r, "height", b.height);
      break;
    case BodyShape::kMesh: {
      r.string("mesh", b.mesh);
      if (b.mesh.empty()) fail(r.name("mesh"), "missing", "is required: an STL or OBJ file");
      std::filesystem::path p(b.mesh);
      if (p.is_relative() && !base_dir.empty()) p = std::filesystem::path(base_dir) / p;
      b.mesh = p.lexically_normal().string();
      read_positive(r, "scale", b.scale);
      break;
    }
  }
  if (b.shape == BodyShape::kCylinder || b.shape == BodyShape::kCone) {
    read_array(r, "axis", b.axis, false);
    if (b.axis == std::array<double, 3>{})
      fail(r.name("axis"), "[0, 0, 0]", "must be a non-zero direction");
  }
  if (read_array(r, "orientation", b.orientation, false) &&
      b.orientation[0] == 0.0 && b.orientation[1] == 0.0 && b.orientation[2] == 0.0 &&
      b.orientation[3] != 0.0)
    fail(r.name("orientation"), describe(*t.get("orientation")),
         "must be [ax, ay, az, degrees] with a non-zero axis");
  b.position = {0.5 * container.size_x, 0.5 * container.size_y, b.position[2]};
  read_array(r, "position", b.position, false);
  read_array(r, "velocity", b.velocity, false);
  read_array(r, "angular_velocity", b.angular_velocity, false);
  if (const toml::node* s = r.get("segments")) {
    if (t.contains("velocity") || t.contains("angular_velocity"))
      fail(r.name("segments"), "given with velocity/angular_velocity",
           "give either segments or a constant velocity and angular_velocity, not both");
    read_segments(r, s, b);
  }
  r.number(
      "depth", b.depth, [](double v) { return std::isfinite(v) && v >= 0.0; },
      "must be a number >= 0 (m below the free surface; 0: none)");
  read_material(r, b.material);
  r.reject_unknown();
  return b;
}

json arr(const auto& a) { return json(std::vector<double>(a.begin(), a.end())); }

}  // namespace

std::vector<BodySpec> read_body_specs(const toml::array& intruders, const std::string& base_dir,
                                      const ContainerSpec& container) {
  if (!intruders.is_array_of_tables() || intruders.empty())
    fail("intruders", describe(intruders),
         "must be the table [intruders] (the paper's two rods) or one or more [[intruders]] "
         "tables");
  std::vector<BodySpec> bodies;
  std::set<std::string> names;
  for (std::size_t i = 0; i < intruders.size(); ++i) {
    bodies.push_back(read_body(*intruders[i].as_table(), i, base_dir, container));
    if (!names.insert(bodies.back().name).second)
      fail(fmt::format("intruders[{}].name", i), "\"" + bodies.back().name + "\"",
           "must be unique: another body has that name");
  }
  return bodies;
}

json body_spec_to_json(const BodySpec& b) {
  json j;
  j["name"] = b.name;
  j["shape"] = kShapeWords[static_cast<int>(b.shape)];
  switch (b.shape) {
    case BodyShape::kBox:
      j["size"] = arr(b.size);
      break;
    case BodyShape::kPlate:
      j["size"] = json::array({b.size[0], b.size[1]});
      j["thickness"] = b.thickness;
      break;
    case BodyShape::kCylinder:
      j["radius"] = b.radius;
      j["length"] = b.length;
      j["axis"] = arr(b.axis);
      break;
    case BodyShape::kSphere:
      j["radius"] = b.radius;
      break;
    case BodyShape::kCone:
      j["radius"] = b.radius;
      j["height"] = b.height;
      j["axis"] = arr(b.axis);
      break;
    case BodyShape::kMesh:
      j["mesh"] = b.mesh;
      j["scale"] = b.scale;
      break;
  }
  j["orientation"] = arr(b.orientation);
  j["position"] = arr(b.position);
  if (b.segments.empty()) {
    j["velocity"] = arr(b.velocity);
    j["angular_velocity"] = arr(b.angular_velocity);
  } else {
    json segs = json::array();
    for (const SegmentSpec& s : b.segments) {
      json e{{"duration", s.duration},
             {"velocity", arr(s.velocity)},
             {"angular_velocity", arr(s.angular_velocity)}};
      if (s.has_pivot) e["pivot"] = arr(s.pivot);
      segs.push_back(e);
    }
    j["segments"] = segs;
  }
  j["depth"] = b.depth;
  j["youngs_modulus"] = b.material.youngs_modulus;
  j["poisson_ratio"] = b.material.poisson_ratio;
  j["restitution"] = b.material.restitution;
  j["friction"] = b.material.friction;
  return j;
}

std::string body_keys_markdown() {
  std::string s = "| key | shapes | unit | meaning |\n|---|---|---|---|\n";
  for (const BodyKey& k : kBodyKeys)
    s += fmt::format("| `{}` | {} | {} | {} |\n", k.key, k.applies, k.unit, k.help);
  return s;
}

}  // namespace intrude
